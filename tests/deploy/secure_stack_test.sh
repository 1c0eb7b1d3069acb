#!/usr/bin/env bash
# The local stack with TLS, mutual TLS, bearer tokens and a rate limit, as ops would run it:
# the CLI with the right certificate and token works; without a client certificate it is refused;
# without a token the orchestrator says UNAUTHENTICATED; a client over its rate gets
# RESOURCE_EXHAUSTED while another is unaffected; every metric the dashboards and alert rules
# query is exported by the running services.
#   secure_stack_test.sh ROOT BUILD_DIR
set -euo pipefail
root="$1" build="$2"
cd "$root"
work="$(mktemp -d)"
# Ports 61051… and 20101… (tests/testing/stack_tests.sh).
. "$root/tests/testing/stack_tests.sh"
if ! offset="$(free_stack_offset "11000 11200 11400 11600 11800" \
                 "50051 50052 50053 50054 50060 9101 9102 9103 9104 9110")"; then
  echo "FAIL  no free port offset among 11000..11800"; exit 1
fi
export LOSAE_BUILD_DIR="$build" LOSAE_RUN_DIR="$work/stack" LOSAE_STACK_PORT_OFFSET=$offset
export LOSAE_WORLD=tools/worlds/tiny.json
cleanup() { tools/stack.sh down >/dev/null 2>&1 || true; rm -rf "$work"; }
trap cleanup EXIT
stack_down_if_killed "rm -rf '$work'"
cli="$build/tools/losae/losae"
addr="127.0.0.1:$((50051 + LOSAE_STACK_PORT_OFFSET))"
failures=0
pass() { echo "ok    $1"; }
fail() { echo "FAIL  $1"; failures=$((failures + 1)); }

tools/make-dev-certs.sh "$work/certs" >/dev/null
token_a="tablet-$(head -c 18 /dev/urandom | base64 | tr -d '/+=')"
token_b="ops-$(head -c 18 /dev/urandom | base64 | tr -d '/+=')"
token_c="check-$(head -c 18 /dev/urandom | base64 | tr -d '/+=')"
printf '# test tokens\ntablet:%s\nops:%s\nchecker:%s\n' "$token_a" "$token_b" "$token_c" >"$work/tokens"
echo "$token_c" >"$work/token-c"
echo "$token_a" >"$work/token-a"
echo "$token_b" >"$work/token-b"
echo "not-a-valid-token-at-all" >"$work/token-wrong"
export LOSAE_STACK_TLS_DIR="$work/certs" LOSAE_AUTH_TOKENS_FILE="$work/tokens"
# A small limit so the test can go over it: a burst of 4, then one call every 5 s.
export LOSAE_ORCHESTRATOR_FLAGS="--rate_limit_rps 0.2 --rate_limit_burst 4"
tools/stack.sh up >/dev/null

tls=(--tls_ca "$work/certs/ca.pem" --tls_cert "$work/certs/client.pem" --tls_key "$work/certs/client.key")
run() { "$cli" "$@" >"$work/out" 2>&1; }

# 1. The right certificate and token.
if run objects --addr "$addr" "${tls[@]}" --token_file "$work/token-a"; then pass "CLI with certificate and token"
else fail "CLI with certificate and token: $(cat "$work/out")"; fi
# 2. TLS but no client certificate: the handshake is refused.
if run objects --addr "$addr" --tls_ca "$work/certs/ca.pem" --token_file "$work/token-b"; then
  fail "a client without a certificate was served"
elif grep -q "UNAVAILABLE" "$work/out"; then pass "no client certificate → refused ($(tail -n 1 "$work/out" | cut -c1-100))"
else fail "no client certificate: unexpected error $(cat "$work/out")"; fi
# 3. Plaintext to a TLS server: refused.
if run objects --addr "$addr" --token_file "$work/token-b"; then fail "a plaintext client was served"
else pass "plaintext client → refused"; fi
# 4. Certificate, no token / a wrong token: UNAUTHENTICATED, and the token is not echoed.
if run objects --addr "$addr" "${tls[@]}"; then fail "a client without a token was served"
elif grep -q "UNAUTHENTICATED" "$work/out"; then pass "no token → UNAUTHENTICATED"
else fail "no token: $(cat "$work/out")"; fi
if run objects --addr "$addr" "${tls[@]}" --token_file "$work/token-wrong"; then fail "a wrong token was accepted"
elif grep -q "UNAUTHENTICATED" "$work/out" && ! grep -q "not-a-valid-token" "$work/out"; then
  pass "wrong token → UNAUTHENTICATED (token not echoed)"
else fail "wrong token: $(cat "$work/out")"; fi
# A search end to end: the orchestrator reaches perception, reasoning and planning over mutual TLS.
sim="127.0.0.1:$((50060 + LOSAE_STACK_PORT_OFFSET))"
if run explore --addr "$addr" "${tls[@]}" --token_file "$work/token-b" &&
   "$cli" sim place --world "$LOSAE_WORLD" --trial 0 --addr "$sim" --token_file "$work/token-b" >/dev/null 2>&1 &&
   run find nails --no_grasp --no_return --addr "$addr" "${tls[@]}" --token_file "$work/token-b" &&
   grep -q "SUCCEEDED" "$work/out"; then
  pass "explore and find through mutual TLS between the services"
else fail "explore/find over TLS: $(tail -n 3 "$work/out")"; fi
# The CLI's direct calls to the other services speak (mutual) TLS too.
reasoning="127.0.0.1:$((50053 + LOSAE_STACK_PORT_OFFSET))"
if run score --target drill --seen "hammer,shovel" --addr "$reasoning" "${tls[@]}" --token_file "$work/token-b"; then
  pass "losae score to reasoning over mutual TLS"
else fail "losae score over mutual TLS: $(cat "$work/out")"; fi
# Every service requires a token, not only the orchestrator: reasoning (the LLM key's spending) and
# the simulator's SimControl (faults, estop) too.
if run score --target drill --seen "hammer,shovel" --addr "$reasoning" "${tls[@]}"; then
  fail "reasoning served a client without a token"
elif grep -Eq 'UNAUTHENTICATED|missing "authorization' "$work/out"; then pass "reasoning without a token → UNAUTHENTICATED"
else fail "reasoning without a token: $(cat "$work/out")"; fi
if "$cli" sim truth --addr "$sim" >"$work/out" 2>&1; then fail "SimControl served a client without a token"
elif grep -q "UNAUTHENTICATED" "$work/out"; then pass "SimControl without a token → UNAUTHENTICATED"
else fail "SimControl without a token: $(cat "$work/out")"; fi
if run score --target drill --seen "hammer,shovel" --addr "$reasoning" --tls_ca "$work/certs/ca.pem"; then
  fail "reasoning served a client without a certificate"
else pass "reasoning refuses a client without a certificate"; fi
# 5. Health stays open to any client with a certificate, token or not.
if "$build/tools/health_probe/losae-health-probe" --addr "$addr" --service losae.v1.SearchOrchestrator \
     "${tls[@]}" >/dev/null 2>&1; then pass "health check needs no token"
else fail "health check without a token failed"; fi
# 6. Rate limit: client "tablet" (one call used above) goes over its burst; "ops" (two used) is
#    unaffected.
limited=0 told_when=0
for _ in 1 2 3 4 5 6 7 8; do
  if ! run episodes --addr "$addr" "${tls[@]}" --token_file "$work/token-a" --limit 1; then
    grep -q "RESOURCE_EXHAUSTED" "$work/out" && limited=$((limited + 1))
    grep -q "details: RATE_LIMITED (client=tablet); retry after [0-9.]*m\?s" "$work/out" &&
      told_when=$((told_when + 1))
  fi
done
if [ "$limited" -ge 1 ]; then pass "tablet over its rate → RESOURCE_EXHAUSTED ($limited of 8 calls)"
else fail "tablet made 8 calls in a burst of 4 without RESOURCE_EXHAUSTED"; fi
if [ "$limited" -ge 1 ] && [ "$told_when" -eq "$limited" ]; then
  pass "each refusal says why and when to retry (ErrorInfo RATE_LIMITED, RetryInfo)"
else fail "$told_when of $limited refusals had RATE_LIMITED and a retry delay: $(cat "$work/out")"; fi
# (The address, token and CA from the CLI's own variables, as an operator's shell sets them.)
if LOSAE_CLI_ADDR="$addr" LOSAE_CLI_TOKEN_FILE="$work/token-b" LOSAE_CLI_TLS_CA="$work/certs/ca.pem" \
   LOSAE_CLI_TLS_CERT="$work/certs/client.pem" LOSAE_CLI_TLS_KEY="$work/certs/client.key" \
   run episodes --limit 1; then
  pass "ops unaffected by tablet's limit (connected by LOSAE_CLI_* variables)"
else fail "ops was refused: $(cat "$work/out")"; fi
# 7. The rejections are counted on /metrics.
metrics="http://127.0.0.1:$((9101 + LOSAE_STACK_PORT_OFFSET))/metrics"
# (Scraped into a file first: with pipefail, grep -q quitting early would fail curl's side.)
curl -sf "$metrics" >"$work/metrics" || true
if grep -Eq 'losae_requests_rejected_total\{api="losae.v1.SearchOrchestrator",reason="rate_limited"\} [1-9]' "$work/metrics"; then
  pass "rejections counted in losae_requests_rejected_total"
else fail "losae_requests_rejected_total did not count the rate-limited calls"; fi
# 8. No secret in any log.
if grep -rqF -e "$token_a" -e "$token_b" "$work/stack"/*.log || grep -rqF "$(cat "$work/stack/robot-password")" "$work/stack"/*.log; then
  fail "a token or the robot password appears in a service log"
else pass "no token or password in the logs"; fi
# 9. Every metric the dashboards and alert rules query is exported by the running stack.
urls=()
for m in 9101 9102 9103 9104 9110; do urls+=("http://127.0.0.1:$((m + LOSAE_STACK_PORT_OFFSET))/metrics"); done
if /usr/bin/python3 tests/deploy/check_deploy.py metrics "$root" "${urls[@]}" >"$work/out" 2>&1; then
  pass "dashboard and alert metrics exported: $(grep checked "$work/out")"
else fail "metric names: $(cat "$work/out")"; fi

# 10. The ops check of a stack on a port offset, with TLS and a token of its own.
if tools/ops/check-stack.sh --port-offset "$LOSAE_STACK_PORT_OFFSET" --tls-dir "$work/certs" \
     --token-file "$work/token-c" --build-dir "$build" >"$work/out" 2>&1; then
  pass "tools/ops/check-stack.sh on the offset stack: $(tail -n 1 "$work/out")"
else fail "check-stack: $(grep FAIL "$work/out" | head -n 3)"; fi
if [ "$failures" -gt 0 ]; then echo "$failures check(s) failed"; tools/stack.sh logs orchestrator || true; exit 1; fi
echo "all checks passed"
