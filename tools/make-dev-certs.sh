#!/usr/bin/env bash
# Makes a development CA, one server certificate for every LOSAE service and one client
# certificate, for TLS and mutual TLS between the services, the CLI and ops scripts.
#   tools/make-dev-certs.sh OUT_DIR  → OUT_DIR/{ca.pem,ca.key,server.pem,server.key,client.pem,client.key}
# The server certificate names every address a service is reached by: localhost and 127.0.0.1
# (the local stack), the docker-compose service names and the Kubernetes Service names, plus any in
# LOSAE_CERT_NAMES (space-separated, e.g. "losae-orchestrator-robot-2 farm-gw.local").
# Not for production: the CA key sits next to the certificates.
set -euo pipefail
out="${1:?usage: tools/make-dev-certs.sh OUT_DIR}"
mkdir -p "$out"
cd "$out"
names=(orchestrator reasoning planning perception spot-sim
       losae-orchestrator losae-reasoning losae-planning losae-perception losae-spot-sim
       losae-orchestrator-robot-1 ${LOSAE_CERT_NAMES:-})
san="DNS:localhost,IP:127.0.0.1"
for n in "${names[@]}"; do san="$san,DNS:$n"; done

if [ ! -s ca.pem ] || [ ! -s ca.key ]; then
  openssl req -x509 -newkey rsa:2048 -nodes -keyout ca.key -out ca.pem -days 825 \
    -subj "/O=LOSAE development/CN=LOSAE development CA" >/dev/null 2>&1
fi

issue() {  # name subject extensions
  local name="$1" subject="$2" ext="$3"
  openssl req -newkey rsa:2048 -nodes -keyout "$name.key" -out "$name.csr" -subj "$subject" >/dev/null 2>&1
  printf "%s\n" "$ext" >"$name.ext"
  openssl x509 -req -in "$name.csr" -CA ca.pem -CAkey ca.key -CAcreateserial -out "$name.pem" \
    -days 825 -extfile "$name.ext" >/dev/null 2>&1
  rm -f "$name.csr" "$name.ext"
}
issue server "/O=LOSAE development/CN=losae-services" \
  "$(printf 'subjectAltName=%s\nbasicConstraints=CA:FALSE\nkeyUsage=digitalSignature,keyEncipherment\nextendedKeyUsage=serverAuth,clientAuth' "$san")"
issue client "/O=LOSAE development/CN=losae-client" \
  "$(printf 'basicConstraints=CA:FALSE\nkeyUsage=digitalSignature,keyEncipherment\nextendedKeyUsage=clientAuth')"
rm -f ca.srl
chmod 600 ca.key server.key client.key
# The containers run as a non-root user: the keys they mount must be readable by it.
chmod 644 ca.pem server.pem client.pem
echo "wrote $out/ca.pem, server.{pem,key} (for ${names[*]}, localhost) and client.{pem,key}"
