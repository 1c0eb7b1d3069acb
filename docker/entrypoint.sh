#!/bin/sh
# losae-entrypoint SERVICE [FLAGS...]: runs one LOSAE service with the ports of DESIGN §2 (or
# LOSAE_PORT / LOSAE_METRICS_PORT). Every flag can also come from the environment (--name reads
# LOSAE_NAME), which is how docker-compose and Kubernetes configure the services.
# losae-entrypoint health: the container's health check (the service recorded at start).
set -eu
state=/tmp/losae-service
service="${1:-orchestrator}"
[ $# -gt 0 ] && shift

if [ "$service" = health ]; then
  [ -r "$state" ] || exit 1
  . "$state"
  set -- --addr "127.0.0.1:$port"
  [ -n "$health_service" ] && set -- "$@" --service "$health_service"
  # With TLS on, LOSAE_TLS_CERT/LOSAE_TLS_KEY (the service's certificate, also good for client
  # authentication) and LOSAE_TLS_CA let the probe pass a mutual-TLS check.
  exec losae-health-probe "$@"
fi

case "$service" in
  orchestrator) binary=losae-orchestrator; port=50051; metrics=9101; health_service=losae.v1.SearchOrchestrator ;;
  perception)   binary=losae-perception;   port=50052; metrics=9102; health_service=losae.v1.PerceptionService ;;
  reasoning)    binary=losae-reasoning;    port=50053; metrics=9103; health_service=losae.v1.ReasoningService ;;
  planning)     binary=losae-planning;     port=50054; metrics=9104; health_service=losae.v1.PlanningService ;;
  fleet)        binary=losae-fleet;        port=50055; metrics=9105; health_service=losae.v1.FleetService ;;
  spot-sim)     binary=losae-spot-sim;     port=50060; metrics=9110; health_service="" ;;
  losae|losae-eval|losae-health-probe) exec "$service" "$@" ;;
  *) echo "losae-entrypoint: unknown service \"$service\" (orchestrator, perception, reasoning, planning, fleet, spot-sim, losae)" >&2
     exit 2 ;;
esac
port="${LOSAE_PORT:-$port}"
metrics="${LOSAE_METRICS_PORT:-$metrics}"
printf 'port=%s\nhealth_service=%s\n' "$port" "$health_service" >"$state"
exec "$binary" --port "$port" --metrics_port "$metrics" "$@"
