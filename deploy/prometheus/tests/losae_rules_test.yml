# promtool test rules deploy/prometheus/tests/losae_rules_test.yml — the alerts fire on the
# situations they are for and stay quiet otherwise.
rule_files:
  - ../rules/losae.yml
evaluation_interval: 1m
tests:
  - interval: 1m
    input_series:
      - series: 'up{job="losae-planning",service="planning",instance="planning:9104"}'
        values: '1 1 0 0 0 0'
      - series: 'up{job="losae-reasoning",service="reasoning",instance="reasoning:9103"}'
        values: '1 1 1 1 1 1'
    alert_rule_test:
      - eval_time: 5m
        alertname: LosaeServiceDown
        exp_alerts:
          - exp_labels: {severity: critical, job: losae-planning, service: planning, instance: "planning:9104"}
            exp_annotations:
              summary: "planning is down"
              description: "Prometheus cannot scrape planning:9104 (losae-planning) for 1 minute."
  - interval: 1m
    input_series:
      # 10 % of PlanSearch calls are INTERNAL; the client's INVALID_ARGUMENTs do not count.
      - series: 'grpc_server_handled_total{job="losae-planning",grpc_service="losae.v1.PlanningService",grpc_method="PlanSearch",grpc_code="OK"}'
        values: '0+90x20'
      - series: 'grpc_server_handled_total{job="losae-planning",grpc_service="losae.v1.PlanningService",grpc_method="PlanSearch",grpc_code="Internal"}'
        values: '0+10x20'
      - series: 'grpc_server_handled_total{job="losae-reasoning",grpc_service="losae.v1.ReasoningService",grpc_method="ScoreObjects",grpc_code="OK"}'
        values: '0+50x20'
      - series: 'grpc_server_handled_total{job="losae-reasoning",grpc_service="losae.v1.ReasoningService",grpc_method="ScoreObjects",grpc_code="InvalidArgument"}'
        values: '0+50x20'
    alert_rule_test:
      - eval_time: 15m
        alertname: LosaeMethodErrorRateHigh
        exp_alerts:
          - exp_labels: {severity: warning, job: losae-planning, grpc_service: losae.v1.PlanningService, grpc_method: PlanSearch}
            exp_annotations:
              summary: "losae.v1.PlanningService/PlanSearch fails 10% of calls"
              description: "More than 5 % of PlanSearch calls on losae-planning ended in a server error over 5 minutes."
  - interval: 1m
    input_series:
      # The first burst of errors on a method that never failed before: the services export every
      # code's series from the start at 0 (runtime's metrics interceptor), so the burst is an
      # increase the rate sees from its first minute. A series born at its first value would show
      # nothing for that value.
      - series: 'grpc_server_handled_total{job="losae-perception",grpc_service="losae.v1.PerceptionService",grpc_method="Detect",grpc_code="OK"}'
        values: '0+60x20'
      - series: 'grpc_server_handled_total{job="losae-perception",grpc_service="losae.v1.PerceptionService",grpc_method="Detect",grpc_code="Unavailable"}'
        values: '0x5 0+20x15'
    alert_rule_test:
      - eval_time: 5m
        alertname: LosaeMethodErrorRateHigh
        exp_alerts: []
      - eval_time: 13m
        alertname: LosaeMethodErrorRateHigh
        exp_alerts:
          - exp_labels: {severity: warning, job: losae-perception, grpc_service: losae.v1.PerceptionService, grpc_method: Detect}
            exp_annotations:
              summary: "losae.v1.PerceptionService/Detect fails 25% of calls"
              description: "More than 5 % of Detect calls on losae-perception ended in a server error over 5 minutes."
  - interval: 1m
    input_series:
      # A client over its rate limit: half of its ListEpisodes calls are RESOURCE_EXHAUSTED. Not a
      # server error (the rule's own comment): no error-rate warning.
      - series: 'grpc_server_handled_total{job="losae-orchestrator",grpc_service="losae.v1.SearchOrchestrator",grpc_method="ListEpisodes",grpc_code="OK"}'
        values: '0+50x20'
      - series: 'grpc_server_handled_total{job="losae-orchestrator",grpc_service="losae.v1.SearchOrchestrator",grpc_method="ListEpisodes",grpc_code="ResourceExhausted"}'
        values: '0+50x20'
    alert_rule_test:
      - eval_time: 15m
        alertname: LosaeMethodErrorRateHigh
        exp_alerts: []
  - interval: 1m
    input_series:
      - series: 'losae_episodes_total{method="losae",outcome="succeeded"}'
        values: '0+1x90'
      - series: 'losae_episodes_total{method="losae",outcome="failed"}'
        values: '0+1x90'
    alert_rule_test:
      - eval_time: 80m
        alertname: LosaeEpisodeFailureRateHigh
        exp_alerts:
          - exp_labels: {severity: warning}
            exp_annotations:
              summary: "50% of FindObject episodes failed in the last hour"
              description: "Episodes end FAILED (robot, lease, estop or a service); check the orchestrator's log and `losae episodes`."
  - interval: 1m
    input_series:
      # 3 calls a second without a valid token to reasoning (every service counts its refusals).
      - series: 'losae_requests_rejected_total{api="losae.v1.ReasoningService",reason="unauthenticated"}'
        values: '0+180x30'
    alert_rule_test:
      - eval_time: 20m
        alertname: LosaeRequestsRejected
        exp_alerts:
          - exp_labels: {severity: info, api: losae.v1.ReasoningService, reason: unauthenticated}
            exp_annotations:
              summary: "losae.v1.ReasoningService refuses 3 calls/s (unauthenticated)"
              description: "A client without a valid token, or one over its rate limit, keeps calling."
