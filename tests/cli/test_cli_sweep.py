#!/usr/bin/env python3
"""`fjr sweep` through the real binary (docs/studies.md, "fjr sweep"). One case per call:

  sweep_point_equals_a_single_run   a 2 x 2 grid (delay steps x saturation) in process on 2
      threads: exit 0, one row per point, each row's J equal (the same double) to `fjr run
      --in-process` of that point's points/NNN.yaml, and the points' J not all equal;
  bad_value_refused_before_anything_runs   a probability of 2 in one point: exit 2, one line
      naming the key and the point, no sweep.csv;
  plot_written   sweep.png and summary.json (command sweep, one entry per point).
  zip_pairs_the_lists   --zip: point i takes the i-th value of every --vary list (2 rows, not 4);
      lists of different lengths: exit 2, one line naming --zip and both lengths;
  optimize_tunes_each_point_and_runs_it_at_its_gains   --optimize: each point's gains are its
      optimisation's best gains (points/NNN/summary.json, the same doubles), its J is `fjr run
      --gains best-of:points/NNN` of that point, and a re-tuned point differs from the untuned;
      the point with a delay (no continuous mode) has its answer run sampled, J_continuous null;
  resume_keeps_finished_points   a sweep whose last points are lost (their points/NNN.json and
      sweep.csv deleted, as after Ctrl-C) ends with --resume: the kept rows unchanged (their wall
      time too: not run again), the others the same J bits as before; another --vary list with
      --resume: exit 2 naming --resume;
  interrupted_tuning_resumes   Ctrl-C (SIGINT) after the first point is tuned: exit 130; then
      --resume: exit 0, the first point's optimisation not made again (history.csv unchanged);
  gains_best_of_dir   `fjr run --gains best-of:DIR` equals --gains with DIR's best_gains (same J
      bits); a folder without summary.json: exit 2, one line naming --gains and the file.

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
    p = call([fjr, "sweep", s, "--vary", "disturbances.delay.steps=0,2", "--vary",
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
    p = call([fjr, "sweep", s, "--vary", "disturbances.command_loss.p=0.5,2", "--in-process",
              "--out", out])
    assert p.returncode == 2, (p.returncode, p.stderr)
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and "disturbances.command_loss.p" in lines[0] and "=2]" in lines[0], lines
    assert not os.path.exists(os.path.join(out, "sweep.csv"))
    print(lines[0])


def plot_written(fjr, src, tmp):
    s = short_scenario(src, tmp, T=0.5)
    out = os.path.join(tmp, "plot")
    p = call([fjr, "sweep", s, "--vary", "disturbances.command_loss.p=0,0.1,0.2", "--in-process",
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


def zip_pairs_the_lists(fjr, src, tmp):
    s = short_scenario(src, tmp, T=0.5)
    out = os.path.join(tmp, "zip")
    p = call([fjr, "sweep", s, "--vary", "disturbances.delay.steps=0,2", "--vary",
              "actuator.saturation=0,3", "--zip", "--in-process", "--no-plot", "--out", out])
    assert p.returncode == 0, p.stderr
    rows = rows_of(out)
    assert [(r["disturbances.delay.steps"], r["actuator.saturation"]) for r in rows] == \
        [("0", "0"), ("2", "3")], rows
    q = call([fjr, "sweep", s, "--vary", "disturbances.delay.steps=0,1,2", "--vary",
              "actuator.saturation=0,3", "--zip", "--in-process", "--out", out + "2"])
    lines = q.stderr.strip().splitlines()
    assert q.returncode == 2 and len(lines) == 1 and "--zip" in lines[0], (q.returncode, lines)
    assert "disturbances.delay.steps: 3" in lines[0] and "actuator.saturation: 2" in lines[0], lines
    print(lines[0])


def paper_short(src, tmp, T=1.0):
    text = open(os.path.join(src, "scenarios/paper_r10.yaml")).read()
    path = os.path.join(tmp, "p.yaml")
    with open(path, "w") as f:
        f.write(text.replace("T: 7.0", f"T: {T}") +
                "\noptimizer: {max_evals: 30, finish: none}\n")
    return path


def optimize_tunes_each_point_and_runs_it_at_its_gains(fjr, src, tmp):
    s = paper_short(src, tmp)
    out = os.path.join(tmp, "opt")
    plain = os.path.join(tmp, "plain")
    vary = ["--vary", "disturbances.delay.steps=0,1"]
    p = call([fjr, "sweep", s, *vary, "--optimize", "--in-process", "--no-plot", "--out", out])
    assert p.returncode == 0, p.stderr
    q = call([fjr, "sweep", s, *vary, "--in-process", "--no-plot", "--out", plain])
    assert q.returncode == 0, q.stderr
    for i, (r, u) in enumerate(zip(rows_of(out), rows_of(plain))):
        d = os.path.join(out, "points", f"{i:03d}")
        summary = json.load(open(os.path.join(d, "summary.json")))
        best = summary["optimizer"]["best_gains"]
        # A delay has no continuous mode: the answer runs sampled (before: exit 2 at the end).
        assert summary["mode"] == ("continuous" if i == 0 else "in-process"), summary["mode"]
        assert (summary["optimizer"]["best_J_continuous"] is None) == (i == 1), summary["optimizer"]
        assert [float(r[k]) for k in ("l1", "l2", "l3", "l4")] == best, (r, best)
        run = os.path.join(tmp, f"run{i}")
        c = call([fjr, "run", os.path.join(out, "points", f"{i:03d}.yaml"), "--in-process",
                  "--gains", "best-of:" + d, "--no-plot", "--out", run])
        assert c.returncode == 0, c.stderr
        J = json.load(open(os.path.join(run, "summary.json")))["members"][0]["J"]
        assert float(r["J"]) == J, (i, r["J"], J)
        assert float(r["J"]) < float(u["J"]), (i, r["J"], u["J"])  # tuning lowered J
        print(f"point {i}: tuned J {r['J']} (paper's gains {u['J']}), {r['evaluations']} evaluations")


def resume_keeps_finished_points(fjr, src, tmp):
    s = short_scenario(src, tmp, T=0.5)
    out = os.path.join(tmp, "res")
    vary = ["--vary", "disturbances.command_loss.p=0,0.05,0.1,0.2"]
    p = call([fjr, "sweep", s, *vary, "--in-process", "--no-plot", "--out", out])
    assert p.returncode == 0, p.stderr
    before = rows_of(out)
    for i in (2, 3):
        os.remove(os.path.join(out, "points", f"{i:03d}.json"))
    os.remove(os.path.join(out, "sweep.csv"))
    q = call([fjr, "sweep", s, *vary, "--in-process", "--no-plot", "--resume", out])
    assert q.returncode == 0, q.stderr
    assert "2 kept from" in q.stderr, q.stderr
    after = rows_of(out)
    assert after[:2] == before[:2], (before[:2], after[:2])  # wall_s too: not run again
    for b, a in zip(before[2:], after[2:]):
        assert (b["status"], b["J"], b["J_e"]) == (a["status"], a["J"], a["J_e"]), (b, a)
    r = call([fjr, "sweep", s, "--vary", "disturbances.command_loss.p=0,0.3", "--in-process",
              "--no-plot", "--resume", out])
    lines = r.stderr.strip().splitlines()
    assert r.returncode == 2 and len(lines) == 1 and "--resume" in lines[0], (r.returncode, lines)
    print(lines[0])


def interrupted_tuning_resumes(fjr, src, tmp):
    import signal
    import time
    s = paper_short(src, tmp)
    out = os.path.join(tmp, "int")
    argv = [fjr, "sweep", s, "--vary", "disturbances.delay.steps=0,1,2", "--optimize",
            "--in-process", "--no-plot"]
    proc = subprocess.Popen(argv + ["--out", out], stderr=subprocess.PIPE, text=True)
    t0 = time.time()
    seen = []
    for line in proc.stderr:
        seen.append(line)
        if "tuned 1/3" in line:
            proc.send_signal(signal.SIGINT)
            break
        assert time.time() - t0 < 120, seen
    rest = proc.stderr.read()
    rc = proc.wait(timeout=120)
    assert rc == 130, (rc, seen, rest)
    hist = os.path.join(out, "points", "000", "history.csv")
    first = open(hist).read()
    q = call(argv + ["--resume", out])
    assert q.returncode == 0, q.stderr
    assert open(hist).read() == first  # point 0 was not tuned again
    assert len(rows_of(out)) == 3
    print("interrupted:", rest.strip().splitlines()[-1])


def gains_best_of_dir(fjr, src, tmp):
    s = paper_short(src, tmp, T=0.5)
    tune = os.path.join(tmp, "tune")
    p = call([fjr, "optimize", s, "--in-process", "--no-plot", "--out", tune])
    assert p.returncode == 0, p.stderr
    best = json.load(open(os.path.join(tune, "summary.json")))["optimizer"]["best_gains"]
    Js = []
    for g in ("best-of:" + tune, ",".join(repr(x) for x in best)):
        run = os.path.join(tmp, "run" + str(len(Js)))
        q = call([fjr, "run", s, "--in-process", "--gains", g, "--no-plot", "--out", run])
        assert q.returncode == 0, q.stderr
        Js.append(json.load(open(os.path.join(run, "summary.json")))["members"][0]["J"])
    assert Js[0] == Js[1], Js
    r = call([fjr, "run", s, "--in-process", "--gains", "best-of:" + tmp, "--out",
              os.path.join(tmp, "bad")])
    lines = r.stderr.strip().splitlines()
    assert r.returncode == 2 and len(lines) == 1 and "--gains" in lines[0], (r.returncode, lines)
    assert "summary.json" in lines[0], lines
    print(lines[0])


CASES = {f.__name__: f for f in (sweep_point_equals_a_single_run,
                                 bad_value_refused_before_anything_runs, plot_written,
                                 zip_pairs_the_lists,
                                 optimize_tunes_each_point_and_runs_it_at_its_gains,
                                 resume_keeps_finished_points, interrupted_tuning_resumes,
                                 gains_best_of_dir)}

if __name__ == "__main__":
    fjr, src, case = sys.argv[1], sys.argv[2], sys.argv[3]
    with tempfile.TemporaryDirectory() as tmp:
        CASES[case](fjr, src, tmp)
    print("ok", case)
