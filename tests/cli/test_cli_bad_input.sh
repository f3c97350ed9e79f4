#!/usr/bin/env bash
# Bad input through the real `fjr` binary (issue 5, "Bad input"; docs/architecture.md, "Failure
# and bad input"): every malformed or out-of-range scenario file or flag must exit with code 2 and
# print exactly one line on stderr that names the file (or "command line") and the key.
# Also one good run (--continuous, paper_r10) and its outputs: summary.json, the resolved
# scenario (which `fjr validate` must accept back) and trace.csv with 7001 data rows.
#
# usage: test_cli_bad_input.sh FJR_BINARY SOURCE_ROOT [good|bad|all]
set -u

FJR=${1:?usage: $0 FJR_BINARY SOURCE_ROOT [good|bad|all]}
SRC=${2:?usage: $0 FJR_BINARY SOURCE_ROOT [good|bad|all]}
WHAT=${3:-all}
# Absolute paths: the cases run inside a temporary directory.
FJR=$(realpath -- "$FJR") && SRC=$(realpath -- "$SRC") || exit 1
if [ ! -x "$FJR" ]; then
  echo "not an executable: $FJR" >&2
  exit 1
fi
SCN=$SRC/scenarios/paper_r10.yaml
LIMIT=${FJR_CLI_TIMEOUT:-30}   # s per fjr call; a hang fails the case instead of the suite

TMP=$(mktemp -d "${TMPDIR:-/tmp}/fjr_cli.XXXXXX") || exit 1
trap 'rm -rf "$TMP"' EXIT
cd "$TMP" || exit 1

cases=0
failures=0
fail() {
  echo "FAIL [$1]: $2" >&2
  failures=$((failures + 1))
}

# expect_bad NAME WHERE KEY -- fjr arguments...
#   WHERE: text stderr must contain (the file path or "command line")
#   KEY:   text stderr must contain (the key, e.g. "'plant.I'" or "--nodes"); "" = no key check
expect_bad() {
  local name=$1 where=$2 key=$3
  shift 4
  cases=$((cases + 1))
  local out=$TMP/$name.stdout err=$TMP/$name.stderr rc
  timeout -k 5 "$LIMIT" "$FJR" "$@" >"$out" 2>"$err"
  rc=$?
  if [ "$rc" -eq 124 ] || [ "$rc" -eq 137 ]; then
    fail "$name" "timed out after ${LIMIT}s: fjr $*"
    return
  fi
  local lines
  lines=$(wc -l <"$err")
  # A last line without a newline still counts as a line.
  if [ -s "$err" ] && [ "$(tail -c1 "$err" | od -An -c | tr -d ' ')" != '\n' ]; then
    lines=$((lines + 1))
  fi
  local msg
  msg=$(head -c 400 "$err")
  if [ "$rc" -ne 2 ]; then
    fail "$name" "exit code $rc, expected 2: fjr $* -- stderr: $msg"
  elif [ "$lines" -ne 1 ]; then
    fail "$name" "$lines lines on stderr, expected 1: fjr $* -- stderr: $msg"
  elif ! grep -qF -- "$where" "$err"; then
    fail "$name" "stderr does not name '$where': $msg"
  elif [ -n "$key" ] && ! grep -qF -- "$key" "$err"; then
    fail "$name" "stderr does not name the key $key: $msg"
  elif grep -qiE 'terminate called|what\(\)|core dumped|Aborted|Segmentation' "$err"; then
    fail "$name" "stderr looks like a crash: $msg"
  else
    echo "ok   [$name] $msg"
  fi
}

# bad_file NAME KEY YAML-TEXT: a scenario file with that text, through `fjr validate` and
# `fjr run --in-process`.
bad_file() {
  local name=$1 key=$2 text=$3 f=$TMP/$1.yaml
  printf '%s\n' "$text" >"$f"
  expect_bad "validate:$name" "$f" "$key" -- validate "$f"
  expect_bad "run:$name" "$f" "$key" -- run "$f" --in-process --no-plot --out "$TMP/out_$name"
  if [ -e "$TMP/out_$name/summary.json" ]; then
    fail "run:$name" "a rejected scenario wrote a summary.json"
  fi
}

# bad_opt_file NAME KEY YAML-TEXT: a bad value in the optimizer section: refused by
# `fjr validate` and `fjr optimize`, while `fjr run`, which never reads it, runs (exit 0).
bad_opt_file() {
  local name=$1 key=$2 text=$3 f=$TMP/$1.yaml
  printf '%s\n' "$text" >"$f"
  expect_bad "validate:$name" "$f" "$key" -- validate "$f"
  expect_bad "optimize:$name" "$f" "$key" -- optimize "$f" --in-process --no-plot --out "$TMP/out_$name"
  cases=$((cases + 1))
  if timeout -k 5 "$LIMIT" "$FJR" run "$f" --in-process --no-plot --out "$TMP/out_run_$name" \
    >/dev/null 2>"$TMP/$name.run.stderr"; then
    echo "ok   [run:$name] fjr run does not read the optimizer section"
  else
    fail "run:$name" "fjr run refused a key it does not use: $(head -c 300 "$TMP/$name.run.stderr")"
  fi
}

# bad_flag NAME KEY ARGS...: `fjr run paper_r10.yaml --in-process --no-plot --out DIR ARGS...`
bad_flag() {
  local name=$1 key=$2
  shift 2
  expect_bad "flag:$name" "command line" "$key" -- \
    run "$SCN" --in-process --no-plot --out "$TMP/out_flag_$name" "$@"
}

bad_cases() {
  # ---- scenario files: wrong types (every key has a default, so "missing" is a wrong type)
  bad_file quoted_number "'plant.k'" 'plant: {k: "31"}'
  bad_file T_list "'T'" 'T: [7]'
  bad_file T_word "'T'" 'T: seven'
  bad_file x0_scalar "'x0'" 'x0: 0'
  bad_file x0_three "'x0'" 'x0: [0, 0, 0]'
  bad_file plant_scalar "'plant'" 'plant: 5'
  bad_file nodes_word "'nodes'" 'nodes: abc'
  bad_file nodes_float "'nodes'" 'nodes: 2.5'
  bad_file hold_list "'hold'" 'hold: [zoh]'
  bad_file members_scalar "'members'" 'members: 5'
  bad_file gains_null "'gains'" 'gains: ~'
  bad_file data_sharing_word "'dds.data_sharing'" 'dds: {data_sharing: maybe}'
  bad_file name_list "'name'" 'name: [a, b]'
  bad_file top_level_list "'(top level)'" '- T: 7'
  bad_file sine_term_scalar "'reference.terms[0]'" 'reference: {type: sines, terms: [5]}'
  bad_file reference_scalar "'reference'" 'reference: 5'
  # ---- unknown / duplicate keys, YAML syntax
  bad_file unknown_key "'plant.kk'" 'plant: {kk: 1}'
  bad_file unknown_top_key "'Tmax'" 'Tmax: 7'
  # An unknown key names its line and column, and the allowed key it is a typo of.
  bad_file unknown_key_line ":1:9: key 'plant.kk'" 'plant: {kk: 1}'
  bad_file unknown_key_guess ":3:3: key 'dds.tarnsport': expected one of the keys domain," \
    "$(printf 'T: 7\ndds:\n  tarnsport: udp')"
  bad_file unknown_key_guess_text "got an unknown key (did you mean 'dds.transport'?)" \
    "$(printf 'T: 7\ndds:\n  tarnsport: udp')"
  bad_file duplicate_key "'plant.k'" 'plant: {k: 31, k: 30}'
  bad_file key_of_other_reference "'reference.offset'" 'reference: {type: paper, offset: 1}'
  bad_file yaml_syntax "YAML syntax error" 'gains: [1, 2'
  bad_file yaml_tab "YAML syntax error" "$(printf 'plant:\n\tk: 31')"
  bad_file undefined_anchor "YAML syntax error" 'gains: *nope'
  bad_file two_documents "'(top level)'" "$(printf 'T: 7\n---\nT: 8')"
  bad_file lone_comma "'(top level)'" ','   # yaml-cpp LoadAll never ends on this one
  bad_file str_tagged_number "'T'" 'T: !!str 7'
  # Values and keys with newlines or escapes still give one line.
  bad_file newline_in_value "'plant.k'" 'plant: {k: "3\n1"}'
  bad_file newline_in_key "expected one of the keys" '"a\nb": 1'
  bad_file block_scalar "'hold'" "$(printf 'hold: |\n  zoh\n  affine\n')"
  bad_file deep_nesting "" "x: $(printf '%*s' 20000 '' | tr ' ' '[')"
  # ---- physics and ranges
  bad_file negative_inertia "'plant.I'" 'plant: {I: -0.031}'
  bad_file zero_motor_inertia "'plant.Jm'" 'plant: {Jm: 0}'
  bad_file negative_stiffness "'plant.k'" 'plant: {k: -31}'
  bad_file model_inertia "'model.I'" 'model: {I: 0}'
  bad_file member_plant_inertia "'members[1].plant.Jm'" \
    'members: [{}, {plant: {Jm: -0.004}}]'
  bad_file gravity_sign "'plant.gravity_sign'" 'plant: {gravity_sign: 2}'
  bad_file h_zero "'h'" 'h: 0'
  bad_file h_negative "'h'" 'h: -0.001'
  bad_file h_nan "'h'" 'h: .nan'
  bad_file h_sub_ns "'h'" 'h: 1.0e-12'
  bad_file T_not_multiple "'T'" 'T: 7.0005'
  bad_file T_default_not_multiple "'T'" 'h: 0.003'
  bad_file T_zero "'T'" 'T: 0'
  bad_file T_overflow "'T'" 'T: 1.0e400'
  bad_file gains_nan "'gains[2]'" 'gains: [3.28, -703.66, .nan, 25.2]'
  bad_file gains_inf "'gains[0]'" 'gains: [.inf, -703.66, 1416.4, 25.2]'
  bad_file member_gains_inf "'members[0].gains[3]'" 'members: [{gains: [1, 2, 3, -.inf]}]'
  bad_file members_65 "'members'" \
    "members: [$(printf '{}, %.0s' $(seq 64)){}]"
  bad_file members_empty "'members'" 'members: []'
  bad_file nodes_9 "'nodes'" 'nodes: 9'
  bad_file nodes_0 "'nodes'" 'nodes: 0'
  bad_file nodes_huge "'nodes'" 'nodes: 99999999999999999999'
  bad_file unknown_hold "'hold'" 'hold: foh'
  bad_opt_file unknown_algorithm "'optimizer.algorithm'" 'optimizer: {algorithm: GN_DIRECT}'
  bad_opt_file unknown_gradient "'optimizer.gradient'" 'optimizer: {gradient: backward}'
  bad_opt_file unknown_finish "'optimizer.finish'" 'optimizer: {finish: somewhere}'
  bad_opt_file bounds_crossed "'optimizer.lower'" \
    'optimizer: {lower: [0, -2000, 0, 0], upper: [20, -3000, 3000, 500]}'
  bad_opt_file max_evals_zero "'optimizer.max_evals'" 'optimizer: {max_evals: 0}'
  bad_opt_file T_not_multiple_of_optimizer_h "'optimizer.h'" 'T: 0.005
optimizer: {h: 0.002}'
  bad_file max_evals_word "'optimizer.max_evals'" 'optimizer: {max_evals: many}'
  bad_file dds_profile_missing "'dds.profile'" 'dds: {profile: no_such_profile.xml}'
  bad_file dds_profile_abs_missing "'dds.profile'" 'dds: {profile: /nonexistent/fjr/profile.xml}'
  bad_file dds_domain "'dds.domain'" 'dds: {domain: 233}'
  bad_file dds_lanes "'dds.lanes'" 'dds: {lanes: 65}'
  bad_file dds_transport "'dds.transport'" 'dds: {transport: tcp}'
  bad_file dds_step_timeout "'dds.step_timeout'" 'dds: {step_timeout: 0}'
  bad_file dds_network_interface "'dds.network.interfaces'" 'dds: {network: {interfaces: [eth0]}}'
  bad_file dds_network_unknown_key "'dds.network.foo'" 'dds: {network: {foo: 1}}'
  # Peers beside a discovery server would be dropped (a client discovers through the server).
  bad_file dds_network_peers_and_server \
    "key 'dds.network.peers': expected no peers beside a discovery server (dds.network.discovery_server" \
    'dds: {network: {interfaces: [10.77.0.2], peers: [10.77.0.1], discovery_server: "10.77.0.1:11811", multicast: false}}'
  bad_file dds_network_peer_unreachable "'dds.network.peers'" 'dds: {network: {peers: [10.77.0.1]}}'
  bad_file dds_network_server "'dds.network.discovery_server'" \
    'dds: {network: {interfaces: [10.77.0.2], discovery_server: "10.77.0.1"}}'
  bad_file dds_external_role "'dds.external'" 'dds: {external: [robot]}'
  bad_file dds_profile_and_transport "'dds.transport'" \
    "dds: {profile: $SRC/profiles/fastdds_compose.xml, transport: udp}"
  bad_file dds_profile_and_network "'dds.network'" \
    "dds: {profile: $SRC/profiles/fastdds_compose.xml, network: {interfaces: [10.77.0.2]}}"
  bad_file cost_R "'cost.R'" 'cost: {R: 0}'
  bad_file cost_Q "'cost.Q'" 'cost: {Q: [1, -0.01, 0.01, 0.01]}'
  bad_file tube_radius "'metrics.tube_radius'" 'metrics: {tube_radius: -1}'
  bad_file noise_hold "'disturbances.motor_noise.hold'" \
    'disturbances: {motor_noise: {sigma: 0.1, hold: 0.0015}}'
  bad_file noise_sigma "'disturbances.link_noise.sigma'" \
    'disturbances: {link_noise: {sigma: -0.1}}'
  bad_file step_channel "'disturbances.step_torque.channel'" \
    'disturbances: {step_torque: {channel: elbow}}'
  bad_file step_time "'disturbances.step_torque.time'" \
    'disturbances: {step_torque: {time: 0.0005}}'
  bad_file reference_type "'reference.type'" 'reference: {type: square}'
  bad_file sines_no_terms "'reference.terms'" 'reference: {type: sines}'
  bad_file rest_duration "'reference.duration'" 'reference: {type: rest_to_rest, duration: 0}'
  bad_file max_substep "'max_substep'" 'max_substep: 0'
  bad_file cvode_rtol "'continuous.rtol'" 'continuous: {rtol: -1}'
  bad_file cvode_max_steps "'continuous.max_steps'" 'continuous: {max_steps: 0}'
  bad_file trace_every_zero "'trace_every'" 'trace_every: 0'
  bad_file seed_negative "'seed'" 'seed: -1'
  bad_file trace_max_bytes_zero "'trace_max_bytes'" 'trace_max_bytes: 0'
  bad_file trace_over_limit "'trace_max_bytes'" 'trace_max_bytes: 1000000'

  # ---- the scenario file itself
  expect_bad "validate:missing_file" "$TMP/no_such.yaml" "" -- validate "$TMP/no_such.yaml"
  expect_bad "run:missing_file" "$TMP/no_such.yaml" "" -- \
    run "$TMP/no_such.yaml" --in-process --no-plot --out "$TMP/out_missing"
  mkdir -p "$TMP/a_directory.yaml"
  expect_bad "validate:directory" "$TMP/a_directory.yaml" "" -- validate "$TMP/a_directory.yaml"
  if [ "$(id -u)" -ne 0 ]; then  # root reads anything
    printf 'T: 7\n' >"$TMP/unreadable.yaml"
    chmod 000 "$TMP/unreadable.yaml"
    expect_bad "validate:unreadable" "$TMP/unreadable.yaml" "" -- validate "$TMP/unreadable.yaml"
  fi

  # ---- flags
  bad_flag gains_three "--gains" --gains 1,2,3
  bad_flag gains_five "--gains" --gains 1,2,3,4,5
  bad_flag gains_text "--gains" --gains a,b,c,d
  bad_flag gains_nan "--gains" --gains 3.28,-703.66,nan,25.2
  bad_flag gains_inf "--gains" --gains 3.28,-703.66,1416.4,inf
  bad_flag gains_empty_part "--gains" --gains 3.28,,1416.4,25.2
  bad_flag hold_foo "--hold" --hold foo
  bad_flag h_negative "--h" --h -1
  bad_flag h_negative_eq "--h" --h=-1
  bad_flag h_zero "--h" --h 0
  bad_flag h_not_dividing "--h" --h 0.0003
  bad_flag h_text "--h" --h fast
  bad_flag R_zero "--R" --R 0
  bad_flag R_nan "--R" --R nan
  bad_flag nodes_9 "--nodes" --nodes 9
  bad_flag nodes_0 "--nodes" --nodes 0
  bad_flag nodes_float "--nodes" --nodes 1.5
  bad_flag domain_range "--domain" --domain 500
  bad_flag domain_negative "--domain" --domain -1
  bad_flag seed_negative "--seed" --seed -1
  bad_flag seed_overflow "--seed" --seed 99999999999999999999999
  bad_flag seed_text "--seed" --seed one
  bad_flag seed_empty "--seed" --seed ""
  # A trace of ~19.6 GB (h = 0.1 us): refused at validation, with the estimate and the fix.
  expect_bad "flag:h_trace_too_big" "$SCN" "'trace_max_bytes'" -- \
    run "$SCN" --in-process --no-plot --out "$TMP/out_big" --h 1e-7
  if ! grep -q 'trace_every: 20.*estimated 19.6 GB' "$TMP/flag:h_trace_too_big.stderr"; then
    fail "flag:h_trace_too_big" "no estimate and trace_every advice: $(cat "$TMP/flag:h_trace_too_big.stderr")"
  fi
  if [ -e "$TMP/out_big/trace.csv" ]; then fail "flag:h_trace_too_big" "a trace was started"; fi
  bad_flag trace_every_zero "--trace-every" --trace-every 0
  bad_flag trace_every_negative "--trace-every" --trace-every -3
  bad_flag unknown_flag "--frobnicate" --frobnicate
  bad_flag interface_bad "--interface" --interface 10.77.0.300
  bad_flag peer_without_interface "--peer" --peer 10.77.0.1
  bad_flag discovery_server_no_port "--discovery-server" --interface 10.77.0.2 --discovery-server 10.77.0.1
  bad_flag peer_and_discovery_server "got [\"10.77.0.1\"] and the discovery server \"10.77.0.1:11811\"" \
    --interface 10.77.0.2 --peer 10.77.0.1 --discovery-server 10.77.0.1:11811 --no-multicast
  bad_flag external_unknown "--external" --external robot
  bad_flag transport_with_profile "--transport" --profile "$SRC/profiles/fastdds_compose.xml" --transport udp
  bad_flag network_with_profile "--interface" --profile "$SRC/profiles/fastdds_compose.xml" --interface 10.77.0.2
  bad_flag transport_word "--transport" --transport tcp
  expect_bad "profile:with_profile" "command line" "--interface" -- \
    profile --profile "$SRC/profiles/fastdds_compose.xml" --interface 10.77.0.2
  expect_bad "discovery-server:listen_no_port" "command line" "--listen" -- \
    discovery-server --listen 10.77.0.1
  expect_bad "discovery-server:listen_name" "command line" "--listen" -- \
    discovery-server --listen robot:11811
  bad_flag continuous_and_in_process "--continuous" --continuous
  bad_flag option_without_value "--gains" --gains
  printf 'x' >"$TMP/regular_file"
  expect_bad "flag:out_under_file" "command line" "--out" -- \
    run "$SCN" --in-process --no-plot --out "$TMP/regular_file/sub"
  expect_bad "flag:out_is_file" "command line" "--out" -- \
    run "$SCN" --in-process --no-plot --out "$TMP/regular_file"
  expect_bad "flag:out_empty" "command line" "--out" -- \
    run "$SCN" --in-process --no-plot --out ""
  expect_bad "cli:no_subcommand" "command line" "" --
  expect_bad "cli:unknown_subcommand" "command line" "" -- frobnicate
  expect_bad "cli:run_without_scenario" "command line" "scenario" -- run --in-process
  expect_bad "cli:validate_without_scenario" "command line" "scenario" -- validate
  # The scenario is checked before the flags are applied; a bad file wins over good flags.
  printf 'plant: {I: -1}\n' >"$TMP/bad_with_flags.yaml"
  expect_bad "run:bad_file_good_flags" "$TMP/bad_with_flags.yaml" "'plant.I'" -- \
    run "$TMP/bad_with_flags.yaml" --in-process --no-plot --out "$TMP/out_bwf" --nodes 4
}

good_case() {
  cases=$((cases + 1))
  local out=$TMP/good rc
  timeout -k 5 120 "$FJR" run "$SCN" --continuous --no-plot --out "$out" \
    >"$TMP/good.stdout" 2>"$TMP/good.stderr"
  rc=$?
  if [ "$rc" -ne 0 ]; then
    fail good "fjr run --continuous exited $rc: $(head -c 400 "$TMP/good.stderr")"
    return
  fi
  for f in summary.json scenario.resolved.yaml trace.csv; do
    [ -s "$out/$f" ] || fail good "no $f written"
  done
  if ! timeout 30 python3 - "$out/summary.json" <<'EOF'
import json, math, sys
s = json.load(open(sys.argv[1]))
J = s["members"][0]["J"]
ref = 5.616083127005456
assert s["mode"] == "continuous", s["mode"]
assert s["status"] == "ok", s["status"]
assert s["steps"] == 7000, s["steps"]
assert isinstance(J, float) and math.isfinite(J), J
assert abs(J - ref) <= 1e-6 * abs(ref), f"J = {J!r}, expected {ref!r} to 1e-6 relative"
print(f"ok   [good] J = {J!r}")
EOF
  then
    fail good "summary.json check failed"
  fi
  local rows
  rows=$(($(wc -l <"$out/trace.csv") - 1))
  [ "$rows" -eq 7001 ] || fail good "trace.csv has $rows data rows, expected 7001"
  if ! timeout 30 "$FJR" validate "$out/scenario.resolved.yaml" >"$TMP/revalidated.yaml" \
    2>"$TMP/revalidate.stderr"; then
    fail good "fjr validate rejects scenario.resolved.yaml: $(head -c 400 "$TMP/revalidate.stderr")"
  fi
  # Doubles in their shortest exact form: 3.28, not 3.2799999999999998.
  if ! grep -qxF -- '  - gains: [3.28, -703.66, 1416.4, 25.2]' "$TMP/revalidated.yaml"; then
    fail good "fjr validate does not print the gains as 3.28, -703.66, 1416.4, 25.2: $(grep gains "$TMP/revalidated.yaml")"
  fi
  # The resolved form of the resolved file is the same scenario (only the header comment,
  # which names the file it came from, differs).
  if ! diff <(grep -v '^#' "$out/scenario.resolved.yaml") <(grep -v '^#' "$TMP/revalidated.yaml") \
    >/dev/null; then
    fail good "the resolved scenario does not resolve to itself"
  fi
}

case $WHAT in
  good) good_case ;;
  bad) bad_cases ;;
  all) bad_cases; good_case ;;
  *) echo "unknown selection $WHAT" >&2; exit 1 ;;
esac

echo "$cases cases, $failures failures"
[ "$failures" -eq 0 ]
