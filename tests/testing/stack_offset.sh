# Sourced by the tests that run tools/stack.sh beside other stacks:
#   free_stack_offset "OFFSET..." "PORT..."   prints the first offset none of whose ports (each
#                                             PORT + offset) anything listens on; fails if none.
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
