#!/usr/bin/env python3
"""`fjr sweep` through the real binary (docs/studies.md, "fjr sweep"). One case per call:

  sweep_point_equals_a_single_run   a 2 x 2 grid (delay steps x saturation) in process on 2
      threads: exit 0, one row per point, each row's J equal (the same double) to `fjr run
      --in-process` of that point's points/NNN.yaml, and the points' J not all equal;
  bad_value_refused_before_anything_runs   a probability of 2 in one point: exit 2, one line
      naming the key and the point, no sweep.csv;
  plot_written   sweep.png and summary.json (command sweep, one entry per point).

usage: test_cli_sweep.py FJR SOURCE_ROOT CASE
"""
import csv
import json
import os
import subprocess
import sys
import tempfile


def short_scenario(src, tmp, T=1.0):
    text = open(os.path.join(src, "scenarios/studies_effects.yaml")).read()
    path = os.path.join(tmp, "s.yaml")
    with open(path, "w") as f:
        f.write(text.replace("T: 7.0", f"T: {T}"))
    return path


def call(argv, timeout=300):
    return subprocess.run(argv, capture_output=True, text=True, timeout=timeout)


def rows_of(d):
    with open(os.path.join(d, "sweep.csv"), newline="") as f:
        return list(csv.DictReader(f))


def sweep_point_equals_a_single_run(fjr, src, tmp):
    s = short_scenario(src, tmp)
    out = os.path.join(tmp, "sw")
    p = call([fjr, "sweep", s, "--set", "disturbances.delay.steps=0,2", "--set",
              "actuator.saturation=0,3", "--in-process", "--lanes", "2", "--no-plot", "--out", out])
    assert p.returncode == 0, p.stderr
    rows = rows_of(out)
    assert len(rows) == 4, rows
    Js = []
    for i, r in enumerate(rows):
        assert r["status"] == "ok", r
        run = os.path.join(tmp, f"run{i}")
        q = call([fjr, "run", os.path.join(out, "points", f"{i:03d}.yaml"), "--in-process",
                  "--no-plot", "--out", run])
        assert q.returncode == 0, q.stderr
        J = json.load(open(os.path.join(run, "summary.json")))["members"][0]["J"]
        assert float(r["J"]) == J, (i, r["J"], J)
        Js.append(J)
        print(f"point {i} ({r['disturbances.delay.steps']}, {r['actuator.saturation']}): "
              f"J = {r['J']} = fjr run {J!r}")
    assert len(set(Js)) > 1, Js  # the axes change J (a saturation may not bind at delay 0)


def bad_value_refused_before_anything_runs(fjr, src, tmp):
    s = short_scenario(src, tmp)
    out = os.path.join(tmp, "bad")
    p = call([fjr, "sweep", s, "--set", "disturbances.command_loss.p=0.5,2", "--in-process",
              "--out", out])
    assert p.returncode == 2, (p.returncode, p.stderr)
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and "disturbances.command_loss.p" in lines[0] and "=2]" in lines[0], lines
    assert not os.path.exists(os.path.join(out, "sweep.csv"))
    print(lines[0])


def plot_written(fjr, src, tmp):
    s = short_scenario(src, tmp, T=0.5)
    out = os.path.join(tmp, "plot")
    p = call([fjr, "sweep", s, "--set", "disturbances.command_loss.p=0,0.1,0.2", "--in-process",
              "--out", out])
    assert p.returncode == 0, p.stderr
    summary = json.load(open(os.path.join(out, "summary.json")))
    assert summary["command"] == "sweep" and len(summary["points"]) == 3, summary
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        print("no matplotlib: sweep.png not checked")
        return
    assert os.path.getsize(os.path.join(out, "sweep.png")) > 0


CASES = {f.__name__: f for f in (sweep_point_equals_a_single_run,
                                 bad_value_refused_before_anything_runs, plot_written)}

if __name__ == "__main__":
    fjr, src, case = sys.argv[1], sys.argv[2], sys.argv[3]
    with tempfile.TemporaryDirectory() as tmp:
        CASES[case](fjr, src, tmp)
    print("ok", case)
