#!/usr/bin/env python3
"""Inputs that used to escape exit code 2, and text that broke the plots (issue 21, item 5),
through the real `fjr` binary. One case per call:

  profile_fast_dds_cannot_load_is_refused   dds.profile / --profile naming a binary file, a
      file that is not XML, XML that is no Fast DDS profile, or a missing #NAME: exit 2 before
      anything starts, one line naming the key and saying why (fjr validate, fjr run, a node);
  huge_waits_are_refused   dds.step_timeout: 1e10 with --realtime (it overflowed the plant's
      int64 nanoseconds), dds.ready_timeout and pacing.watchdog over a day: exit 2 naming the key;
  name_not_utf8_is_refused_before_the_run   a scenario `name:` of bytes ff fe: exit 2 naming
      'name' at once (it used to run the whole episode and then fail with exit 3, no summary);
  out_named_like_an_option_gets_its_plots   --out=-h: the plot script is given `--` before the
      folder, so the folder "-h" gets its PNGs (and paper_report.py takes `--` too);
  tex_in_a_title_is_plotted_literally   a scenario named "$\\frac{$" and a folder of that name:
      the plots are written (matplotlib read the title as mathtext and failed).
  scheduling_is_validated_and_reported   (issue 24) a bad pacing.scheduling (policy, priority,
      cpu) or --sched-* flag: exit 2 naming the key (fjr validate, fjr run, fjr-plant); a
      real-time in-process run with policy fifo (root here) says so in summary.json timing, and
      one on CPU 1000 says it was refused.

usage: test_cli_inputs.py FJR_BINARY SOURCE_ROOT CASE
"""
import json
import os
import subprocess
import sys
import tempfile

PAPER = "scenarios/paper_r10.yaml"


def short_scenario(src, tmp, extra="", name=None, file="s.yaml"):
    """paper_r10.yaml cut to T = 0.5 s, with extra YAML lines; name: bytes for another `name:`,
    False for none (the file's name is the scenario's)."""
    text = open(os.path.join(src, PAPER), "rb").read()
    lines = [l for l in text.split(b"\n") if not l.startswith(b"T:") and
             not (name is not None and l.startswith(b"name:"))]
    body = b"\n".join(lines).rstrip(b"\n") + b"\nT: 0.5\n"
    if name:
        body += b"name: " + name + b"\n"
    body += extra.encode()
    path = os.path.join(tmp, file)
    with open(path, "wb") as f:
        f.write(body)
    return path


def run(argv, timeout=120, cwd=None):
    p = subprocess.run(argv, capture_output=True, timeout=timeout, cwd=cwd)
    return p.returncode, p.stdout.decode(errors="replace"), p.stderr.decode(errors="replace")


def expect_refused(fails, what, argv, key, why, cwd=None, out=None):
    """exit 2, exactly one line on stderr naming the key and containing why; no summary."""
    rc, _, err = run(argv, cwd=cwd)
    lines = err.strip().splitlines()
    if rc != 2 or len(lines) != 1 or f"'{key}'" not in lines[0] or why not in lines[0]:
        fails.append(f"{what}: exit {rc}, stderr {err[-600:]!r} (want exit 2, one line naming "
                     f"'{key}' with {why!r})")
    else:
        print(f"ok   {what}: {lines[0]}")
    if out and os.path.exists(os.path.join(out, "summary.json")):
        fails.append(f"{what}: a refused run wrote {out}/summary.json")


def has_matplotlib():
    for py in (sys.executable, "/usr/bin/python3"):
        if os.path.exists(py) and subprocess.run([py, "-c", "import matplotlib"],
                                                 capture_output=True).returncode == 0:
            return True
    return False


def case_profile(fjr, src, tmp, fails):
    binary = os.path.join(tmp, "binary.xml")
    with open(binary, "wb") as f:
        f.write(bytes(range(256)) * 4)
    notxml = os.path.join(tmp, "notxml.xml")
    with open(notxml, "w") as f:
        f.write("<dds><profiles>\n<participant profile_name='x'>\n</dds>\n")
    foreign = os.path.join(tmp, "foreign.xml")
    with open(foreign, "w") as f:
        f.write("<?xml version='1.0'?>\n<html><body/></html>\n")
    good = os.path.join(src, "profiles", "fastdds_compose.xml")
    cases = [
        (binary, "not a text file: byte 0x00 at byte 0"),
        (notxml, "not XML"),
        (foreign, "its root element is <html>, not <dds> or <profiles>"),
        (good + "#no_such_profile", "no participant profile named 'no_such_profile'"),
    ]
    for i, (profile, why) in enumerate(cases):
        scn = short_scenario(src, tmp, "dds: {profile: \"%s\"}\n" % profile, file=f"p{i}.yaml")
        out = os.path.join(tmp, f"out{i}")
        expect_refused(fails, f"validate {os.path.basename(profile)}", [fjr, "validate", scn],
                       "dds.profile", why)
        expect_refused(fails, f"run {os.path.basename(profile)}",
                       [fjr, "run", scn, "--no-plot", "--out", out], "dds.profile", why, out=out)
        expect_refused(fails, f"run --profile {os.path.basename(profile)}",
                       [fjr, "run", os.path.join(src, PAPER), "--profile", profile, "--no-plot",
                        "--out", out], "--profile", why, out=out)
    # A node program started by hand: exit 2, one line.
    plant = os.path.join(os.path.dirname(fjr), "fjr-plant")
    rc, _, err = run([plant, "--profile", binary, "--domain", "221"], timeout=30)
    lines = err.strip().splitlines()
    if rc != 2 or len(lines) != 1 or "--profile" not in lines[0] or "not a text file" not in err:
        fails.append(f"fjr-plant --profile binary: exit {rc}, stderr {err[-400:]!r}")
    else:
        print(f"ok   fjr-plant --profile binary: {lines[0]}")
    # A profile Fast DDS loads is still fine.
    scn = short_scenario(src, tmp, "dds: {profile: \"%s#fjr_compose\"}\n" % good, file="ok.yaml")
    rc, _, err = run([fjr, "validate", scn])
    if rc != 0:
        fails.append(f"validate with {good}#fjr_compose: exit {rc}, stderr {err[-400:]!r}")


def case_waits(fjr, src, tmp, fails):
    for key, extra, flags in [
        ("dds.step_timeout", "dds: {step_timeout: 1e10}\n", ["--realtime"]),
        ("dds.step_timeout", "dds: {step_timeout: 1e10}\n", []),
        ("dds.ready_timeout", "dds: {ready_timeout: 1e10}\n", []),
        ("pacing.watchdog", "pacing: {watchdog: 1e6}\n", ["--realtime"]),
    ]:
        scn = short_scenario(src, tmp, extra, file=key + ".yaml")
        out = os.path.join(tmp, "o_" + key)
        for argv in ([fjr, "validate", scn], [fjr, "run", scn, "--no-plot", "--out", out] + flags):
            expect_refused(fails, " ".join([argv[1], key] + flags), argv, key,
                           "a wait of at most 86400 s (one day)", out=out)
    scn = short_scenario(src, tmp, file="rtf.yaml")
    expect_refused(fails, "run --realtime --rtf 1e-9",
                   [fjr, "run", scn, "--realtime", "--rtf", "1e-9", "--no-plot", "--out",
                    os.path.join(tmp, "r")],
                   "--rtf", "(T / rtf = 5e+08 s)")


def case_name(fjr, src, tmp, fails):
    scn = short_scenario(src, tmp, name=b'"\xff\xfe"')
    why = "byte 0xff at byte 0 is not UTF-8"
    for mode in (["--in-process"], []):  # [] : distributed, refused before a node starts
        out = os.path.join(tmp, "o" + "".join(mode))
        expect_refused(fails, "run " + " ".join(mode), [fjr, "run", scn, "--no-plot", "--out",
                                                       out] + mode, "name", why, out=out)
    expect_refused(fails, "validate", [fjr, "validate", scn], "name", why)
    expect_refused(fails, "optimize", [fjr, "optimize", scn, "--in-process", "--no-plot",
                                       "--out", os.path.join(tmp, "opt")], "name", why)
    # A file name that is not UTF-8 (no name: key) is made safe text: the run goes on.
    scn = short_scenario(src, tmp, name=False, file="bad\udcff.yaml")  # the bytes bad\xff.yaml
    out = os.path.join(tmp, "stem")
    rc, _, err = run([fjr, "run", scn, "--in-process", "--no-plot", "--out", out])
    try:
        name = json.load(open(os.path.join(out, "summary.json")))["scenario"]
    except (OSError, ValueError, KeyError) as e:
        name = f"no summary: {e}"
    if rc != 0 or name != "bad\ufffd":
        fails.append(f"scenario file bad\\xff.yaml: exit {rc}, scenario {name!r}, {err[-300:]!r}")
    else:
        print(f"ok   a scenario file named bad\\xff.yaml runs as {name!r}")


def case_scheduling(fjr, src, tmp, fails):
    for key, extra, why in [
        ("pacing.scheduling.policy", "pacing: {scheduling: {policy: idle}}\n", "one of other"),
        ("pacing.scheduling.priority", "pacing: {scheduling: {policy: fifo, priority: 0}}\n",
         "an integer in [1, 99] with policy fifo"),
        ("pacing.scheduling.priority", "pacing: {scheduling: {policy: rr, priority: 120}}\n",
         "from 0 to 99"),
        ("pacing.scheduling.cpu", "pacing: {scheduling: {cpu: [-1]}}\n", "from 0 to 1023"),
    ]:
        scn = short_scenario(src, tmp, extra, file="sched.yaml")
        out = os.path.join(tmp, "o_sched")
        for argv in ([fjr, "validate", scn],
                     [fjr, "run", scn, "--realtime", "--no-plot", "--out", out]):
            expect_refused(fails, f"{argv[1]} {key} ({extra.strip()})", argv, key, why, out=out)
    plant = os.path.join(os.path.dirname(fjr), "fjr-plant")
    for flags in (["--sched-policy", "idle"], ["--sched-policy", "fifo"],
                  ["--sched-cpu", "5000"]):
        rc, _, err = run([plant, "--domain", "221"] + flags, timeout=30)
        if rc != 2 or "--sched-" not in err:
            fails.append(f"fjr-plant {' '.join(flags)}: exit {rc}, stderr {err[-300:]!r}")
        else:
            print(f"ok   fjr-plant {' '.join(flags)}: {err.strip()}")
    cases = [("cpu 1000", "pacing: {scheduling: {cpu: [1000]}}\n", False)]
    if os.geteuid() == 0:
        cases.insert(0, ("fifo 10", "pacing: {scheduling: {policy: fifo, priority: 10, "
                                    "lock_memory: true}}\n", True))
    for what, extra, granted in cases:
        scn = short_scenario(src, tmp, extra, file="sched_ok.yaml")
        out = os.path.join(tmp, "o_sched_ok")
        rc, _, err = run([fjr, "run", scn, "--in-process", "--realtime", "--no-plot", "--out", out])
        try:
            t = json.load(open(os.path.join(out, "summary.json")))["timing"]["scheduling"]
        except (OSError, ValueError, KeyError) as e:
            fails.append(f"{what}: exit {rc}, no timing.scheduling ({e}); {err[-300:]!r}")
            continue
        ok = rc == 0 and t["requested"] and t["granted"] == granted
        if granted:
            ok = ok and t["policy"] == "fifo" and t["priority"] == 10 and t["memory_locked"]
        else:
            ok = ok and "not granted" in (t["warning"] or "") and "not granted" in err
        if not ok:
            fails.append(f"{what}: exit {rc}, timing.scheduling {t}, stderr {err[-300:]!r}")
        else:
            print(f"ok   {what}: timing.scheduling {t}")


def plots_written(out):
    try:
        s = json.load(open(os.path.join(out, "summary.json")))
    except (OSError, ValueError) as e:
        return f"no summary.json: {e}"
    missing = [p for p in ("states.png", "errors.png", "input.png")
               if not os.path.exists(os.path.join(out, p)) or not os.path.getsize(os.path.join(out, p))]
    if s.get("plots") != "written" or missing:
        return f"plots {s.get('plots')!r}, missing {missing}"
    return ""


def case_out_dash(fjr, src, tmp, fails):
    if not has_matplotlib():
        print("skipped: no matplotlib")
        return
    scn = short_scenario(src, tmp)
    rc, _, err = run([fjr, "run", scn, "--in-process", "--out=-h"], cwd=tmp)
    why = plots_written(os.path.join(tmp, "-h"))
    if rc != 0 or why:
        fails.append(f"--out=-h: exit {rc}, {why}, stderr {err[-400:]!r}")
    else:
        print("ok   fjr run --out=-h: the plots are in ./-h")
    # The scripts themselves: `--` then a folder named like an option.
    plot = os.path.join(src, "scripts", "plot_run.py")
    for p in ("states.png", "errors.png", "input.png"):
        if os.path.exists(os.path.join(tmp, "-h", p)):
            os.remove(os.path.join(tmp, "-h", p))
    rc, out, err = run([sys.executable, plot, "--", "-h"], cwd=tmp)
    if rc != 0 or not os.path.exists(os.path.join(tmp, "-h", "states.png")):
        fails.append(f"plot_run.py -- -h: exit {rc}, {out[-200:]!r} {err[-300:]!r}")
    rc, out, _ = run([sys.executable, plot, "-h"], cwd=tmp)
    if rc != 0 or "usage" not in out.lower() and "plot_run.py [--] DIR" not in out:
        fails.append(f"plot_run.py -h (its help): exit {rc}, {out[-200:]!r}")
    report = os.path.join(src, "scripts", "paper_report.py")
    os.mkdir(os.path.join(tmp, "--help"))
    rc, out, err = run([sys.executable, report, "--", "--help"], cwd=tmp)
    if rc == 2 or not os.path.exists(os.path.join(tmp, "--help", "report.md")):
        fails.append(f"paper_report.py -- --help: exit {rc}, {out[-200:]!r} {err[-300:]!r}")
    else:
        print("ok   paper_report.py -- --help writes ./--help/report.md")


def case_tex(fjr, src, tmp, fails):
    if not has_matplotlib():
        print("skipped: no matplotlib")
        return
    scn = short_scenario(src, tmp, name=b"'$\\frac{$'")
    out = os.path.join(tmp, "tex")
    rc, _, err = run([fjr, "run", scn, "--in-process", "--out", out])
    why = plots_written(out)
    title = json.load(open(os.path.join(out, "summary.json"))).get("scenario") if not why else ""
    if rc != 0 or why or title != "$\\frac{$":
        fails.append(f"name $\\frac{{$: exit {rc}, {why}, scenario {title!r}, {err[-400:]!r}")
    else:
        print("ok   a scenario named $\\frac{$ gets its plots")
    # Without summary.json the title is the folder's name.
    folder = os.path.join(tmp, "$\\frac{$")
    os.mkdir(folder)
    with open(os.path.join(out, "trace.csv")) as f, open(os.path.join(folder, "trace.csv"),
                                                         "w") as g:
        g.write(f.read())
    rc, _, err = run([sys.executable, os.path.join(src, "scripts", "plot_run.py"), "--", folder])
    if rc != 0 or not os.path.exists(os.path.join(folder, "states.png")):
        fails.append(f"plot_run.py on a folder named $\\frac{{$: exit {rc}, {err[-400:]!r}")


CASES = {
    "profile_fast_dds_cannot_load_is_refused": case_profile,
    "huge_waits_are_refused": case_waits,
    "name_not_utf8_is_refused_before_the_run": case_name,
    "out_named_like_an_option_gets_its_plots": case_out_dash,
    "tex_in_a_title_is_plotted_literally": case_tex,
    "scheduling_is_validated_and_reported": case_scheduling,
}


def main():
    fjr, src, case = os.path.realpath(sys.argv[1]), os.path.realpath(sys.argv[2]), sys.argv[3]
    fails = []
    with tempfile.TemporaryDirectory(prefix="fjr_inputs.") as tmp:
        CASES[case](fjr, src, tmp, fails)
    for f in fails:
        print("FAIL:", f)
    return 1 if fails else 0


if __name__ == "__main__":
    sys.exit(main())
