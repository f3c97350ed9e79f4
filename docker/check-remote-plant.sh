#!/usr/bin/env bash
# scripts/test-docker's extra check of the remote-plant demo: the router's counters (router.txt)
# show UDP forwarded between the two networks and some of it dropped, i.e. the episode went
# through the router and its resends repaired real loss. Usage: check-remote-plant.sh DIR
set -euo pipefail
f="$1/router.txt"
[ -f "$f" ] || { echo "no $f (the router did not write its counters)"; exit 1; }
# nft prints each named counter as "counter NAME {" followed by "packets P bytes B".
count() { awk -v n="$1" '$1 == "counter" && $2 == n {getline; print $2; exit}' "$f"; }
fwd=$(count udp_forwarded) drop=$(count udp_dropped)
[ -n "$fwd" ] && [ -n "$drop" ] || { cat "$f"; echo "router.txt has no udp_forwarded/udp_dropped counters"; exit 1; }
if [ "$fwd" -gt 0 ] && [ "$drop" -gt 0 ]; then
  echo "router forwarded $fwd UDP datagrams between the networks and dropped $drop of them"
else
  echo "router forwarded $fwd and dropped $drop UDP datagrams: expected both > 0"
  exit 1
fi
