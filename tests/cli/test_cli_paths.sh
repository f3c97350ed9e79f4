#!/usr/bin/env bash
# No input reaches a shell (issue 8, "No shell"): `fjr run --in-process --out DIR` with output
# directories whose names carry quotes, `;`, `$()`, backticks, spaces and newlines. For each:
# exit 0, the plots written into that very directory, "plots": "written" in its summary.json,
# and no file created by the payload anywhere. Then a plot failure (no python3 in PATH): still
# exit 0, the reason on stderr and "plots": "failed: ..." in summary.json.
#
# usage: test_cli_paths.sh FJR_BINARY SOURCE_ROOT
set -u
FJR=$(realpath -- "${1:?usage: $0 FJR_BINARY SOURCE_ROOT}") || exit 1
SRC=$(realpath -- "${2:?usage: $0 FJR_BINARY SOURCE_ROOT}") || exit 1
SCN=$SRC/scenarios/paper_r10.yaml
TMP=$(mktemp -d "${TMPDIR:-/tmp}/fjr_paths.XXXXXX") || exit 1
trap 'rm -rf "$TMP"' EXIT
cd "$TMP" || exit 1

failures=0
fail() {
  echo "FAIL [$1]: $2" >&2
  failures=$((failures + 1))
}

has_matplotlib=1
python3 -c 'import matplotlib' 2>/dev/null || has_matplotlib=0

payloads=(
  "x';touch PWNED1;'"
  'x";touch PWNED2;"'
  'x;touch PWNED3'
  'x$(touch PWNED4)'
  'x`touch PWNED5`'
  'with space/and more'
  $'new\nline;touch PWNED6'
  "-x' \$(touch PWNED7) '"
)
i=0
for p in "${payloads[@]}"; do
  i=$((i + 1))
  name="payload $i ($(printf '%q' "$p"))"
  out=$TMP/run$i/$p
  timeout -k 5 120 "$FJR" run "$SCN" --in-process --out "$out" >"$TMP/stdout$i" 2>"$TMP/stderr$i"
  rc=$?
  [ "$rc" -eq 0 ] || fail "$name" "exit $rc: $(tail -n 2 "$TMP/stderr$i")"
  [ -f "$out/summary.json" ] || fail "$name" "no summary.json in the directory as named"
  [ -f "$out/trace.csv" ] || fail "$name" "no trace.csv in the directory as named"
  if [ "$has_matplotlib" = 1 ]; then
    for png in states.png errors.png input.png; do
      [ -s "$out/$png" ] || fail "$name" "no $png: $(tail -n 2 "$TMP/stderr$i")"
    done
    grep -q '"plots": "written"' "$out/summary.json" 2>/dev/null ||
      fail "$name" "summary.json does not say \"plots\": \"written\""
  fi
done
leaked=$(find "$TMP" / -xdev -maxdepth 1 -name 'PWNED*' 2>/dev/null; find "$TMP" -name 'PWNED*')
[ -z "$leaked" ] || fail "payloads" "a payload ran: $leaked"
echo "ok   $i output paths with shell syntax: exit 0, outputs in place, no payload ran"

# A plot failure: exit code unchanged, the reason on stderr and in summary.json.
out=$TMP/noplot
env PATH=/nonexistent "$FJR" run "$SCN" --in-process --out "$out" >"$TMP/stdout_np" 2>"$TMP/stderr_np"
rc=$?
[ "$rc" -eq 0 ] || fail "plot failure" "exit $rc instead of 0"
grep -q 'plotting failed' "$TMP/stderr_np" || fail "plot failure" "stderr: $(cat "$TMP/stderr_np")"
grep -q '"plots": "failed: ' "$out/summary.json" ||
  fail "plot failure" "summary.json has no \"plots\": \"failed: ...\""
echo "ok   plot failure: exit $rc; $(grep '"plots"' "$out/summary.json" | sed 's/^ *//')"

# --no-plot is recorded too.
"$FJR" run "$SCN" --in-process --no-plot --out "$TMP/skipped" >/dev/null 2>&1
grep -q '"plots": "skipped (--no-plot)"' "$TMP/skipped/summary.json" ||
  fail "no plot" "summary.json does not record --no-plot"

if [ "$failures" -gt 0 ]; then
  echo "$failures failure(s)" >&2
  exit 1
fi
echo "all path cases passed"
