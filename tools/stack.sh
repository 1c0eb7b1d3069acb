#!/usr/bin/env bash
# The local stack: the five services as processes on loopback (ports of DESIGN §2), logs, data and
# pids in a run folder; the simulated Spot as the robot.
#   tools/stack.sh up [--world FILE] [--run-dir DIR] [--robots N] [--store sqlite|postgresql]
#                                                       start and wait for every health check
#   tools/stack.sh down | status | logs [SERVICE]
# --robots N: the simulator serves N robots on one farm (robot k's Spot API on 50060 + k), each with
# an orchestrator of its own (robot 0's on 50051, robot k's on 50080 + k, metrics 9120 + k), and
# with two or more, losae-fleet on 50055 (metrics 9105) splits a search between them (robots named
# robot-0 … robot-(N-1); its episodes in the run folder's fleet.db).
# --store postgresql: a PostgreSQL server of the stack's own (Debian's, initdb'd on first use, on
# 50090) holds every orchestrator's memory, episodes and learning — one memory for the fleet; with
# sqlite (the default) each orchestrator has its own file.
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
robots=1
store=sqlite
while [ $# -gt 0 ]; do
  case "$1" in
    --world) world="$2"; shift 2 ;;
    --run-dir) run_dir="$2"; shift 2 ;;
    --robots) robots="$2"; shift 2 ;;
    --store) store="$2"; shift 2 ;;
    *) if [ "$command" = logs ]; then break; fi; echo "stack.sh: unknown argument $1" >&2; exit 2 ;;
  esac
done
if ! [[ "$robots" =~ ^[0-9]+$ ]] || [ "$robots" -lt 1 ] || [ "$robots" -gt 16 ]; then
  echo "stack.sh: --robots must be within 1..16, got \"$robots\"" >&2; exit 2
fi
if [ "$store" != sqlite ] && [ "$store" != postgresql ]; then
  echo "stack.sh: --store must be sqlite or postgresql, got \"$store\"" >&2; exit 2
fi
build="${LOSAE_BUILD_DIR:-build}"
probe="$build/tools/health_probe/losae-health-probe"
services=(spot-sim planning reasoning perception orchestrator)
declare -A port=([spot-sim]=50060 [planning]=50054 [reasoning]=50053 [perception]=50052 [orchestrator]=50051
                 [postgres]=50090)
declare -A metrics=([spot-sim]=9110 [planning]=9104 [reasoning]=9103 [perception]=9102 [orchestrator]=9101)
declare -A health=([spot-sim]="" [planning]=losae.v1.PlanningService [reasoning]=losae.v1.ReasoningService
                   [perception]=losae.v1.PerceptionService [orchestrator]=losae.v1.SearchOrchestrator)
# A stack that is up says how many robots it has (down and status act on all of them).
if [ "$command" != up ] && [ -s "$run_dir/robots" ]; then robots="$(cat "$run_dir/robots")"; fi
for k in $(seq 1 $((robots - 1))); do
  services+=("orchestrator-$k")
  port[orchestrator-$k]=$((50080 + k)); metrics[orchestrator-$k]=$((9120 + k))
  health[orchestrator-$k]=losae.v1.SearchOrchestrator
done
if [ "$robots" -gt 1 ]; then
  services+=(fleet)
  port[fleet]=50055; metrics[fleet]=9105; health[fleet]=losae.v1.FleetService
fi
# LOSAE_STACK_PORT_OFFSET moves every port (tests run a second stack beside a developer's).
offset="${LOSAE_STACK_PORT_OFFSET:-0}"
# Every port must stay a port: gRPC 50051..50060 and metrics 9101..9110 shifted by the offset.
if ! [[ "$offset" =~ ^-?[0-9]+$ ]] || [ "$offset" -lt -9100 ] || [ "$offset" -gt 15000 ]; then
  echo "stack.sh: LOSAE_STACK_PORT_OFFSET must be an integer within -9100..15000 (every port stays within 1..65535), got \"$offset\"" >&2
  exit 2
fi
for name in "${!port[@]}"; do
  port[$name]=$((port[$name] + offset))
  if [ -n "${metrics[$name]:-}" ]; then metrics[$name]=$((metrics[$name] + offset)); fi
done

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

# The stack's PostgreSQL server: Debian's programs, a cluster initdb'd on first use (trust
# authentication for the user losae, loopback only), as the postgres user when run as root (initdb
# refuses root), in a folder that user can reach.
pg_bin() { ls -d /usr/lib/postgresql/*/bin 2>/dev/null | sort -V | tail -n 1; }
pg_as=()
pg_dir="$run_dir/postgres"
if [ "$(id -u)" -eq 0 ]; then
  pg_as=(runuser -u postgres --)
  # Named by the run folder's absolute path, the same before `up` makes the folder as after (a
  # fresh checkout's run/ does not exist yet at the first up; `down` must find the same cluster).
  pg_dir="/tmp/losae-stack-pg-$(printf '%s' "$(realpath -m "$run_dir")" | sha1sum | cut -c1-10)"
fi
store_uri="postgresql://losae@127.0.0.1:${port[postgres]}/losae"
start_postgres() {
  local bin; bin="$(pg_bin)"
  if [ -z "$bin" ]; then echo "stack.sh: no PostgreSQL server (tools/setup-deps.sh installs it)" >&2; exit 1; fi
  if [ ! -s "$pg_dir/data/PG_VERSION" ]; then
    mkdir -p "$pg_dir"
    if [ ${#pg_as[@]} -gt 0 ]; then chown postgres "$pg_dir"; fi
    echo "$pg_dir" >"$run_dir/postgres-dir"  # the cluster survives down (the fleet's memory)
    "${pg_as[@]}" env -C /tmp "$bin/initdb" -D "$pg_dir/data" -U losae --auth=trust --no-locale \
      --encoding=UTF8 >"$run_dir/postgres-initdb.log" 2>&1
  fi
  if ! "${pg_as[@]}" env -C /tmp "$bin/pg_ctl" -D "$pg_dir/data" status >/dev/null 2>&1; then
    "${pg_as[@]}" env -C /tmp "$bin/pg_ctl" -D "$pg_dir/data" -l "$pg_dir/server.log" -w -t 60 \
      -o "-p ${port[postgres]} -c listen_addresses=127.0.0.1 -k $pg_dir" start >/dev/null
  fi
  if ! psql -h 127.0.0.1 -p "${port[postgres]}" -U losae -d postgres -tAc \
         "SELECT 1 FROM pg_database WHERE datname = 'losae'" | grep -q 1; then
    psql -h 127.0.0.1 -p "${port[postgres]}" -U losae -d postgres -qc "CREATE DATABASE losae"
  fi
  echo "  postgres serving on 127.0.0.1:${port[postgres]} ($store_uri)"
}
stop_postgres() {
  local bin; bin="$(pg_bin)"
  if [ -n "$bin" ] && [ -s "$pg_dir/data/PG_VERSION" ]; then
    "${pg_as[@]}" env -C /tmp "$bin/pg_ctl" -D "$pg_dir/data" -m fast -w stop >/dev/null 2>&1 || true
  fi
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
    echo "$robots" >"$run_dir/robots"
    echo "$store" >"$run_dir/store"
    if [ "$store" = postgresql ]; then start_postgres; fi
    start spot-sim "$build/services/spot_sim/losae-spot-sim" --world "$world" --username losae \
      --password_file "$run_dir/robot-password" --sim_control --robots "$robots"
    start planning "$build/services/planning/losae-planning" "${server_tls[@]}"
    start reasoning "$build/services/reasoning/losae-reasoning" --cache_path "$run_dir/reasoning-cache.sqlite" \
      "${server_tls[@]}"
    start perception "$build/services/perception/losae-perception" --label_map "$world" "${server_tls[@]}"
    for name in spot-sim planning reasoning perception; do wait_healthy "$name"; done
    for k in $(seq 0 $((robots - 1))); do
      name=orchestrator
      if [ "$k" -gt 0 ]; then name="orchestrator-$k"; fi
      store_flags=(--db "$run_dir/$name.db")
      if [ "$store" = postgresql ]; then store_flags=(--store "$store_uri"); fi
      start "$name" "$build/services/orchestrator/losae-orchestrator" "${store_flags[@]}" \
        --robot_addr "127.0.0.1:$((port[spot-sim] + k))" --reasoning_addr "127.0.0.1:${port[reasoning]}" \
        --planning_addr "127.0.0.1:${port[planning]}" --perception_addr "127.0.0.1:${port[perception]}" \
        --robot_username losae --robot_password_file "$run_dir/robot-password" "${server_tls[@]}" \
        "${service_tls[@]}" ${LOSAE_ORCHESTRATOR_FLAGS:-}
    done
    for k in $(seq 0 $((robots - 1))); do
      if [ "$k" -eq 0 ]; then wait_healthy orchestrator; else wait_healthy "orchestrator-$k"; fi
    done
    if [ "$robots" -gt 1 ]; then
      fleet_robots="robot-0=127.0.0.1:${port[orchestrator]}"
      for k in $(seq 1 $((robots - 1))); do
        fleet_robots+=",robot-$k=127.0.0.1:${port[orchestrator-$k]}"
      done
      start fleet "$build/services/fleet/losae-fleet" --robots "$fleet_robots" \
        --reasoning_addr "127.0.0.1:${port[reasoning]}" --store "sqlite:$run_dir/fleet.db" \
        "${server_tls[@]}" "${service_tls[@]}"
      wait_healthy fleet
    fi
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
    if [ "$(cat "$run_dir/store" 2>/dev/null)" = postgresql ]; then stop_postgres; fi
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
