#!/usr/bin/env bash
# The API guard: `buf lint` on proto/losae/v1 (buf.yaml says which rules are kept different, and
# why), and `buf breaking` against the API as released — tag api-v1.0, or, in a clone without tags,
# the commit proto/API_BASELINE names (the same one). buf comes from npm's @bufbuild/buf, which
# tools/setup-deps.sh installs.
set -euo pipefail
root="${1:-$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)}"
cd "$root"
data_dir="${LOSAE_DATA_DIR:-${XDG_CACHE_HOME:-$HOME/.cache}/losae}"
buf="$data_dir/buf-1.76.0/node_modules/.bin/buf"
if [ ! -x "$buf" ]; then
  echo "api_guard: $buf is missing: run tools/setup-deps.sh" >&2
  exit 1
fi
"$buf" lint --path proto/losae/v1
echo "api_guard: buf lint: proto/losae/v1 is clean"
if git rev-parse -q --verify "refs/tags/api-v1.0" >/dev/null; then
  against=".git#tag=api-v1.0"
else
  against=".git#ref=$(cat proto/API_BASELINE)"
fi
"$buf" breaking --path proto/losae/v1 --against "$against"
echo "api_guard: buf breaking: proto/losae/v1 is wire- and source-compatible with $against"
