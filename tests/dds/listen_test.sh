#!/usr/bin/env bash
# ctest dds.Listen.SeesAnUnsecuredLaneAndNothingOfASecuredOne: fjr-listen, started before a
# one-second episode of the paper case and stopped (SIGTERM) after it, reports the lane's writers
# and samples when the run is unsecured, and "discovered nothing" when the same run is secured
# (`fjr security init`): so its report of nothing can fail, and means what the secure Docker demo
# says it means. Loopback only (the default participants), on DDS domain DOMAIN.
# Usage: listen_test.sh FJR FJR_LISTEN SCENARIO DOMAIN
set -uo pipefail
fjr=$1 listen=$2 scenario=$3 domain=$4
w=$(mktemp -d /tmp/fjr-listen-test.XXXXXX)
lp=""
trap '[ -n "$lp" ] && kill -TERM "$lp" 2>/dev/null; rm -rf "$w"' EXIT
"$fjr" security init "$w/sec" >/dev/null || { echo "fjr security init failed"; exit 1; }
sed 's/^T: .*/T: 1.0/' "$scenario" >"$w/plain.yaml"
echo "dds: {domain: $domain}" >>"$w/plain.yaml"
sed 's/^T: .*/T: 1.0/' "$scenario" >"$w/secure.yaml"
echo "dds: {domain: $domain, security: $w/sec, ready_timeout: 30}" >>"$w/secure.yaml"

# listen NAME: fjr-listen during `fjr run $w/NAME.yaml`; its report in $w/NAME.txt.
listen() {
  "$listen" --domain "$domain" --seconds 110 --out "$w/$1.txt" >/dev/null &
  lp=$!
  sleep 1
  "$fjr" run "$w/$1.yaml" --no-plot --out "$w/$1" >"$w/$1.log" 2>&1 || { cat "$w/$1.log"; return 1; }
  kill -TERM "$lp"
  wait "$lp" || { echo "fjr-listen failed"; return 1; }
  lp=""
  cat "$w/$1.txt"
}
listen plain || exit 1
grep -qE '^fjr-listen: discovered [1-9][0-9]* writer\(s\) and received [1-9][0-9]* sample\(s\)$' "$w/plain.txt" ||
  { echo "FAIL: fjr-listen did not see the unsecured lane"; exit 1; }
listen secure || exit 1
grep -q '^fjr-listen: discovered nothing: 0 writers matched, 0 samples received$' "$w/secure.txt" ||
  { echo "FAIL: fjr-listen without a certificate saw the secured lane"; exit 1; }
echo "PASS: the unsecured lane is visible to fjr-listen, the secured one is not"
