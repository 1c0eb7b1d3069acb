#!/usr/bin/env bash
# Makes the secrets the compose stack reads (deploy/docker-compose.yml's `secrets:`), once:
#   deploy/init-secrets.sh [DIR]        DIR defaults to deploy/secrets
# Each file is made only when it is missing, so a second run changes nothing and a password or
# token you put there yourself (a real Spot's password) stays. Nothing is printed but file names.
#   robot-password           the robot user's password (the simulator's; a real Spot's: write it here)
#   grafana-admin-password   Grafana's admin password
#   postgres-password        the fleet's PostgreSQL password (deploy/docker-compose.fleet.yml)
#   tokens                   bearer tokens, "name:token" per line: every service requires one
#   service-token            the orchestrator's own token (its line of `tokens`), which it presents
#                            to planning, reasoning and perception
#   tablet-token, ops-token  the tablet app's and the operators' tokens, one each, for
#                            `losae --token_file` and tools/ops/ (--token-file)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
dir="${1:-$root/deploy/secrets}"
command -v openssl >/dev/null 2>&1 || { echo "init-secrets: openssl not found" >&2; exit 1; }
umask 077
mkdir -p "$dir"
# The directory keeps other users of this machine out; the files themselves must be readable by the
# containers' own users (compose mounts them as they are), hence 0644 inside a 0700 directory.
chmod 700 "$dir"

made=()
make_secret() {  # file, content
  local path="$dir/$1"
  [ -s "$path" ] && return 0
  printf '%s\n' "$2" > "$path"
  chmod 644 "$path"
  made+=("$1")
}
random() { openssl rand -base64 32 | tr -d '/+=\n' | cut -c1-32; }

make_secret robot-password "$(random)"
make_secret grafana-admin-password "$(random)"
make_secret postgres-password "$(random)"
for client in service tablet ops; do
  make_secret "$client-token" "$(random)"
done
if [ ! -s "$dir/tokens" ]; then
  {
    echo "# name:token per line (deploy/init-secrets.sh made these); a line per client, then restart"
    for client in service tablet ops; do
      echo "$( [ "$client" = service ] && echo orchestrator || echo "$client"):$(head -n 1 "$dir/$client-token")"
    done
  } > "$dir/tokens"
  chmod 644 "$dir/tokens"
  made+=(tokens)
fi

# A token file made again after `tokens` was would be refused by every service: say so now.
for client in service tablet ops; do
  if ! grep -q ":$(head -n 1 "$dir/$client-token")\$" "$dir/tokens"; then
    echo "init-secrets: $dir/$client-token is not in $dir/tokens; add its line or remove both" >&2
    exit 1
  fi
done

if [ ${#made[@]} -eq 0 ]; then
  echo "init-secrets: every secret in $dir is there already"
else
  echo "init-secrets: made ${made[*]} in $dir"
fi
