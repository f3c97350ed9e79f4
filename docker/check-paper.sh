#!/usr/bin/env bash
# scripts/test-docker's extra check of the paper demo: the client wrote the summary, the trace
# and the three trace plots (PNG files) of the episode. Usage: check-paper.sh DIR
set -euo pipefail
d="$1"
for f in summary.json scenario.resolved.yaml trace.csv states.png errors.png input.png; do
  [ -s "$d/$f" ] || { echo "no $d/$f"; exit 1; }
done
for f in states.png errors.png input.png; do
  [ "$(head -c 8 "$d/$f" | od -An -tx1 | tr -d ' \n')" = 89504e470d0a1a0a ] ||
    { echo "$d/$f is not a PNG file"; exit 1; }
done
echo "summary.json, trace.csv and the plots states.png, errors.png, input.png written"
