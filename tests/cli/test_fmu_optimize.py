#!/usr/bin/env python3
"""`fjr optimize` and `fjr sweep` with an FMU as the plant (docs/fmi.md, "Tuning against an FMU
plant"), through the real binary, the plant FMU exported from the paper's scenario. One case per
call:

  optimize_against_the_fmu_plant   --in-process, zoh on the scenario's grid: exit 0, J lowered,
      best_J equal (the same double) to the answer run's J and to `fjr run --in-process --gains
      best-of:DIR` of the FMU scenario; no continuous J (null); over DDS, or with the default
      affine hold: exit 2, one line naming --in-process / optimizer.hold;
  optimize_reaches_the_native_optimum   the paper's 7 s tuned against the FMU and against the
      built-in plant with the same optimiser settings: J within 1e-8, gains within 1e-4 (relative;
      the exported FMU's J differs from the optimiser's built-in episodes' in the ninth digit);
  sweep_with_the_fmu_plant   two points (cost.R) in process: each row's J is `fjr run` of its
      points/NNN.yaml (the FMU plant), and not the built-in plant's J at another R.

  hand_written_fmu_twin_gives_the_built_in_J   the C test FMU of tests/fmi/friction_fmu (not made by
      fjr's exporter) as the plant: its frictionless twin gives the built-in J to 1e-12, the
      friction FMU (b = 0.05, D = 0.02) more than 5 % above;
  optimize_against_the_friction_fmu   fjr optimize against the friction FMU: J below that of the
      gains tuned on the frictionless twin, below the paper's gains', and equal to fjr run at
      best-of.

usage: test_fmu_optimize.py FJR SOURCE_ROOT CASE [FMU_DIR]
"""
import csv
import json
import os
import subprocess
import sys
import tempfile


def call(argv, timeout=300):
    return subprocess.run(argv, capture_output=True, text=True, timeout=timeout)


def scenarios(fjr, src, tmp, optimizer="{hold: zoh, h: 0.001, nodes: 2, max_evals: 25, finish: none}"):
    """The plant FMU of scenarios/paper_r10.yaml and a 1 s scenario with it as the plant."""
    r = call([fjr, "fmu", "export", os.path.join(src, "scenarios/paper_r10.yaml"), "--role",
              "plant", "--out", os.path.join(tmp, "fmu")])
    assert r.returncode == 0, r.stderr
    text = [l for l in open(os.path.join(src, "scenarios/paper_r10.yaml"))
            if not l.startswith(("plant:", "T:"))]
    path = os.path.join(tmp, "f.yaml")
    with open(path, "w") as f:
        f.write("".join(text) + "T: 1.0\nplant: {fmu: fmu/paper_r10_plant.fmu}\n"
                + (f"optimizer: {optimizer}\n" if optimizer else ""))
    return path


def J_of(d):
    return json.load(open(os.path.join(d, "summary.json")))["members"][0]["J"]


def optimize_against_the_fmu_plant(fjr, src, tmp):
    s = scenarios(fjr, src, tmp)
    out = os.path.join(tmp, "opt")
    p = call([fjr, "optimize", s, "--in-process", "--no-plot", "--out", out])
    assert p.returncode == 0, p.stderr
    summary = json.load(open(os.path.join(out, "summary.json")))
    o = summary["optimizer"]
    assert o["best_J"] < o["start_J"], o
    assert summary["mode"] == "in-process" and o["best_J_continuous"] is None, summary["mode"]
    assert summary["members"][0]["J"] == o["best_J"], (summary["members"][0]["J"], o["best_J"])
    run = os.path.join(tmp, "run")
    q = call([fjr, "run", s, "--in-process", "--gains", "best-of:" + out, "--no-plot", "--out", run])
    assert q.returncode == 0, q.stderr
    assert J_of(run) == o["best_J"], (J_of(run), o["best_J"])
    print(f"FMU plant: J {o['start_J']} -> {o['best_J']} in {o['evaluations']} evaluations; "
          f"fjr run at best-of: {J_of(run)}")
    for argv, name in (([fjr, "optimize", s, "--no-plot", "--out", out + "2"], "--in-process"),
                       ([fjr, "optimize", scenarios(fjr, src, os.path.join(tmp, "a") if
                                                    os.makedirs(os.path.join(tmp, "a")) is None
                                                    else tmp, optimizer=None),
                         "--in-process", "--no-plot", "--out", out + "3"], "optimizer.hold")):
        r = call(argv)
        lines = r.stderr.strip().splitlines()
        assert r.returncode == 2 and len(lines) == 1 and name in lines[0], (r.returncode, lines)
        print(lines[0])


def optimize_reaches_the_native_optimum(fjr, src, tmp):
    """The paper's 7 s, tuned against the FMU and against the built-in plant (same settings)."""
    s = scenarios(fjr, src, tmp, optimizer="{hold: zoh, h: 0.001, nodes: 2, finish: none}")
    text = open(s).read().replace("T: 1.0\n", "")
    with open(s, "w") as f:
        f.write(text)
    native = os.path.join(tmp, "native.yaml")
    with open(native, "w") as f:
        f.write("".join(l for l in text.splitlines(True) if not l.startswith("plant: {fmu")) +
                "plant: {k: 31.0, Mgl: 0.8, Jm: 0.004, I: 0.031, gravity_sign: 1}\n")
    got = {}
    for name, path in (("fmu", s), ("native", native)):
        out = os.path.join(tmp, name)
        p = call([fjr, "optimize", path, "--in-process", "--no-plot", "--out", out], timeout=600)
        assert p.returncode == 0, p.stderr
        got[name] = json.load(open(os.path.join(out, "summary.json")))["optimizer"]
    a, b = got["native"], got["fmu"]
    dJ = abs(b["best_J"] - a["best_J"]) / a["best_J"]
    dg = max(abs(x - y) / abs(x) for x, y in zip(a["best_gains"], b["best_gains"]))
    print(f"native J {a['best_J']!r} gains {a['best_gains']} ({a['evaluations']} evaluations)")
    print(f"FMU    J {b['best_J']!r} gains {b['best_gains']} ({b['evaluations']} evaluations)")
    print(f"relative: J {dJ:.2e}, gains {dg:.2e}")
    assert dJ < 1e-8 and dg < 1e-4, (dJ, dg)
    assert b["best_J"] < 5.23, b  # the optimum, not the start (5.6177)


def sweep_with_the_fmu_plant(fjr, src, tmp):
    s = scenarios(fjr, src, tmp, optimizer=None)
    out = os.path.join(tmp, "sw")
    p = call([fjr, "sweep", s, "--vary", "cost.R=10,0.1", "--in-process", "--no-plot", "--out", out])
    assert p.returncode == 0, p.stderr
    rows = list(csv.DictReader(open(os.path.join(out, "sweep.csv"))))
    assert len(rows) == 2, rows
    for i, r in enumerate(rows):
        run = os.path.join(tmp, f"run{i}")
        q = call([fjr, "run", os.path.join(out, "points", f"{i:03d}.yaml"), "--in-process",
                  "--no-plot", "--out", run])
        assert q.returncode == 0, q.stderr
        assert float(r["J"]) == J_of(run), (i, r["J"], J_of(run))
        print(f"point {i} (R = {r['cost.R']}): J = {r['J']} = fjr run of points/{i:03d}.yaml")
    assert rows[0]["J"] != rows[1]["J"], rows


def hand_written(src, tmp, variant, optimizer=None):
    """A scenario with the hand-written C FMU (tests/fmi/friction_fmu) as the plant."""
    text = [l for l in open(os.path.join(src, "scenarios/paper_r10.yaml"))
            if not l.startswith("plant:")]
    path = os.path.join(tmp, variant + ".yaml")
    with open(path, "w") as f:
        f.write("".join(text) + f"plant: {{fmu: {os.path.join(FMU_DIR, variant + '_plant.fmu')}}}\n"
                + (f"optimizer: {optimizer}\n" if optimizer else ""))
    return path


def hand_written_fmu_twin_gives_the_built_in_J(fjr, src, tmp):
    runs = {}
    for name, scn in (("native", os.path.join(src, "scenarios/paper_r10.yaml")),
                      ("frictionless", hand_written(src, tmp, "frictionless")),
                      ("friction", hand_written(src, tmp, "friction"))):
        out = os.path.join(tmp, "run_" + name)
        p = call([fjr, "run", scn, "--in-process", "--no-plot", "--out", out])
        assert p.returncode == 0, p.stderr
        runs[name] = J_of(out)
        print(f"{name}: J = {runs[name]!r}")
    # Its own RK4 (substeps <= 0.25 ms landing on the nodes): the built-in J to rounding.
    assert abs(runs["frictionless"] - runs["native"]) <= 1e-12 * runs["native"], runs
    assert runs["friction"] > 1.05 * runs["native"], runs  # b = 0.05, D = 0.02 cost


def optimize_against_the_friction_fmu(fjr, src, tmp):
    zoh = "{hold: zoh, h: 0.001, nodes: 2, finish: none}"
    tuned = os.path.join(tmp, "tuned")
    p = call([fjr, "optimize", hand_written(src, tmp, "friction", zoh), "--in-process",
              "--no-plot", "--out", tuned], timeout=600)
    assert p.returncode == 0, p.stderr
    nominal = os.path.join(tmp, "nominal")  # the same search on the frictionless twin
    q = call([fjr, "optimize", hand_written(src, tmp, "frictionless", zoh), "--in-process",
              "--no-plot", "--out", nominal], timeout=600)
    assert q.returncode == 0, q.stderr
    J = {}
    for name, gains in (("paper's gains", None), ("tuned frictionless", "best-of:" + nominal),
                        ("tuned against friction", "best-of:" + tuned)):
        out = os.path.join(tmp, "f" + str(len(J)))
        argv = [fjr, "run", hand_written(src, tmp, "friction"), "--in-process", "--no-plot",
                "--out", out] + (["--gains", gains] if gains else [])
        r = call(argv)
        assert r.returncode == 0, r.stderr
        J[name] = J_of(out)
        print(f"friction FMU, {name}: J = {J[name]!r}")
    o = json.load(open(os.path.join(tuned, "summary.json")))["optimizer"]
    assert J["tuned against friction"] == o["best_J"], (J, o["best_J"])
    assert J["tuned against friction"] < J["tuned frictionless"] < J["paper's gains"], J
    print("gains tuned against friction:", o["best_gains"], o["evaluations"], "evaluations")


CASES = {f.__name__: f for f in (optimize_against_the_fmu_plant,
                                 optimize_reaches_the_native_optimum, sweep_with_the_fmu_plant,
                                 hand_written_fmu_twin_gives_the_built_in_J,
                                 optimize_against_the_friction_fmu)}

if __name__ == "__main__":
    fjr, src, case = sys.argv[1], sys.argv[2], sys.argv[3]
    FMU_DIR = sys.argv[4] if len(sys.argv) > 4 else ""
    with tempfile.TemporaryDirectory() as tmp:
        CASES[case](fjr, src, tmp)
    print("ok", case)
