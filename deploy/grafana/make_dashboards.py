#!/usr/bin/env python3
"""Writes the Grafana dashboards (deploy/grafana/dashboards/*.json) from the panel lists below.

Run after changing a panel: python3 deploy/grafana/make_dashboards.py. The JSON files are committed
so Grafana's file provisioning needs nothing but this folder.
"""
import json
import os

DS = {"type": "prometheus", "uid": "losae-prometheus"}
HERE = os.path.dirname(os.path.abspath(__file__))


def panel(title, exprs, unit="short", kind="timeseries", legend="{{grpc_method}}"):
    targets = []
    for i, e in enumerate(exprs if isinstance(exprs, list) else [exprs]):
        expr, fmt = (e if isinstance(e, tuple) else (e, legend))
        targets.append({"datasource": DS, "expr": expr, "legendFormat": fmt, "refId": chr(65 + i)})
    return {"type": kind, "title": title, "datasource": DS, "targets": targets,
            "fieldConfig": {"defaults": {"unit": unit}, "overrides": []},
            "options": {"legend": {"displayMode": "table", "placement": "bottom"}}}


def dashboard(uid, title, panels, tags):
    laid = []
    for i, p in enumerate(panels):
        p = dict(p, id=i + 1, gridPos={"h": 8, "w": 12, "x": 12 * (i % 2), "y": 8 * (i // 2)})
        laid.append(p)
    return {"uid": uid, "title": title, "tags": ["losae"] + tags, "timezone": "browser",
            "schemaVersion": 38, "version": 1, "refresh": "30s",
            "time": {"from": "now-6h", "to": "now"}, "panels": laid, "templating": {"list": []},
            "annotations": {"list": []}, "editable": False}


def service_dashboard(name, job):
    sel = f'job="{job}"'
    server_errors = 'grpc_code=~"Unknown|DeadlineExceeded|Unimplemented|Internal|Unavailable|DataLoss|ResourceExhausted"'
    return dashboard(f"losae-{name}", f"LOSAE / {name}", [
        panel("Requests per second by method",
              f'sum by (grpc_method) (rate(grpc_server_handled_total{{{sel}}}[5m]))', "reqps"),
        panel("Server errors per second by method",
              f'sum by (grpc_method) (rate(grpc_server_handled_total{{{sel},{server_errors}}}[5m]))', "reqps"),
        panel("Error ratio by method",
              f'losae:grpc_error_ratio:rate5m{{{sel}}}', "percentunit"),
        panel("Responses by code",
              (f'sum by (grpc_code) (rate(grpc_server_handled_total{{{sel}}}[5m]))', "{{grpc_code}}"), "reqps"),
        panel("p50 duration by method",
              f'histogram_quantile(0.5, sum by (grpc_method, le) (rate(grpc_server_handling_seconds_bucket{{{sel}}}[5m])))', "s"),
        panel("p99 duration by method",
              f'histogram_quantile(0.99, sum by (grpc_method, le) (rate(grpc_server_handling_seconds_bucket{{{sel}}}[5m])))', "s"),
        panel("Calls in flight by method",
              f'sum by (grpc_method) (grpc_server_started_total{{{sel}}}) - sum by (grpc_method) (grpc_server_handled_total{{{sel}}})'),
        panel("Process: CPU and memory", [
            (f'rate(process_cpu_seconds_total{{{sel}}}[5m])', "CPU (cores)"),
            (f'process_resident_memory_bytes{{{sel}}} / 2^30', "resident memory (GiB)")]),
        panel("Up", (f'up{{{sel}}}', "{{instance}}"), "none", "stat"),
        panel("Build", (f'losae_build_info{{{sel}}}', "{{version}} {{commit}}"), "none", "stat"),
    ], [name])


def fleet_dashboard():
    """A row per robot of the fleet (each orchestrator's scrape carries robot=...): one row
    repeated over the robots Prometheus has seen, however many the fleet has; then the fleet
    service's own calls."""
    laid, y = [], 0

    def add(p, w=12, h=8, x=0):
        nonlocal y
        laid.append(dict(p, id=len(laid) + 1, gridPos={"h": h, "w": w, "x": x, "y": y}))

    sel = 'job="losae-orchestrator",robot="$robot"'
    add({"type": "row", "title": "Robot $robot", "collapsed": False, "panels": [],
         "repeat": "robot"}, 24, 1)
    y += 1
    row = [
        panel("Current state", (f'losae_episode_state{{{sel}}} == 1', "{{state}}"), "none", "stat"),
        panel("Episodes by outcome (1 h)",
              (f'sum by (outcome) (increase(losae_episodes_total{{{sel}}}[1h]))', "{{outcome}}"),
              "short", "bargauge"),
        panel("Success rate (1 h)",
              (f'sum(increase(losae_episodes_total{{{sel},outcome="succeeded"}}[1h])) / '
               f'sum(increase(losae_episodes_total{{{sel}}}[1h]))', "success"), "percentunit"),
        panel("Distance walked p50 / p90", [
            (f'histogram_quantile(0.5, sum by (le) (rate(losae_episode_distance_meters_bucket{{{sel}}}[1h])))', "p50"),
            (f'histogram_quantile(0.9, sum by (le) (rate(losae_episode_distance_meters_bucket{{{sel}}}[1h])))', "p90")],
            "lengthm"),
    ]
    for i, p in enumerate(row):
        add(p, 6, 6, 6 * i)
    y += 6
    add({"type": "row", "title": "The fleet service", "collapsed": False, "panels": []}, 24, 1)
    y += 1
    sel = 'job="losae-fleet"'
    add(panel("Fleet calls per second by method",
              f'sum by (grpc_method) (rate(grpc_server_handled_total{{{sel}}}[5m]))', "reqps"))
    add(panel("Fleet p99 duration by method",
              f'histogram_quantile(0.99, sum by (grpc_method, le) (rate(grpc_server_handling_seconds_bucket{{{sel}}}[5m])))', "s"),
        x=12)
    robots = {"name": "robot", "label": "Robot", "type": "query", "datasource": DS,
              "query": {"query": 'label_values(losae_episodes_total{job="losae-orchestrator"}, robot)',
                        "refId": "robots"},
              "definition": 'label_values(losae_episodes_total{job="losae-orchestrator"}, robot)',
              "refresh": 2, "multi": True, "includeAll": True, "sort": 1,
              "current": {"selected": True, "text": ["All"], "value": ["$__all"]}}
    return {"uid": "losae-fleet", "title": "LOSAE / fleet", "tags": ["losae", "fleet"],
            "timezone": "browser", "schemaVersion": 38, "version": 1, "refresh": "30s",
            "time": {"from": "now-6h", "to": "now"}, "panels": laid,
            "templating": {"list": [robots]}, "annotations": {"list": []}, "editable": False}


def main():
    out = os.path.join(HERE, "dashboards")
    os.makedirs(out, exist_ok=True)
    boards = {}
    for name in ["orchestrator", "perception", "reasoning", "planning", "spot-sim"]:
        boards[f"service-{name}"] = service_dashboard(name, f"losae-{name}")
    boards["episodes"] = dashboard("losae-episodes", "LOSAE / episodes", [
        panel("Success rate by method (1 h)",
              ('sum by (method) (increase(losae_episodes_total{outcome="succeeded"}[1h])) / '
               'sum by (method) (increase(losae_episodes_total[1h]))', "{{method}}"), "percentunit"),
        panel("Episodes by outcome (1 h)",
              ('sum by (outcome) (increase(losae_episodes_total[1h]))', "{{outcome}}"), "short", "bargauge"),
        panel("Duration percentiles", [
            ('histogram_quantile(0.5, sum by (le) (rate(losae_episode_duration_seconds_bucket[1h])))', "p50"),
            ('histogram_quantile(0.9, sum by (le) (rate(losae_episode_duration_seconds_bucket[1h])))', "p90"),
            ('histogram_quantile(0.99, sum by (le) (rate(losae_episode_duration_seconds_bucket[1h])))', "p99")], "s"),
        panel("Distance walked percentiles", [
            ('histogram_quantile(0.5, sum by (le) (rate(losae_episode_distance_meters_bucket[1h])))', "p50"),
            ('histogram_quantile(0.9, sum by (le) (rate(losae_episode_distance_meters_bucket[1h])))', "p90"),
            ('histogram_quantile(0.99, sum by (le) (rate(losae_episode_distance_meters_bucket[1h])))', "p99")], "lengthm"),
        panel("Mean distance by method (1 h)",
              ('sum by (method) (increase(losae_episode_distance_meters_sum[1h])) / '
               'sum by (method) (increase(losae_episode_distance_meters_count[1h]))', "{{method}}"), "lengthm"),
        panel("Stops per episode (p50, p90)", [
            ('histogram_quantile(0.5, sum by (le) (rate(losae_episode_stops_bucket[1h])))', "p50"),
            ('histogram_quantile(0.9, sum by (le) (rate(losae_episode_stops_bucket[1h])))', "p90")]),
        panel("Current state", ('losae_episode_state == 1', "{{state}}"), "none", "stat"),
        panel("Calls refused by the orchestrator",
              ('sum by (reason) (rate(losae_requests_rejected_total[5m]))', "{{reason}}"), "reqps"),
    ], ["episodes"])
    boards["llm"] = dashboard("losae-llm", "LOSAE / LLM", [
        panel("LLM latency", [
            ('histogram_quantile(0.5, sum by (le) (rate(losae_llm_request_seconds_bucket[5m])))', "p50"),
            ('histogram_quantile(0.99, sum by (le) (rate(losae_llm_request_seconds_bucket[5m])))', "p99")], "s"),
        panel("LLM requests by outcome",
              ('sum by (outcome) (rate(losae_llm_requests_total[5m]))', "{{outcome}}"), "reqps"),
        panel("LLM error ratio",
              ('sum(rate(losae_llm_requests_total{outcome!="ok"}[5m])) / sum(rate(losae_llm_requests_total[5m]))', "errors"),
              "percentunit"),
        panel("Retries per second", ('rate(losae_llm_retries_total[5m])', "retries"), "reqps"),
        panel("Cache hit ratio",
              ('rate(losae_reasoning_cache_hits_total[5m]) / (rate(losae_reasoning_cache_hits_total[5m]) + '
               'rate(losae_reasoning_cache_misses_total[5m]))', "hit ratio"), "percentunit"),
        panel("Degraded answers (offline fallback) per second",
              ('rate(losae_reasoning_degraded_total[5m])', "degraded"), "reqps"),
    ], ["llm"])
    boards["fleet"] = fleet_dashboard()
    for name, board in boards.items():
        with open(os.path.join(out, f"{name}.json"), "w") as f:
            json.dump(board, f, indent=2, sort_keys=True)
            f.write("\n")
    print(f"wrote {len(boards)} dashboards into {out}")


if __name__ == "__main__":
    main()
