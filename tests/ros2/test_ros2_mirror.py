#!/usr/bin/env python3
"""The ROS 2 mirror of a paper run, read by a ROS 2-style Cyclone DDS subscriber, bit for bit.

Runs `fjr run` of the paper scenario distributed (loopback) with `dds.ros2_mirror: true`, the
ROS 2 domain from ROS_DOMAIN_ID and a namespace of its own, with tests/ros2/ros2_style_reader.c
subscribed (the scenario's dds.ros2.subscribers: 1 makes the mirror wait for it). Every row of
trace.csv must come back: joint_states (stamp t_k, names link and motor, positions x1 x3,
velocities x2 x4, efforts NaN and u), the command [u], the reference x_d and the errors e1..e4,
all compared as 17-digit text. Then the same run without the mirror: trace.csv must be the same
bytes.

usage: test_ros2_mirror.py FJR READER SOURCE_ROOT FJR_DOMAIN ROS_DOMAIN
(READER empty: Cyclone DDS is not installed; the test prints why and is skipped.)
"""
import csv
import os
import subprocess
import sys
import tempfile

SKIP = 77
NS = "/fjr_mirror_test"


def run_fjr(fjr, scn, out, env):
    return subprocess.run([fjr, "run", scn, "--no-plot", "--out", out], stdout=subprocess.PIPE,
                          stderr=subprocess.PIPE, text=True, timeout=150, env=env)


def main():
    fjr, reader, src, fjr_domain, ros_domain = sys.argv[1:6]
    if not reader or not os.path.exists(reader):
        print("SKIPPED: Cyclone DDS (cyclonedds-dev) is not installed; scripts/setup installs it")
        return SKIP
    fails = []
    with open(os.path.join(src, "scenarios", "paper_r10.yaml")) as f:
        base = f.read().rstrip() + "\n"
    with tempfile.TemporaryDirectory(prefix="fjr_ros2.") as tmp:
        mirrored = os.path.join(tmp, "mirrored.yaml")
        with open(mirrored, "w") as f:
            f.write(base + f"dds: {{domain: {fjr_domain}, ros2_mirror: true, "
                    f"ros2: {{namespace: {NS}, subscribers: 1}}}}\n")
        plain = os.path.join(tmp, "plain.yaml")
        with open(plain, "w") as f:
            f.write(base + f"dds: {{domain: {fjr_domain}}}\n")
        env = dict(os.environ, ROS_DOMAIN_ID=ros_domain)
        rec = os.path.join(tmp, "rec")
        os.makedirs(rec)
        rows = 7001  # T / h + 1 of the paper scenario
        rd = subprocess.Popen([reader, "--domain", ros_domain, "--namespace", NS, "--out", rec,
                               "--expect", str(rows), "--timeout", "120"],
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        try:
            a = run_fjr(fjr, mirrored, os.path.join(tmp, "a"), env)
            rso, rse = rd.communicate(timeout=130)
        except subprocess.TimeoutExpired:
            rd.kill()
            print("FAIL: timeout")
            return 1
        print(rso.strip())
        for line in a.stderr.splitlines():
            if "ROS 2 mirror" in line:
                print(line)
        if a.returncode != 0:
            fails.append(f"fjr run with the mirror exited {a.returncode}: {a.stderr[-600:]}")
        if rd.returncode != 0:
            fails.append(f"reader exited {rd.returncode}: {rso} {rse[-300:]}")
        b = run_fjr(fjr, plain, os.path.join(tmp, "b"), env)
        if b.returncode != 0:
            fails.append(f"fjr run without the mirror exited {b.returncode}: {b.stderr[-600:]}")
        if not fails:
            with open(os.path.join(tmp, "a", "trace.csv"), "rb") as f:
                ta = f.read()
            with open(os.path.join(tmp, "b", "trace.csv"), "rb") as f:
                tb = f.read()
            print(f"trace.csv with the mirror: {len(ta)} bytes, without: {len(tb)} bytes")
            if ta != tb:
                fails.append("trace.csv differs with and without the mirror")
            with open(os.path.join(tmp, "a", "trace.csv")) as f:
                trace = list(csv.DictReader(f))
            if len(trace) != rows:
                fails.append(f"trace.csv has {len(trace)} rows, expected {rows}")

            def load(name):
                with open(os.path.join(rec, name)) as f:
                    return list(csv.DictReader(f))
            js, cmd, ref, err = (load(n) for n in ("joint_states.csv", "commands.csv",
                                                   "reference.csv", "errors.csv"))
            for name, got in (("joint_states", js), ("commands", cmd), ("reference", ref),
                              ("errors", err)):
                print(f"{name}: {len(got)} of {len(trace)} received")
                if len(got) != len(trace):
                    fails.append(f"{name}: {len(got)} samples, trace.csv has {len(trace)} rows")
            h_ns = 1_000_000
            bad = []
            for k, r in enumerate(trace):
                if k >= min(len(js), len(cmd), len(ref), len(err)):
                    break
                j, c, x, e = js[k], cmd[k], ref[k], err[k]
                stamp = int(j["sec"]) * 10**9 + int(j["nanosec"])
                want = {
                    "stamp": (stamp, k * h_ns),
                    "ref stamp": (int(x["sec"]) * 10**9 + int(x["nanosec"]), k * h_ns),
                    "names": ((j["name0"], j["name1"], j["frame_id"]), ("link", "motor", "")),
                    "positions": ((j["p0"], j["p1"]), (r["x1"], r["x3"])),
                    "velocities": ((j["v0"], j["v1"]), (r["x2"], r["x4"])),
                    "efforts": ((j["e0"].lstrip("-"), j["e1"]), ("nan", r["u"])),
                    "command": ((c["dims"], c["data_offset"], c["u"]), ("0", "0", r["u"])),
                    "reference": ((x["name0"], x["p0"], x["velocities"], x["efforts"]),
                                  ("link", r["x_d"], "0", "0")),
                    "errors": ((e["label"], e["size"], e["stride"], e["e1"], e["e2"], e["e3"],
                                e["e4"]), ("e", "4", "4", r["e1"], r["e2"], r["e3"], r["e4"])),
                }
                for what, (got, exp) in want.items():
                    if got != exp:
                        bad.append(f"row {k} {what}: {got} != {exp}")
            if bad:
                fails.append(f"{len(bad)} differences from trace.csv, first: {bad[0]}")
            else:
                print(f"every one of the {len(trace)} steps equals trace.csv")
    for f in fails:
        print("FAIL:", f)
    return 1 if fails else 0


if __name__ == "__main__":
    sys.exit(main())
