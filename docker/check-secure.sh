#!/usr/bin/env bash
# scripts/test-docker's extra check of the secure demo: the client's run was secured (its
# resolved scenario names the security directory) and the rogue container, listening without a
# certificate on every fjr topic from before the nodes started until the client was done,
# matched no writer and received no sample (rogue.txt). Usage: check-secure.sh DIR
set -euo pipefail
d="$1"
grep -qE '^ *security: *"?[^" ]+' "$d/scenario.resolved.yaml" ||
  { echo "$d/scenario.resolved.yaml names no dds.security directory: the run was not secured"; exit 1; }
f="$d/rogue.txt"
[ -f "$f" ] || { echo "no $f (the rogue did not write its report)"; exit 1; }
cat "$f"
# fjr-listen's summary line: "discovered nothing: 0 writers matched, 0 samples received".
grep -q '^fjr-listen: discovered nothing: 0 writers matched, 0 samples received$' "$f" ||
  { echo "the rogue without certificates saw the secured lane"; exit 1; }
secs=$(sed -n 's/.* listened \([0-9.]*\) s.*/\1/p' "$f")
echo "rogue without certificates listened $secs s on every fjr topic during the secured episode: discovered nothing"
