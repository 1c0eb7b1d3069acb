# Alerts for the LOSAE stack. Thresholds are starting points for a farm deployment; the
# for: clauses keep one bad scrape or one failed episode from paging anyone.
groups:
  - name: losae-availability
    rules:
      - alert: LosaeServiceDown
        expr: up{job=~"losae-.*"} == 0
        for: 1m
        labels: {severity: critical}
        annotations:
          summary: "{{ $labels.service }} is down"
          description: "Prometheus cannot scrape {{ $labels.instance }} ({{ $labels.job }}) for 1 minute."

  - name: losae-errors
    rules:
      # Server-side failures only: a client's bad request (INVALID_ARGUMENT, NOT_FOUND, ...), a
      # refused token or a client over its rate (RESOURCE_EXHAUSTED, also perception's bound on
      # concurrent work) is not the service failing; LosaeRequestsRejected watches refusals.
      - record: losae:grpc_error_ratio:rate5m
        expr: |
          sum by (job, grpc_service, grpc_method) (
            rate(grpc_server_handled_total{job=~"losae-.*",grpc_code=~"Unknown|DeadlineExceeded|Unimplemented|Internal|Unavailable|DataLoss"}[5m]))
          /
          sum by (job, grpc_service, grpc_method) (rate(grpc_server_handled_total{job=~"losae-.*"}[5m]))
      - alert: LosaeMethodErrorRateHigh
        expr: losae:grpc_error_ratio:rate5m > 0.05
        for: 5m
        labels: {severity: warning}
        annotations:
          summary: "{{ $labels.grpc_service }}/{{ $labels.grpc_method }} fails {{ $value | humanizePercentage }} of calls"
          description: "More than 5 % of {{ $labels.grpc_method }} calls on {{ $labels.job }} ended in a server error over 5 minutes."

      - alert: LosaeLlmErrorRateHigh
        expr: |
          sum(rate(losae_llm_requests_total{outcome!="ok"}[10m]))
            / clamp_min(sum(rate(losae_llm_requests_total[10m])), 1e-9) > 0.2
          and sum(rate(losae_llm_requests_total[10m])) > 0
        for: 10m
        labels: {severity: warning}
        annotations:
          summary: "LLM requests fail {{ $value | humanizePercentage }}"
          description: "More than 20 % of LLM requests failed over 10 minutes; reasoning falls back to the offline scorer (see losae_reasoning_degraded_total)."

  - name: losae-episodes
    rules:
      - alert: LosaeEpisodeFailureRateHigh
        expr: |
          sum(increase(losae_episodes_total{outcome="failed"}[1h]))
            / clamp_min(sum(increase(losae_episodes_total[1h])), 1) > 0.2
          and sum(increase(losae_episodes_total[1h])) >= 3
        for: 5m
        labels: {severity: warning}
        annotations:
          summary: "{{ $value | humanizePercentage }} of FindObject episodes failed in the last hour"
          description: "Episodes end FAILED (robot, lease, estop or a service); check the orchestrator's log and `losae episodes`."

      - alert: LosaeFindObjectSlow
        expr: |
          histogram_quantile(0.99, sum by (le) (rate(losae_episode_duration_seconds_bucket[1h]))) > 900
        for: 15m
        labels: {severity: warning}
        annotations:
          summary: "p99 FindObject episode takes {{ $value | humanizeDuration }}"
          description: "The slowest 1 % of episodes in the last hour took over 15 minutes."

      - alert: LosaeRequestsRejected
        expr: sum by (api, reason) (rate(losae_requests_rejected_total[5m])) > 1
        for: 10m
        labels: {severity: info}
        annotations:
          summary: "{{ $labels.api }} refuses {{ $value }} calls/s ({{ $labels.reason }})"
          description: "A client without a valid token, or one over its rate limit, keeps calling."
