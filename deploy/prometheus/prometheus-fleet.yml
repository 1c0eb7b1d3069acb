# Prometheus for the fleet overlay (deploy/docker-compose.fleet.yml): the single-robot stack's targets,
# each robot's orchestrator labelled with its robot (the Grafana fleet dashboard's rows), and losae-fleet.
global:
  scrape_interval: 15s
  evaluation_interval: 15s
  external_labels:
    stack: losae

rule_files:
  - /etc/prometheus/rules/*.yml

scrape_configs:
  - job_name: losae-orchestrator
    static_configs:
      - targets: ["orchestrator:9101"]
        labels: {service: orchestrator, robot: robot-1}
      - targets: ["orchestrator-2:9101"]
        labels: {service: orchestrator, robot: robot-2}
  - job_name: losae-fleet
    static_configs:
      - targets: ["fleet:9105"]
        labels: {service: fleet}
  - job_name: losae-perception
    static_configs:
      - targets: ["perception:9102"]
        labels: {service: perception}
  - job_name: losae-reasoning
    static_configs:
      - targets: ["reasoning:9103"]
        labels: {service: reasoning}
  - job_name: losae-planning
    static_configs:
      - targets: ["planning:9104"]
        labels: {service: planning}
  - job_name: losae-spot-sim
    static_configs:
      - targets: ["spot-sim:9110"]
        labels: {service: spot-sim}
  - job_name: prometheus
    static_configs:
      - targets: ["localhost:9090"]
