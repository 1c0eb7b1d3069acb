#!/usr/bin/env bash
# Two robots on one farm, their orchestrators on one PostgreSQL memory (tools/stack.sh --robots 2
# --store postgresql): robot B searches a farm only robot A explored and finds the target with no
# exploration of its own; each sees the other's episodes; both exploring at once leave one entry
# per object (checked against the simulator's truth: nothing duplicated, nothing lost); the
# database restarted mid-episode, the episode still ends in its right state in it. Then the fleet
# (losae-fleet) splits a search between the two; one robot's orchestrator killed mid-search, the
# other searches what it left and finds the target.
#   fleet_store_test.sh ROOT BUILD_DIR
set -euo pipefail
root="$1" build="$2"
cd "$root"
work="$(mktemp -d)"
chmod 755 "$work"
# Ports 62051… (tests/testing/stack_tests.sh), the second robot's and the database's too.
. "$root/tests/testing/stack_tests.sh"
if ! offset="$(free_stack_offset "12000 12200 12400 12600 12800" \
                 "50051 50052 50053 50054 50055 50060 50061 50081 50090 9101 9102 9103 9104 9105 9110 9121")"; then
  echo "FAIL  no free port offset among 12000..12800"; exit 1
fi
export LOSAE_BUILD_DIR="$build" LOSAE_RUN_DIR="$work/stack" LOSAE_STACK_PORT_OFFSET=$offset
# The instant simulator's wall clock is the computer's, not a robot's: times learned from it would
# price the robot that has done more (robot A, the explorer) at hundreds of times its peer, and
# the fleet's split would give it every waypoint. Both robots are priced at the defaults.
export LOSAE_ORCHESTRATOR_FLAGS="${LOSAE_ORCHESTRATOR_FLAGS:---learn_times=false}"
# The tiny farm: the sanitizer passes run this too (campus figures: docs/configuration.md).
world=tools/worlds/tiny.json
cleanup() {
  tools/stack.sh down >/dev/null 2>&1 || true
  if [ -s "$work/stack/postgres-dir" ]; then rm -rf "$(cat "$work/stack/postgres-dir")"; fi
  rm -rf "$work"
}
trap cleanup EXIT
stack_down_if_killed "if [ -s '$work/stack/postgres-dir' ]; then rm -rf \"\$(cat '$work/stack/postgres-dir')\"; fi; rm -rf '$work'"
cli="$build/tools/losae/losae"
robot_a="127.0.0.1:$((50051 + offset))" robot_b="127.0.0.1:$((50081 + offset))"
sim_a="127.0.0.1:$((50060 + offset))" sim_b="127.0.0.1:$((50061 + offset))"
fleet="127.0.0.1:$((50055 + offset))"
failures=0
pass() { echo "ok    $1"; }
fail() { echo "FAIL  $1"; failures=$((failures + 1)); }

tools/stack.sh up --world "$world" --robots 2 --store postgresql

# The memory against the farm: "remembered matched true" (each remembered object, gone ones aside,
# matched to an unmatched true one of its label within 0.5 m).
memory_against_truth() {
  python3 - "$cli" "$1" "$2" <<'PY'
import json, math, subprocess, sys
cli, orchestrator, sim = sys.argv[1:4]
truth = json.loads(subprocess.check_output([cli, "sim", "truth", "--addr", sim]))["objects"]
memory = json.loads(subprocess.check_output([cli, "objects", "--json", "--addr", orchestrator]))
objects = [o for o in memory.get("objects", []) if o.get("state", "present") != "gone"]
at = lambda o: (o.get("position", {}).get("x", 0.0), o.get("position", {}).get("y", 0.0))
used, matched = set(), 0
for o in objects:
    near = [(math.dist(at(o), at(t)), i) for i, t in enumerate(truth)
            if i not in used and t["label"] == o["label"] and math.dist(at(o), at(t)) <= 0.5]
    if near:
        used.add(min(near)[1]); matched += 1
print(len(objects), matched, len(truth))
PY
}

"$cli" explore --addr "$robot_a" >"$work/explore-a.log" 2>&1
read -r remembered matched truth < <(memory_against_truth "$robot_a" "$sim_a")
if [ "$remembered" -ge 4 ] && [ "$remembered" = "$matched" ]; then
  pass "robot A explored: $remembered objects remembered, all on the farm ($truth there)"
else
  fail "robot A's exploration: $remembered remembered, $matched of them on the farm"
fi
objects_b="$("$cli" objects --json --addr "$robot_b" | python3 -c 'import json,sys; print(len(json.load(sys.stdin).get("objects", [])))')"
if [ "$objects_b" = "$remembered" ]; then pass "robot B's orchestrator reads the same memory ($objects_b objects)"
else fail "robot B's orchestrator reads $objects_b objects, robot A's $remembered"; fi

"$cli" sim place --world "$world" --trial 0 --addr "$sim_b" >/dev/null
if "$cli" find nails --addr "$robot_b" >"$work/find-b.log" 2>&1 && grep -q "ended       found" "$work/find-b.log"; then
  pass "robot B found the nails on a farm it never explored ($(grep -c '^  stop' "$work/find-b.log") stop(s))"
else
  fail "robot B did not find the nails: $(tail -n 3 "$work/find-b.log")"
fi
if "$cli" episodes --addr "$robot_a" | grep -q "nails .*SUCCEEDED"; then
  pass "robot A's orchestrator lists robot B's episode, SUCCEEDED"
else
  fail "robot A's orchestrator does not list robot B's episode: $("$cli" episodes --addr "$robot_a" | head -n 3)"
fi

# Both explore at once into the one memory.
"$cli" forget --all --addr "$robot_a" >/dev/null
"$cli" explore --addr "$robot_a" >"$work/explore-a2.log" 2>&1 &
explorer_a=$!
"$cli" explore --addr "$robot_b" >"$work/explore-b2.log" 2>&1
wait "$explorer_a"
read -r remembered matched truth < <(memory_against_truth "$robot_a" "$sim_a")
# The nails robot B carried back are wherever its gripper put them; every other object is on the
# farm where it lies.
if [ "$remembered" = "$matched" ] && [ "$matched" -ge $((truth - 1)) ]; then
  pass "both explored at once: $remembered objects, each once and on the farm ($truth there)"
else
  fail "both explored at once: $remembered remembered, $matched on the farm, $truth there"
fi

# The database restarts while robot A searches the yard (d, e: no nails there), walking in real
# time: the episode goes on
# from the memory it read, ends while the database is down, and its last record is written once
# it is back — robot B's orchestrator, which reads the database, shows it NOT_FOUND.
newest_b() {  # "id state" of robot B's newest episode, "none none" when B cannot say
  { "$cli" episodes --json --limit 1 --addr "$robot_b" 2>/dev/null || true; } | python3 -c '
import json, sys
try:
    episodes = json.load(sys.stdin).get("episodes", [])
except ValueError:
    episodes = []
print(episodes[0]["id"], episodes[0].get("state", "")) if episodes else print("none none")'
}
pg_ctl_as() {
  local bin pg_dir; bin="$(ls -d /usr/lib/postgresql/*/bin | sort -V | tail -n 1)"
  pg_dir="$(cat "$work/stack/postgres-dir" 2>/dev/null || echo "$work/stack/postgres")"
  local as=(); if [ "$(id -u)" -eq 0 ]; then as=(runuser -u postgres --); fi
  "${as[@]}" env -C /tmp "$bin/pg_ctl" -D "$pg_dir/data" -l "$pg_dir/server.log" -w -m fast \
    -o "-p $((50090 + offset)) -c listen_addresses=127.0.0.1 -k $pg_dir" "$@" >/dev/null
}
"$cli" sim place --world "$world" --trial 0 --addr "$sim_a" >/dev/null
"$cli" sim speed 1 --addr "$sim_a" >/dev/null
read -r before _ < <(newest_b) || true
"$cli" find nails --waypoints d,e --no_grasp --addr "$robot_a" >"$work/find-a.log" 2>&1 &
finder=$!
sleep 2
pg_ctl_as stop
sleep 15
pg_ctl_as start
wait "$finder" || true
saves_failed="$(grep -c 'cannot save the episode' "$work/stack/orchestrator.log" || true)"
state=""
for _ in $(seq 1 40); do
  read -r id state < <(newest_b) || true
  if [ "$id" != "$before" ] && [ "$state" = EPISODE_STATE_NOT_FOUND ]; then break; fi
  sleep 0.5
done
if [ "$saves_failed" -gt 0 ] && [ "$id" != "$before" ] && [ "$state" = EPISODE_STATE_NOT_FOUND ] &&
   grep -q "ended       coverage complete" "$work/find-a.log"; then
  pass "database restarted mid-episode: robot A's search ended NOT_FOUND ($saves_failed saves waited) and the database has it so"
else
  fail "database restarted mid-episode: $saves_failed saves waited, robot B reads $id $state; robot A's find: $(tail -n 2 "$work/find-a.log")"
fi

# The fleet explores: the waypoints split between both robots, the memory rebuilt once.
"$cli" forget --all --addr "$robot_a" >/dev/null
"$cli" explore --fleet --json --addr "$fleet" >"$work/fleet-explore.json" 2>"$work/fleet-explore.log" || true
# "robots that sent events, and whether the last event is the fleet's done one".
read -r explorers fleet_done < <(python3 -c 'import json,sys
text, events, at = open(sys.argv[1]).read(), [], 0
decoder = json.JSONDecoder()
while text[at:].strip():
    at += len(text[at:]) - len(text[at:].lstrip())
    event, at = decoder.raw_decode(text, at)
    events.append(event)
robots = {e.get("robot", "") for e in events} - {""}
last = events[-1] if events else {}
print(len(robots), "yes" if last.get("done") and not last.get("robot") else "no")' "$work/fleet-explore.json")
read -r remembered matched truth < <(memory_against_truth "$robot_a" "$sim_a")
if [ "$explorers" = 2 ] && [ "$fleet_done" = yes ] && [ "$remembered" = "$matched" ] &&
   [ "$matched" -ge $((truth - 1)) ]; then
  pass "the fleet explored with both robots: $remembered objects, each once and on the farm ($truth there)"
else
  fail "the fleet's exploration: $explorers robots, $remembered remembered, $matched on the farm, $truth there; $(tail -n 2 "$work/fleet-explore.log")"
fi

# The fleet: both robots take part; the one whose share holds the target's waypoint (b) loses its
# orchestrator (kill -9) while it walks in real time, and the other finds the nails.
fleet_json() { "$cli" "$@" --fleet --json --addr "$fleet" 2>/dev/null || true; }
"$cli" sim place --world "$world" --trial 0 --addr "$sim_b" >/dev/null
"$cli" sim speed 1 --addr "$sim_a" >/dev/null
"$cli" sim speed 1 --addr "$sim_b" >/dev/null
"$cli" find nails --fleet --no_grasp --addr "$fleet" >"$work/fleet-find.log" 2>&1 &
fleet_finder=$!
victim=""
for _ in $(seq 1 100); do
  id="$(fleet_json episodes --limit 1 | python3 -c 'import json,sys
e=json.load(sys.stdin).get("episodes",[]); print(e[0]["id"] if e else "")' 2>/dev/null || true)"
  if [ -n "$id" ]; then
    victim="$(fleet_json episode "$id" | python3 -c 'import json,sys
parts=json.load(sys.stdin).get("parts",[])
ready=len(parts)>=2 and all(p.get("episode_id") for p in parts)
print(next((p["robot"] for p in parts if "b" in p.get("waypoint_ids",[])), "") if ready else "")' 2>/dev/null || true)"
  fi
  if [ -n "$victim" ]; then break; fi
  sleep 0.1
done
case "$victim" in
  robot-0) victim_service=orchestrator survivor=robot-1 ;;
  robot-1) victim_service=orchestrator-1 survivor=robot-0 ;;
  *) victim_service="" survivor="" ;;
esac
if [ -n "$victim_service" ]; then
  kill -KILL "$(cat "$work/stack/$victim_service.pid")"
  wait "$fleet_finder" || true
  if grep -q "ended       found" "$work/fleet-find.log" && grep -q "robot       $survivor" "$work/fleet-find.log"; then
    pass "fleet search: $victim's orchestrator killed mid-search, $survivor found the nails ($(grep -c '^  part' "$work/fleet-find.log") parts)"
  else
    fail "fleet search after killing $victim's orchestrator: $(grep -E 'outcome|robot|part|ended' "$work/fleet-find.log" | tr '\n' ' ')"
  fi
  tools/stack.sh up --world "$world" --robots 2 --store postgresql >/dev/null
else
  wait "$fleet_finder" || true
  fail "fleet search: no part of the fleet's episode held waypoint b while it ran: $(tail -n 5 "$work/fleet-find.log")"
fi
# The fleet's channel to the restarted orchestrator connects again within its backoff (2 s at most).
for _ in $(seq 1 50); do
  robots_answering="$("$cli" robots --json --addr "$fleet" | python3 -c 'import json,sys
print(sum(1 for r in json.load(sys.stdin).get("robots",[]) if r.get("reachable")))')"
  if [ "$robots_answering" = 2 ]; then break; fi
  sleep 0.2
done
if [ "$robots_answering" = 2 ]; then pass "the fleet lists both robots answering once the orchestrator is back"
else fail "the fleet lists $robots_answering robots answering"; fi

if [ "$failures" -gt 0 ]; then echo "$failures check(s) failed"; exit 1; fi
echo "all checks passed"
