#!/usr/bin/env bash
# Checks a running stack end to end: every service's health, the orchestrator's API (with the
# given TLS files and token), every /metrics endpoint, and the object memory.
#   tools/ops/check-stack.sh [--host H] [--port-offset N] [--tls-dir DIR] [--token-file F] [--build-dir B]
# With --tls-dir, DIR holds ca.pem, client.pem and client.key (tools/make-dev-certs.sh).
# --port-offset (default $LOSAE_STACK_PORT_OFFSET, else 0) shifts every port as tools/stack.sh does.
# Exit 0 when everything answers; each failed check is printed.
set -uo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
host=127.0.0.1 tls_dir="" token_file="" build="${LOSAE_BUILD_DIR:-$root/build}"
offset="${LOSAE_STACK_PORT_OFFSET:-0}"
while [ $# -gt 0 ]; do
  case "$1" in
    --host) host="$2"; shift 2 ;;
    --port-offset) offset="$2"; shift 2 ;;
    --tls-dir) tls_dir="$2"; shift 2 ;;
    --token-file) token_file="$2"; shift 2 ;;
    --build-dir) build="$2"; shift 2 ;;
    *) echo "check-stack: unknown argument $1" >&2; exit 2 ;;
  esac
done
if ! [[ "$offset" =~ ^-?[0-9]+$ ]] || [ "$offset" -lt -9100 ] || [ "$offset" -gt 15000 ]; then
  echo "check-stack: the port offset must be an integer within -9100..15000, got \"$offset\"" >&2
  exit 2
fi
probe="$build/tools/health_probe/losae-health-probe"
cli="$build/tools/losae/losae"
tls=()
[ -n "$tls_dir" ] && tls=(--tls_ca "$tls_dir/ca.pem" --tls_cert "$tls_dir/client.pem" --tls_key "$tls_dir/client.key")
failures=0
check() {  # description command...
  local what="$1"; shift
  if out="$("$@" 2>&1)"; then echo "ok    $what"; else echo "FAIL  $what: $(echo "$out" | tail -n 1)"; failures=$((failures + 1)); fi
}
declare -A ports=([orchestrator]=$((50051 + offset)) [perception]=$((50052 + offset))
                  [reasoning]=$((50053 + offset)) [planning]=$((50054 + offset)))
declare -A names=([orchestrator]=losae.v1.SearchOrchestrator [perception]=losae.v1.PerceptionService
                  [reasoning]=losae.v1.ReasoningService [planning]=losae.v1.PlanningService)
for s in orchestrator perception reasoning planning; do
  check "$s health" env -u LOSAE_TLS_CERT -u LOSAE_TLS_KEY -u LOSAE_TLS_CA "$probe" \
    --addr "$host:${ports[$s]}" --service "${names[$s]}" "${tls[@]}"
done
# The simulator (plain gRPC health; a real robot has no such endpoint).
check "spot-sim health" "$probe" --addr "$host:$((50060 + offset))"
for m in $((9101 + offset)) $((9102 + offset)) $((9103 + offset)) $((9104 + offset)) $((9110 + offset)); do
  check "metrics :$m" bash -c "curl -sf http://$host:$m/metrics | grep -c '^grpc_server_started_total' >/dev/null"
done
token=()
[ -n "$token_file" ] && token=(--token_file "$token_file")
check "orchestrator API (ListObjects)" "$cli" objects --addr "$host:${ports[orchestrator]}" "${tls[@]}" "${token[@]}"
check "orchestrator API (ListEpisodes)" "$cli" episodes --addr "$host:${ports[orchestrator]}" --limit 1 "${tls[@]}" "${token[@]}"
if [ "$failures" -gt 0 ]; then echo "check-stack: $failures check(s) failed"; exit 1; fi
echo "check-stack: all checks passed"
