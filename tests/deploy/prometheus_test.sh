#!/usr/bin/env bash
# promtool on deploy/prometheus: the scrape config (with its rule files) and the alert rules are
# valid, and the rules' unit tests (alerts fire when they should) pass.
#   prometheus_test.sh ROOT
set -euo pipefail
root="$1"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
# The config names the rules where the container mounts them; point it at the checkout.
sed "s|/etc/prometheus/rules|$root/deploy/prometheus/rules|" "$root/deploy/prometheus/prometheus.yml" \
  >"$work/prometheus.yml"
promtool check config "$work/prometheus.yml"
promtool check rules "$root"/deploy/prometheus/rules/*.yml
promtool test rules "$root"/deploy/prometheus/tests/*.yml
