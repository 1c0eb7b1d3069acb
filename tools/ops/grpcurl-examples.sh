#!/usr/bin/env bash
# grpcurl against a running stack, one example per RPC ops scripts use. Server reflection
# describes every service, so no .proto files are needed.
#   tools/ops/grpcurl-examples.sh health|list|describe|objects|farm|find TARGET|watch ID|live ID|cancel ID|episodes
#                                 episode-page TARGET [TOKEN]|objects-page [TOKEN]|found-image ID FILE.jpg
#                                 grasp-image ID FILE.jpg|episode-map ID FILE.png|farm-map FILE.png
# Environment: LOSAE_ADDR (default 127.0.0.1:50051); with TLS LOSAE_OPS_CA, LOSAE_OPS_CERT,
# LOSAE_OPS_KEY; with tokens LOSAE_OPS_TOKEN_FILE (the token is read from the file and handed to
# grpcurl in its environment, -expand-headers: no command line, so no `ps`, shows it).
set -euo pipefail
command -v grpcurl >/dev/null || { echo "grpcurl is not installed (https://github.com/fullstorydev/grpcurl)" >&2; exit 2; }
addr="${LOSAE_ADDR:-127.0.0.1:50051}"
opts=()
if [ -n "${LOSAE_OPS_CA:-}" ]; then
  opts+=(-cacert "$LOSAE_OPS_CA")
  [ -n "${LOSAE_OPS_CERT:-}" ] && opts+=(-cert "$LOSAE_OPS_CERT" -key "$LOSAE_OPS_KEY")
else
  opts+=(-plaintext)
fi
if [ -n "${LOSAE_OPS_TOKEN_FILE:-}" ]; then
  [ -r "$LOSAE_OPS_TOKEN_FILE" ] || { echo "cannot read LOSAE_OPS_TOKEN_FILE $LOSAE_OPS_TOKEN_FILE" >&2; exit 2; }
  LOSAE_OPS_BEARER="$(tr -d '[:space:]' <"$LOSAE_OPS_TOKEN_FILE")"
  export LOSAE_OPS_BEARER
  # shellcheck disable=SC2016  # expanded by grpcurl, not by the shell
  opts+=(-expand-headers -H 'authorization: Bearer ${LOSAE_OPS_BEARER}')
fi
api=losae.v1.SearchOrchestrator
# grpcurl prints each event as indented JSON; a "}" alone closes one.
# Saves a bytes field of grpcurl's JSON reply (base64) to a file: python3 -c "$save_py" FIELD FILE.
# Without a reply (grpcurl said why above) or without the field, it says so and exits 1.
read -r -d '' save_py <<'PY' || true
import base64, json, sys
field, out = sys.argv[1], sys.argv[2]
text = sys.stdin.read()
if not text.strip():
    sys.exit("no reply to save (grpcurl's error is above)")
try:
    reply = json.loads(text)
except ValueError as e:
    sys.exit("the reply is not JSON: %s" % e)
if not reply.get(field):
    sys.exit("the reply has no %s (nothing to save)" % field)
open(out, "wb").write(base64.b64decode(reply[field]))
print("wrote", out)
PY
read -r -d '' live_map_py <<'PY' || true
import json, sys
text = ""
for line in sys.stdin:
    text += line
    if line.rstrip() != "}":
        continue
    event, text = json.loads(text), ""
    pose = event.get("robotPose", {})
    route = " ".join(w["id"] for w in event.get("routeAhead", [])) or "-"
    print("%-12s %-4s (%6.1f, %6.1f) to %-8s route %s  %5.0f s left" % (
        event.get("state", "")[len("EPISODE_STATE_"):], "live" if event.get("live") else "",
        pose.get("x", 0), pose.get("y", 0), event.get("currentWaypointId", "-"), route,
        event.get("secondsLeft", 0)))
PY
case "${1:-}" in
  health)   grpcurl "${opts[@]}" -d '{"service": "losae.v1.SearchOrchestrator"}' "$addr" grpc.health.v1.Health/Check ;;
  list)     grpcurl "${opts[@]}" "$addr" list ;;
  describe) grpcurl "${opts[@]}" "$addr" describe "$api" ;;
  objects)  grpcurl "${opts[@]}" -d '{}' "$addr" "$api/ListObjects" ;;
  # The farm as data: waypoints (map frame) with rooms, edges, rooms, remembered objects.
  farm)     grpcurl "${opts[@]}" -d '{}' "$addr" "$api/GetFarm" ;;
  episodes) grpcurl "${opts[@]}" -d '{"limit": 10}' "$addr" "$api/ListEpisodes" ;;
  # A page of 5 episodes of one target started since a date; pass the reply's next_page_token (with
  # the same filters) as the third argument for the next page.
  episode-page) grpcurl "${opts[@]}" -d "{\"page_size\": 5, \"target_label\": \"${2:?target}\", \"started_after\": \"2026-01-01T00:00:00Z\", \"page_token\": \"${3:-}\"}" "$addr" "$api/ListEpisodes" ;;
  # Remembered objects 20 at a time; pass the reply's next_page_token for the next page.
  objects-page) grpcurl "${opts[@]}" -d "{\"page_size\": 20, \"page_token\": \"${2:-}\"}" "$addr" "$api/ListObjects" ;;
  # The view a failed grasp was tried from (Episode.grasp_image), a JPEG.
  grasp-image) grpcurl "${opts[@]}" -d "{\"episode_id\": \"${2:?episode id}\"}" "$addr" "$api/GetEpisode" |
                 python3 -c "$save_py" graspImage "${3:?output JPEG}" ;;
  # The picture of the find (Episode.found_image), a JPEG.
  found-image) grpcurl "${opts[@]}" -d "{\"episode_id\": \"${2:?episode id}\"}" "$addr" "$api/GetEpisode" |
                 python3 -c "$save_py" foundImage "${3:?output JPEG}" ;;
  find)     grpcurl "${opts[@]}" -d "{\"target_label\": \"${2:?target}\"}" "$addr" "$api/FindObject" ;;
  watch)    grpcurl "${opts[@]}" -d "{\"episode_id\": \"${2:?episode id}\"}" "$addr" "$api/WatchEpisode" ;;
  # The live map of an episode: pose, stop, route ahead and seconds left, one line per event.
  live)     grpcurl "${opts[@]}" -d "{\"episode_id\": \"${2:?episode id}\"}" "$addr" "$api/WatchEpisode" |
              python3 -c "$live_map_py" ;;
  # Pictures: the PNG comes base64-encoded in grpcurl's JSON. Width and height: 64..4096, 0 = 1100 × 800.
  episode-map) grpcurl "${opts[@]}" -d "{\"episode_id\": \"${2:?episode id}\", \"width\": 1100}" "$addr" "$api/GetEpisodeMap" |
                 python3 -c "$save_py" png "${3:?output PNG}" ;;
  farm-map) grpcurl "${opts[@]}" -d '{"width": 1100, "height": 800}' "$addr" "$api/GetFarmMap" |
              python3 -c "$save_py" png "${2:?output PNG}" ;;
  cancel)   grpcurl "${opts[@]}" -d "{\"episode_id\": \"${2:?episode id}\"}" "$addr" "$api/CancelEpisode" ;;
  *) sed -n 2,11p "$0" >&2; exit 2 ;;
esac
