# Sourced by the tests that run tools/stack.sh beside other stacks:
#   free_stack_offset "OFFSET..." "PORT..."   prints the first offset none of whose ports (each
#                                             PORT + offset) anything listens on; fails if none.
#   stack_down_if_killed CLEANUP              once this test's shell is gone, however it ended,
#                                             takes its stack down and runs CLEANUP (sh -c).
# Offsets that put the stack outside Linux's ephemeral range (32768–60999), so no other test's
# connection or port-0 server can be sitting on them; and each port checked (a CI run once found
# one taken by something else on the machine).
port_in_use() { (exec 3<>"/dev/tcp/127.0.0.1/$1") 2>/dev/null; }
free_stack_offset() {
  local candidate base busy
  for candidate in $1; do
    busy=0
    for base in $2; do
      if port_in_use $((base + candidate)); then busy=1; break; fi
    done
    if [ "$busy" = 0 ]; then echo "$candidate"; return 0; fi
  done
  return 1
}

# ctest ends a test past its timeout with SIGKILL: no EXIT trap runs, and the stack it started
# would go on using the machine (a CI run's leftover sanitized services were still exploring a
# quarter of an hour later, slowing every test after them). A watcher outside the test's shell
# notices it is gone and takes the stack down (LOSAE_RUN_DIR and the offset are exported before).
stack_down_if_killed() {
  local test_shell=$$ cleanup="$1"
  (
    trap '' HUP INT TERM
    while kill -0 "$test_shell" 2>/dev/null; do sleep 1; done
    tools/stack.sh down || true
    sh -c "$cleanup" || true
  ) </dev/null >/dev/null 2>&1 &
}
