#!/usr/bin/env bash
# The local stack: the five services as processes on loopback (ports of DESIGN §2), logs, data and
# pids in a run folder; the simulated Spot as the robot.
#   tools/stack.sh up [--world FILE] [--run-dir DIR]   start and wait for every health check
#   tools/stack.sh down | status | logs [SERVICE]
# Also LOSAE_WORLD, LOSAE_RUN_DIR, LOSAE_BUILD_DIR, LOSAE_ORCHESTRATOR_FLAGS (extra flags), and
# LOSAE_STACK_TLS_DIR: a tools/make-dev-certs.sh folder — the four LOSAE services then serve TLS and
# require client certificates (mutual TLS, the orchestrator's clients included); the simulator
# stands for the robot and stays as it is. LOSAE_AUTH_TOKENS_FILE: every service (planning, reasoning,
# perception, the simulator's SimControl, the orchestrator) requires one of its tokens; the
# orchestrator presents its own to the others (a line "orchestrator:<random>" added to a copy of the
# file in the run folder, mode 600). With OPENAI_API_KEY set, reasoning uses the LLM
# (the key is passed through the environment, never written to the run folder).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
command="${1:-status}"
shift || true
world="${LOSAE_WORLD:-tools/worlds/campus_farm.json}"
run_dir="${LOSAE_RUN_DIR:-run/stack}"
while [ $# -gt 0 ]; do
  case "$1" in
    --world) world="$2"; shift 2 ;;
    --run-dir) run_dir="$2"; shift 2 ;;
    *) if [ "$command" = logs ]; then break; fi; echo "stack.sh: unknown argument $1" >&2; exit 2 ;;
  esac
done
build="${LOSAE_BUILD_DIR:-build}"
probe="$build/tools/health_probe/losae-health-probe"
services=(spot-sim planning reasoning perception orchestrator)
declare -A port=([spot-sim]=50060 [planning]=50054 [reasoning]=50053 [perception]=50052 [orchestrator]=50051)
declare -A metrics=([spot-sim]=9110 [planning]=9104 [reasoning]=9103 [perception]=9102 [orchestrator]=9101)
# LOSAE_STACK_PORT_OFFSET moves every port (tests run a second stack beside a developer's).
offset="${LOSAE_STACK_PORT_OFFSET:-0}"
# Every port must stay a port: gRPC 50051..50060 and metrics 9101..9110 shifted by the offset.
if ! [[ "$offset" =~ ^-?[0-9]+$ ]] || [ "$offset" -lt -9100 ] || [ "$offset" -gt 15000 ]; then
  echo "stack.sh: LOSAE_STACK_PORT_OFFSET must be an integer within -9100..15000 (every port stays within 1..65535), got \"$offset\"" >&2
  exit 2
fi
for name in "${!port[@]}"; do
  port[$name]=$((port[$name] + offset)); metrics[$name]=$((metrics[$name] + offset))
done
declare -A health=([spot-sim]="" [planning]=losae.v1.PlanningService [reasoning]=losae.v1.ReasoningService
                   [perception]=losae.v1.PerceptionService [orchestrator]=losae.v1.SearchOrchestrator)

tls_dir="${LOSAE_STACK_TLS_DIR:-}"
server_tls=() client_tls=() service_tls=()
if [ -n "$tls_dir" ]; then
  server_tls=(--tls_cert "$tls_dir/server.pem" --tls_key "$tls_dir/server.key" --tls_client_ca "$tls_dir/ca.pem")
  client_tls=(--tls_ca "$tls_dir/ca.pem" --tls_cert "$tls_dir/client.pem" --tls_key "$tls_dir/client.key")
  service_tls=(--service_tls_ca "$tls_dir/ca.pem" --service_tls_cert "$tls_dir/server.pem"
               --service_tls_key "$tls_dir/server.key")
fi
probe_tls() { [ "$1" = spot-sim ] || echo "${client_tls[@]}"; }

is_running() { [ -f "$run_dir/$1.pid" ] && kill -0 "$(cat "$run_dir/$1.pid")" 2>/dev/null; }

start() {  # name binary args...
  local name="$1"; shift
  if is_running "$name"; then echo "  $name already running (pid $(cat "$run_dir/$name.pid"))"; return; fi
  "$@" --port "${port[$name]}" --metrics_port "${metrics[$name]}" >"$run_dir/$name.log" 2>&1 &
  echo $! >"$run_dir/$name.pid"
}

wait_healthy() {
  local name="$1"
  for _ in $(seq 1 300); do
    if is_running "$name" &&
       "$probe" --addr "127.0.0.1:${port[$name]}" ${health[$name]:+--service "${health[$name]}"} \
         $(probe_tls "$name") >/dev/null 2>&1; then
      # Ours, not another stack's on the same port: ours would have exited, unable to bind.
      sleep 0.2
      if is_running "$name"; then
        echo "  $name serving on 127.0.0.1:${port[$name]} (metrics :${metrics[$name]})"
        return 0
      fi
    fi
    if ! is_running "$name"; then break; fi
    sleep 0.1
  done
  echo "stack.sh: $name did not become healthy; its log ($run_dir/$name.log) ends:" >&2
  tail -n 5 "$run_dir/$name.log" >&2
  exit 1
}

case "$command" in
  up)
    mkdir -p "$run_dir"
    if [ ! -x "$build/services/orchestrator/losae-orchestrator" ]; then
      echo "stack.sh: build first (cmake --build $build)" >&2; exit 1
    fi
    # The simulator's robot account: a fresh password each run, kept in the run folder (mode 600).
    if [ ! -s "$run_dir/robot-password" ]; then
      (umask 077; head -c 18 /dev/urandom | base64 >"$run_dir/robot-password")
    fi
    if [ -n "${LOSAE_AUTH_TOKENS_FILE:-}" ]; then
      (umask 077
       cp "$LOSAE_AUTH_TOKENS_FILE" "$run_dir/tokens"
       head -c 24 /dev/urandom | base64 | tr -d '/+=' >"$run_dir/service-token"
       printf '\norchestrator:%s\n' "$(cat "$run_dir/service-token")" >>"$run_dir/tokens")
      # Every service reads its flags from the environment too (--auth_tokens_file).
      export LOSAE_AUTH_TOKENS_FILE="$run_dir/tokens"
      service_tls+=(--service_token_file "$run_dir/service-token")
    fi
    echo "stack: $world, run folder $run_dir"
    start spot-sim "$build/services/spot_sim/losae-spot-sim" --world "$world" --username losae \
      --password_file "$run_dir/robot-password" --sim_control
    start planning "$build/services/planning/losae-planning" "${server_tls[@]}"
    start reasoning "$build/services/reasoning/losae-reasoning" --cache_path "$run_dir/reasoning-cache.sqlite" \
      "${server_tls[@]}"
    start perception "$build/services/perception/losae-perception" --label_map "$world" "${server_tls[@]}"
    for name in spot-sim planning reasoning perception; do wait_healthy "$name"; done
    start orchestrator "$build/services/orchestrator/losae-orchestrator" --db "$run_dir/orchestrator.db" \
      --robot_addr "127.0.0.1:${port[spot-sim]}" --reasoning_addr "127.0.0.1:${port[reasoning]}" \
      --planning_addr "127.0.0.1:${port[planning]}" --perception_addr "127.0.0.1:${port[perception]}" \
      --robot_username losae --robot_password_file "$run_dir/robot-password" "${server_tls[@]}" \
      "${service_tls[@]}" ${LOSAE_ORCHESTRATOR_FLAGS:-}
    wait_healthy orchestrator
    ;;
  down)
    for name in "${services[@]}"; do
      if is_running "$name"; then kill -TERM "$(cat "$run_dir/$name.pid")" 2>/dev/null || true; fi
    done
    for name in "${services[@]}"; do
      for _ in $(seq 1 150); do is_running "$name" || break; sleep 0.1; done
      if is_running "$name"; then kill -KILL "$(cat "$run_dir/$name.pid")" 2>/dev/null || true; fi
      rm -f "$run_dir/$name.pid"
    done
    echo "stack: down"
    ;;
  status)
    code=0
    for name in "${services[@]}"; do
      if is_running "$name" && "$probe" --addr "127.0.0.1:${port[$name]}" $(probe_tls "$name") >/dev/null 2>&1; then
        echo "  $name  SERVING  127.0.0.1:${port[$name]}  pid $(cat "$run_dir/$name.pid")"
      else
        echo "  $name  DOWN"; code=1
      fi
    done
    exit $code
    ;;
  logs)
    if [ $# -gt 0 ]; then tail -n 50 "$run_dir/$1.log"; else tail -n 10 "$run_dir"/*.log; fi
    ;;
  *) echo "usage: tools/stack.sh up [--world FILE] [--run-dir DIR] | down | status | logs [SERVICE]" >&2; exit 2 ;;
esac
