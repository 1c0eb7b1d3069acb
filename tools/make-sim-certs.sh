#!/usr/bin/env bash
# Makes a development CA and a server certificate for losae-spot-sim, valid for every Spot
# authority the simulator lists (auth.spot.robot, api.spot.robot, ...) and localhost, so the Spot
# client (or Boston Dynamics' SDK, with this CA loaded) connects over TLS as to a real robot.
# Usage: tools/make-sim-certs.sh OUT_DIR   → OUT_DIR/{ca.pem,ca.key,server.pem,server.key}
set -euo pipefail
out="${1:?usage: tools/make-sim-certs.sh OUT_DIR}"
mkdir -p "$out"
cd "$out"
authorities=(auth api id time-sync estop power robot-state command manipulation graph-nav)
san="DNS:localhost,IP:127.0.0.1"
for a in "${authorities[@]}"; do san="$san,DNS:$a.spot.robot"; done

openssl req -x509 -newkey rsa:2048 -nodes -keyout ca.key -out ca.pem -days 825 \
  -subj "/O=LOSAE development/CN=LOSAE Simulated Spot CA" >/dev/null 2>&1
openssl req -newkey rsa:2048 -nodes -keyout server.key -out server.csr \
  -subj "/O=LOSAE development/CN=api.spot.robot" >/dev/null 2>&1
printf "subjectAltName=%s\nbasicConstraints=CA:FALSE\nkeyUsage=digitalSignature,keyEncipherment\nextendedKeyUsage=serverAuth\n" \
  "$san" > server.ext
openssl x509 -req -in server.csr -CA ca.pem -CAkey ca.key -CAcreateserial -out server.pem \
  -days 825 -extfile server.ext >/dev/null 2>&1
rm -f server.csr server.ext ca.srl
chmod 600 ca.key server.key
echo "wrote $out/ca.pem and $out/server.{pem,key} for: ${authorities[*]/%/.spot.robot}"
