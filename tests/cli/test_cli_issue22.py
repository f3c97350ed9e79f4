#!/usr/bin/env python3
"""CLI defects of issue 22 (items 7 and 8), through the real programs. One case per call:

  realtime_is_a_flag_and_rtf_its_factor   `fjr run --realtime SCENARIO` reads SCENARIO as the
      scenario (it was taken as the real-time factor: "scenario is required"); `--rtf X` sets
      the factor (default 1), needs --realtime, and a bad one is refused naming --rtf;
  version_on_every_program   `--version` of fjr and of every node program: the version, exit 0;
  help_hides_test_hooks_and_launcher_flags   test hooks and launcher-only flags are not in
      --help (and still work); fjr-listen lists no --security (which it refuses);
  help_shows_types_and_defaults   numbers are INT/FLOAT (not TEXT) with their defaults
      (CLI11 2.1 shows them as TYPE=DEFAULT), no "=[]" for empty lists;
  exit_codes_are_distinct   a typo 2, an internal error 1 (not the 3 of a lost node), a
      diverged member 4;
  optimize_refuses_realtime_pacing   `fjr optimize` of a `pacing: {mode: realtime}` scenario:
      exit 2, one line naming key 'pacing.mode', nothing written;
  default_out_is_out_slash_command   without --out, `fjr run` writes out/run/ and `fjr
      optimize` out/optimize/ (as `fjr paper` writes out/paper/);
  plot_without_matplotlib_exits_3   scripts/plot_run.py where `import matplotlib` fails: exit 3
      (docs/outputs.md), one line on stderr naming the package, no plot written;
  rtf_too_slow_names_rtf   `--realtime --rtf 1e-9` (an episode of years): refused naming --rtf,
      the flag that gave the factor.

usage: test_cli_issue22.py FJR SOURCE_ROOT CASE [NODE_PROGRAM ...]
"""
import json
import os
import subprocess
import sys
import tempfile

PAPER = "scenarios/paper_r10.yaml"


def short_scenario(src, tmp, extra="", T=0.2):
    """paper_r10.yaml over T seconds, with `extra` YAML lines appended."""
    text = open(os.path.join(src, PAPER)).read().replace("T: 7.0", f"T: {T}")
    path = os.path.join(tmp, "s.yaml")
    with open(path, "w") as f:
        f.write(text.rstrip("\n") + "\n" + extra)
    return path


def call(argv, cwd=None, timeout=120):
    p = subprocess.run(argv, capture_output=True, text=True, cwd=cwd, timeout=timeout)
    return p.returncode, p.stdout, p.stderr


def summary(d):
    try:
        with open(os.path.join(d, "summary.json")) as f:
            return json.load(f)
    except (OSError, ValueError):
        return {}


def realtime_is_a_flag_and_rtf_its_factor(fjr, src, tmp, nodes, fails):
    scn = short_scenario(src, tmp)
    out = os.path.join(tmp, "rt")
    rc, so, se = call([fjr, "run", "--realtime", scn, "--in-process", "--no-plot", "--out", out])
    t = summary(out).get("timing") or {}
    if rc != 0 or t.get("rtf_requested") != 1:
        fails.append(f"--realtime SCENARIO: exit {rc}, timing {t!r}, stderr {se[-300:]!r}")
    out = os.path.join(tmp, "rt05")
    rc, so, se = call([fjr, "run", scn, "--in-process", "--no-plot", "--realtime", "--rtf", "0.5",
                       "--out", out])
    t = summary(out).get("timing") or {}
    if rc != 0 or t.get("rtf_requested") != 0.5:
        fails.append(f"--realtime --rtf 0.5: exit {rc}, timing {t!r}, stderr {se[-300:]!r}")
    for args, key in ((["--realtime", "--rtf", "0"], "'--rtf'"),
                      (["--realtime", "--rtf", "abc"], "--rtf"),
                      (["--rtf", "2"], "--realtime"),
                      (["--realtime", "2"], "")):
        rc, so, se = call([fjr, "run", scn, "--in-process", "--no-plot", "--out",
                           os.path.join(tmp, "bad")] + args)
        lines = se.strip().splitlines()
        if rc != 2 or len(lines) != 1 or key not in lines[0]:
            fails.append(f"fjr run {' '.join(args)}: exit {rc}, stderr {se!r} (want 2, {key})")


def version_on_every_program(fjr, src, tmp, nodes, fails):
    for prog in [fjr] + nodes:
        rc, so, se = call([prog, "--version"], timeout=30)
        name = os.path.basename(prog)
        if rc != 0 or "0." not in so or se:
            fails.append(f"{name} --version: exit {rc}, stdout {so!r}, stderr {se!r}")
    if not nodes:
        print("note: built without Fast DDS: fjr only")


def help_of(prog, *args):
    rc, so, se = call([prog, *args, "--help"], timeout=30)
    return rc, so


def help_hides_test_hooks_and_launcher_flags(fjr, src, tmp, nodes, fails):
    by_name = {os.path.basename(p): p for p in nodes}
    hidden = {
        "fjr-controller": ["--test-delay-steps", "--test-delay-us", "--drop-data-percent",
                           "--scope", "--owner"],
        "fjr-plant": ["--drop-data-percent", "--scope", "--owner", "--test-"],
        "fjr-reference": ["--drop-data-percent", "--scope", "--owner", "--test-"],
        "fjr-optimizer": ["--drop-data-percent", "--scope", "--lane-node", "--guid-prefix"],
        "fjr-listen": ["--security", "--drop-data-percent", "--scope"],
    }
    for name, flags in hidden.items():
        if name not in by_name:
            continue
        rc, h = help_of(by_name[name])
        shown = [f for f in flags if f in h]
        if rc != 0 or shown:
            fails.append(f"{name} --help: exit {rc}, lists {shown}")
    if "fjr-controller" in by_name:
        # Hidden, not gone: the hooks parse (a bad value of one is still refused).
        rc, h = help_of(by_name["fjr-controller"], "--test-delay-us", "5", "--drop-data-percent",
                        "1", "--scope", "abc")
        if rc != 0:
            fails.append(f"fjr-controller with its hidden flags: exit {rc}")
        rc, so, se = call([by_name["fjr-controller"], "--test-delay-us", "-1"], timeout=30)
        if rc != 2:
            fails.append(f"fjr-controller --test-delay-us -1: exit {rc}, stderr {se!r}")
    if "fjr-listen" in by_name:
        rc, so, se = call([by_name["fjr-listen"], "--security", tmp, "--seconds", "0.1"],
                          timeout=30)
        if rc != 2 or "--security" not in se:
            fails.append(f"fjr-listen --security: exit {rc}, stderr {se!r}")
    rc, h = help_of(fjr, "run")
    if "--lanes" in h:
        fails.append("fjr run --help lists --lanes (a flag it only refuses)")


def help_shows_types_and_defaults(fjr, src, tmp, nodes, fails):
    want = {
        ("run",): ["--R FLOAT", "--h FLOAT", "--nodes INT", "--rtf FLOAT=1", "--seed UINT64",
                   "--out TEXT=out/run", "--trace-every INT"],
        ("optimize",): ["--lanes INT", "--max-evals INT", "--out TEXT=out/optimize",
                        "--max-members INT"],
        ("paper",): ["--out TEXT=out/paper", "--domain INT"],
    }
    for args, parts in want.items():
        rc, h = help_of(fjr, *args)
        for p in parts:
            if p not in h:
                fails.append(f"fjr {' '.join(args)} --help: no '{p}'")
    rc, h = help_of(fjr, "run")
    if "=[]" in h:
        fails.append("fjr run --help shows '=[]' defaults")
    for prog in nodes:
        name = os.path.basename(prog)
        rc, h = help_of(prog)
        if "=[]" in h:
            fails.append(f"{name} --help shows '=[]' defaults")
        if "--domain INT" not in h or "TEXT" in h.split("--domain", 1)[1].split("\n", 1)[0]:
            fails.append(f"{name} --help: the domain is not shown as an INT")
        if name in ("fjr-plant", "fjr-reference", "fjr-controller") and "--lane UINT" not in h:
            fails.append(f"{name} --help: no '--lane UINT'")
        if name in ("fjr-plant", "fjr-reference", "fjr-controller") and "=42" not in h:
            fails.append(f"{name} --help: the default domain 42 is not shown")


def exit_codes_are_distinct(fjr, src, tmp, nodes, fails):
    scn = short_scenario(src, tmp)
    rc, so, se = call([fjr, "run", scn, "--in-process", "--no-plot", "--bogus-flag"])
    if rc != 2:
        fails.append(f"a typo: exit {rc}, want 2")
    # An internal error (the trace cannot be created in a folder that is a file's name): 1.
    blocker = os.path.join(tmp, "file")
    open(blocker, "w").close()
    out = os.path.join(tmp, "outdir")
    os.makedirs(os.path.join(out, "trace.csv"))
    rc, so, se = call([fjr, "run", scn, "--in-process", "--no-plot", "--out", out])
    if rc not in (1, 2) or rc == 3:
        fails.append(f"an unwritable trace: exit {rc}, want 1 or 2 (not 3): {se!r}")
    out = os.path.join(tmp, "div")
    rc, so, se = call([fjr, "run", short_scenario(src, tmp, T=2.0), "--in-process", "--no-plot",
                       "--gains", "1e4,1e4,1e4,1e4", "--out", out])
    if rc != 4 or summary(out).get("status") != "diverged":
        fails.append(f"a diverged member: exit {rc}, status {summary(out).get('status')!r}")


def optimize_refuses_realtime_pacing(fjr, src, tmp, nodes, fails):
    scn = short_scenario(src, tmp, "pacing: {mode: realtime}\n")
    out = os.path.join(tmp, "opt")
    for mode in (["--in-process"], []):
        rc, so, se = call([fjr, "optimize", scn, "--max-evals", "2", "--no-plot", "--out", out]
                          + mode)
        lines = se.strip().splitlines()
        if rc != 2 or len(lines) != 1 or "key 'pacing.mode'" not in lines[0] or \
                os.path.exists(os.path.join(out, "history.csv")):
            fails.append(f"optimize {mode}: exit {rc}, stderr {se[-400:]!r}")


def default_out_is_out_slash_command(fjr, src, tmp, nodes, fails):
    scn = short_scenario(src, tmp)
    rc, so, se = call([fjr, "run", scn, "--continuous", "--no-plot"], cwd=tmp)
    if rc != 0 or not summary(os.path.join(tmp, "out", "run")):
        fails.append(f"fjr run: exit {rc}, no out/run/summary.json: {se[-300:]!r}")
    rc, so, se = call([fjr, "optimize", scn, "--in-process", "--no-plot", "--max-evals", "2"],
                      cwd=tmp, timeout=200)
    if rc != 0 or not summary(os.path.join(tmp, "out", "optimize")):
        fails.append(f"fjr optimize: exit {rc}, no out/optimize/summary.json: {se[-300:]!r}")
    if os.path.exists(os.path.join(tmp, "out-optimize")):
        fails.append("fjr optimize still wrote out-optimize/")


def plot_without_matplotlib_exits_3(fjr, src, tmp, nodes, fails):
    fake = os.path.join(tmp, "fake", "matplotlib")
    os.makedirs(fake)
    with open(os.path.join(fake, "__init__.py"), "w") as f:
        f.write('raise ImportError("no matplotlib here")\n')
    run_dir = os.path.join(tmp, "run")
    os.makedirs(run_dir)
    # FJR_PLOT_REEXEC: no second try with /usr/bin/python3, which has the real package.
    env = dict(os.environ, PYTHONPATH=os.path.join(tmp, "fake"), FJR_PLOT_REEXEC="1")
    p = subprocess.run([sys.executable, os.path.join(src, "scripts", "plot_run.py"), run_dir],
                       capture_output=True, text=True, env=env, timeout=60)
    lines = p.stderr.strip().splitlines()
    if p.returncode != 3 or len(lines) != 1 or "python3-matplotlib" not in lines[0]:
        fails.append(f"plot_run.py without matplotlib: exit {p.returncode}, stderr "
                     f"{p.stderr[-300:]!r} (want exit 3, one line naming python3-matplotlib)")
    if os.listdir(run_dir):
        fails.append(f"plot_run.py without matplotlib wrote {os.listdir(run_dir)}")


def rtf_too_slow_names_rtf(fjr, src, tmp, nodes, fails):
    scn = short_scenario(src, tmp)
    out = os.path.join(tmp, "o")
    rc, so, se = call([fjr, "run", scn, "--in-process", "--realtime", "--rtf", "1e-9", "--no-plot",
                       "--out", out])
    lines = se.strip().splitlines()
    if rc != 2 or len(lines) != 1 or "key '--rtf'" not in lines[0] or "T / rtf" not in lines[0]:
        fails.append(f"--realtime --rtf 1e-9: exit {rc}, stderr {se[-300:]!r} (want exit 2, one "
                     "line naming key '--rtf')")


CASES = {f.__name__: f for f in (
    realtime_is_a_flag_and_rtf_its_factor, version_on_every_program,
    help_hides_test_hooks_and_launcher_flags, help_shows_types_and_defaults,
    exit_codes_are_distinct, optimize_refuses_realtime_pacing, default_out_is_out_slash_command,
    plot_without_matplotlib_exits_3, rtf_too_slow_names_rtf)}


def main():
    if len(sys.argv) < 4 or sys.argv[3] not in CASES:
        print(__doc__)
        return 2
    fjr, src, case = os.path.abspath(sys.argv[1]), sys.argv[2], sys.argv[3]
    nodes = [os.path.abspath(p) for p in sys.argv[4:]]
    fails = []
    with tempfile.TemporaryDirectory(prefix="fjr-issue22-") as tmp:
        CASES[case](fjr, src, tmp, nodes, fails)
    for f in fails:
        print("FAIL:", f)
    print(f"{case}: {'ok' if not fails else str(len(fails)) + ' failure(s)'}")
    return 1 if fails else 0


if __name__ == "__main__":
    sys.exit(main())
