#!/usr/bin/env python3
"""ROS 2 robots (docs/ros2.md): fjr's controller against a robot that speaks ROS 2, and fjr's
plant as such a robot. Every participant on loopback, the ROS 2 domain of the case.

  robot        fjr run --ros2-robot drives tests/ros2/ros2_test_robot.cpp (Cyclone DDS, fjr's
               plant library); J within TOL_J of `fjr run --in-process` of the same scenario
  peer_lost    the robot goes silent after step 1000: the run ends peer_lost (exit 3) within
               the watchdog, naming the topic
  plant_pd     fjr-plant --ros2 driven by tests/ros2/ros2_pd_controller.c (Cyclone DDS): every
               JointState reaches it, the link settles at the set point
  closed_loop  fjr run drives fjr-plant --ros2 (the scenario's dds.ros2_robot: true, no flag);
               J within TOL_J of --in-process
  veth         the robot in one network namespace, fjr run --ros2-robot in another, joined
               by a veth (10.79.0.1/30, 10.79.0.2/30; each side on its interface); J as robot
  usage        what the two commands refuse (dds.ros2_robot with the mirror, and in fjr
               optimize): one line on stderr, exit code 2 (no DDS)

Why a tolerance and not bits: the robot owns the clock, so a command that misses the robot's
deadline (the machine is shared and not a real-time system) is not applied at its step: the
robot holds the one before, and the trajectory differs from the lock-step one from there on.
With no hold the two runs differ only by J's quadrature (trapezoid on the samples against
Gauss-Legendre inside each step: 4.9e-6 relative on this scenario). The tolerance is TOL_J plus
the fraction of steps the robot held: measured +1.5e-4 with 0.4 % held, +6.0e-2 with 7.6 %
held (tests running two at a time beside other builds), so each 1 % of held steps moved J by
about 0.8 %. Above MAX_HELD of the steps held (load average about 20 here: 12 % held, and a
128 ms stall let the upright link fall, J +500 %) the run says nothing about fjr: the case is
then skipped with the figures, not passed.

usage: test_ros2_robot.py WHAT FJR FJR_PLANT ROBOT PD SOURCE_ROOT DOMAIN
(ROBOT / PD empty: Cyclone DDS is not installed; the case is skipped.)
"""
import json
import re
import math
import os
import subprocess
import sys
import tempfile
import time

SKIP = 77
NS = "/fjr_rt"
T = 3.0  # s: the paper scenario, shortened
TOL_J = 0.02  # relative, plus the fraction of steps held; see above
MAX_HELD = 0.05  # fraction of the steps; above it the case is skipped (see above)
TARGET = 0.5  # rad, the PD controller's set point
# s: the watchdog of both sides. The default 10 h fired on this shared 2-core machine (load
# average 16-20) when a JointState came 10 ms late; a lost robot is still found in 0.2 s.
WATCHDOG = 0.2
# Both robots run at a quarter of real time (a 4 ms wall-clock period per 1 ms step, the stamps
# stay k h) with a 3.5 ms deadline: at rtf 1 and 0.9 ms the robot held 7-12 % of the steps
# whenever this machine's load average was about 20.
RTF = 0.25
DEADLINE_US = 3500


def scenario(src, tmp, domain, watchdog=None, robot_key=False, name="scn.yaml", more="",
             pacing_more=""):
    with open(os.path.join(src, "scenarios", "paper_r10.yaml")) as f:
        text = f.read().replace("T: 7.0", f"T: {T}")
    path = os.path.join(tmp, name)
    key = "ros2_robot: true, " if robot_key else ""
    with open(path, "w") as f:
        f.write(text.rstrip() + f"\ndds: {{{key}{more}ros2: {{namespace: {NS}, domain: {domain}}}}}\n"
                f"pacing: {{{pacing_more}watchdog: {watchdog or WATCHDOG}, rtf: {RTF}, "
                f"deadline: {DEADLINE_US * 1e-6}}}\n")
    return path


def summary(out):
    with open(os.path.join(out, "summary.json")) as f:
        return json.load(f)


def fjr_run(fjr, scn, out, *extra, timeout=60):
    return subprocess.run([fjr, "run", scn, "--no-plot", "--out", out, *extra],
                          stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                          timeout=timeout)


def in_process_J(fjr, scn, tmp):
    r = fjr_run(fjr, scn, os.path.join(tmp, "ip"), "--in-process")
    assert r.returncode == 0, r.stderr
    return summary(os.path.join(tmp, "ip"))["members"][0]["J"]


def held_of(text, pattern):
    """Steps the robot held, from its last line (-1: not said)."""
    m = re.search(pattern, text)
    return int(m.group(1)) if m else -1


def start(cmd):
    return subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def finish(p, timeout=30):
    try:
        so, se = p.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        p.kill()
        so, se = p.communicate()
        return -9, so, se
    return p.returncode, so, se


def compare_J(fails, fjr, scn, tmp, r, out, held=0):
    """Checks the run against --in-process; SKIP when the robot held too many steps."""
    print(r.stdout.strip())
    print(r.stderr.strip())
    if held > MAX_HELD * round(T / 0.001):
        print(f"SKIPPED: the robot held {held} of {round(T / 0.001)} steps (more than "
              f"{MAX_HELD:.0%}): this machine is too loaded to judge the loop")
        return SKIP
    if r.returncode != 0:
        fails.append(f"fjr run --ros2-robot exit {r.returncode}: {r.stderr.strip()[-300:]}")
        return
    s = summary(out)
    J, Jip = s["members"][0]["J"], in_process_J(fjr, scn, tmp)
    rel = (J - Jip) / abs(Jip)
    tol = TOL_J + held / round(T / 0.001)
    t = s["timing"]
    if held < 0:
        fails.append("the robot did not say how many steps it held")
    lat = t["latency_us"]
    print(f"J ros2-robot {J:.10g}, in-process {Jip:.10g}, relative {rel:+.3e} (tolerance "
          f"{tol:.4f}: {held} steps held); misses {t['misses']} of {t['steps']}; response median {lat['median']} us, "
          f"p99 {lat['p99']} us, max {lat['max']} us")
    if s["mode"] != "ros2-robot" or s["status"] != "ok":
        fails.append(f"summary mode {s['mode']} status {s['status']}")
    if not abs(rel) <= tol:
        fails.append(f"J relative difference {rel:+.3e} above {tol:.4f}")
    with open(os.path.join(out, "trace.csv")) as f:
        rows = sum(1 for _ in f) - 1
    steps = round(T / 0.001)
    if not (0.9 * (steps + 1) <= rows <= steps + 1):  # a row per JointState answered
        fails.append(f"trace.csv has {rows} rows for {steps + 1} steps")
    if not os.path.exists(os.path.join(out, "latency.csv")):
        fails.append("no latency.csv")


def case_robot(a, tmp, fails, stop_after=None):
    scn = scenario(a["src"], tmp, a["dom"])
    cmd = [a["robot"], "--scenario", scn, "--domain", a["dom"], "--namespace", NS,
           "--deadline-us", str(DEADLINE_US), "--timeout", "30", "--rtf", str(RTF)]
    if stop_after is not None:
        cmd += ["--stop-after", str(stop_after)]
    robot = start(cmd)
    out = os.path.join(tmp, "rr")
    t0 = time.monotonic()
    r = fjr_run(a["fjr"], scn, out, "--ros2-robot", NS)
    wall = time.monotonic() - t0
    rc, so, se = finish(robot)
    print(so.strip(), se.strip())
    if rc != 0:
        fails.append(f"the robot exited {rc}: {se.strip()[-300:]}")
    if stop_after is None:
        return compare_J(fails, a["fjr"], scn, tmp, r, out, held_of(so, r"held (\d+)"))
    print(r.stderr.strip())
    s = summary(out)
    reason = s["members"][0].get("reason", "")
    print(f"exit {r.returncode}, status {s['status']}, {wall:.2f} s: {reason}")
    if r.returncode != 3 or s["status"] != "peer_lost":
        fails.append(f"exit {r.returncode}, status {s['status']} (expected 3, peer_lost)")
    if "rt" + NS + "/joint_states" not in reason or "watchdog" not in reason:
        fails.append(f"the reason does not name the topic and the watchdog: {reason}")
    wd = s["timing"]["watchdog"]
    if not wd.get("fired") or wd.get("step") != stop_after + 1:
        fails.append(f"watchdog {wd}, expected fired at step {stop_after + 1}")


def sh(*cmd):
    return subprocess.run(list(cmd), stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                          text=True, timeout=30).returncode


def case_veth(a, tmp, fails):
    tag = str(os.getpid())
    rb, ws = "fjrr2rb" + tag, "fjrr2ws" + tag
    made = []
    try:
        for ns in (rb, ws):
            if sh("ip", "netns", "add", ns) != 0:
                print("SKIPPED: network namespaces are not permitted here (run as root)")
                return SKIP
            made.append(ns)
        if sh("ip", "link", "add", "r2a" + tag, "netns", rb, "type", "veth", "peer", "name",
              "r2b" + tag, "netns", ws) != 0:
            print("SKIPPED: cannot create a veth pair here")
            return SKIP
        for ns, dev, ip in ((rb, "r2a" + tag, "10.79.0.1"), (ws, "r2b" + tag, "10.79.0.2")):
            sh("ip", "-n", ns, "link", "set", "lo", "up")
            sh("ip", "-n", ns, "addr", "add", ip + "/30", "dev", dev)
            sh("ip", "-n", ns, "link", "set", dev, "up", "multicast", "on")
            # multicast (discovery) leaves through the veth, as a host's default route lets it
            sh("ip", "-n", ns, "route", "add", "224.0.0.0/4", "dev", dev)
        scn = scenario(a["src"], tmp, a["dom"])
        robot = start(["ip", "netns", "exec", rb, a["robot"], "--scenario", scn, "--domain",
                       a["dom"], "--namespace", NS, "--deadline-us", str(DEADLINE_US), "--timeout",
                       "30", "--rtf", str(RTF), "--interface", "10.79.0.1"])
        out = os.path.join(tmp, "rr")
        r = subprocess.run(["ip", "netns", "exec", ws, a["fjr"], "run", scn, "--no-plot",
                            "--out", out, "--ros2-robot", NS, "--interface", "10.79.0.2"],
                           stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                           timeout=60)
        rc, so, se = finish(robot)
        print(so.strip(), se.strip())
        if rc != 0:
            fails.append(f"the robot exited {rc}")
        return compare_J(fails, a["fjr"], scn, tmp, r, out, held_of(so, r"held (\d+)"))
    finally:
        for ns in reversed(made):
            sh("ip", "netns", "del", ns)
    return 0


def plant_cmd(a, scn):
    return [a["plant"], "--ros2", NS, "--scenario", scn]


def case_plant_pd(a, tmp, fails):
    # This case judges no timing: a 2 s watchdog, as a 0.2 s stall once ended the plant (and
    # left the controller waiting for the states it expected) in a full `ctest -L dds -j2`.
    scn = scenario(a["src"], tmp, a["dom"], watchdog=2.0)
    plant = start(plant_cmd(a, scn))
    steps = round(T / 0.001)
    pd = subprocess.run([a["pd"], "--domain", a["dom"], "--namespace", NS, "--target",
                         str(TARGET), "--mgl", "0.8", "--k", "31", "--kp", "2", "--kd", "0.3",
                         "--expect", str(steps + 1), "--timeout", "40"],
                        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, timeout=60)
    rc, so, se = finish(plant)
    print(pd.stdout.strip(), pd.stderr.strip())
    print(se.strip())
    if rc != 0 or pd.returncode != 0:
        fails.append(f"fjr-plant --ros2 exit {rc}, controller exit {pd.returncode}")
        return
    f = dict(zip(["states", "commands", "stamps_ok"],
                 [int(w.rstrip(",")) for w in pd.stdout.split()[2:7:2]]))
    x1 = float(pd.stdout.split("final x1 ")[1].split(",")[0])
    if f["states"] != steps + 1 or f["stamps_ok"] != steps:
        fails.append(f"the controller got {f}, expected {steps + 1} states on the k h grid")
    if not abs(x1 - TARGET) < 0.01:
        fails.append(f"the link ended at {x1}, not within 0.01 rad of {TARGET}")


def case_closed_loop(a, tmp, fails):
    # The scenario key instead of the flag: dds.ros2_robot: true under dds.ros2.namespace; the
    # comparison run of the same file with --in-process runs in process (there the scheduling
    # applies to the in-process loop's thread only when the scenario is paced; it is not).
    # pacing.scheduling for fjr run's control and receive threads: FIFO 10, reported.
    scn = scenario(a["src"], tmp, a["dom"], robot_key=True,
                   pacing_more="scheduling: {policy: fifo, priority: 10}, ")
    plant = start(plant_cmd(a, scn))
    out = os.path.join(tmp, "rr")
    r = fjr_run(a["fjr"], scn, out)
    rc, so, se = finish(plant)
    print(se.strip())
    if rc != 0:
        fails.append(f"fjr-plant --ros2 exit {rc}")
    if r.returncode == 0:
        sched = summary(out)["timing"]["scheduling"]
        print("scheduling of the control thread:", sched)
        want = "fifo" if os.geteuid() == 0 else "other"
        if not sched["requested"] or sched["policy"] != want or \
                (want == "other") != (sched["warning"] is not None):
            fails.append(f"timing.scheduling {sched}: expected {want} (euid {os.geteuid()})")
    return compare_J(fails, a["fjr"], scn, tmp, r, out, held_of(se, r"(\d+) held"))


def case_usage(a, tmp, fails):
    scn = scenario(a["src"], tmp, a["dom"])
    out = os.path.join(tmp, "u")
    cases = [
        ([a["fjr"], "run", scn, "--ros2-robot", "--in-process", "--out", out], "--ros2-robot"),
        ([a["fjr"], "run", scn, "--ros2-robot", "/a//b", "--out", out], "--ros2-robot"),
        ([a["fjr"], "run", scn, "--ros2-robot", "--ros2-mirror", "--out", out], "--ros2-robot"),
        ([a["fjr"], "run", scenario(a["src"], tmp, a["dom"], robot_key=True, name="m.yaml",
                                    more="ros2_mirror: true, "), "--out", out], "dds.ros2_robot"),
        ([a["fjr"], "optimize", scenario(a["src"], tmp, a["dom"], robot_key=True, name="o.yaml"),
          "--in-process", "--out", out], "dds.ros2_robot"),
        ([a["plant"], "--ros2"], "--scenario"),
        ([a["plant"], "--ros2", NS, "--scenario", scn, "--lane", "1"], "--lane"),
        ([a["plant"], "--ros2", "no_slash", "--scenario", scn], "--ros2"),
        ([a["plant"], "--ros2", NS, "--scenario", os.path.join(tmp, "none.yaml")], "none.yaml"),
    ]
    for cmd, names in cases:
        r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                           timeout=30)
        lines = r.stderr.strip().splitlines()
        print(" ".join(cmd[1:]), "->", r.returncode, lines)
        if r.returncode != 2 or len(lines) != 1 or names not in lines[0]:
            fails.append(f"{cmd[1:]}: exit {r.returncode}, stderr {lines} (expected 2, one line "
                         f"naming {names})")


def main():
    what, fjr, plant, robot, pd, src, dom = sys.argv[1:8]
    if what == "usage":
        fails = []
        with tempfile.TemporaryDirectory(prefix="fjr_ros2_robot.") as tmp:
            case_usage(dict(fjr=fjr, plant=plant, src=src, dom=dom), tmp, fails)
        for f in fails:
            print("FAIL:", f)
        return 1 if fails else 0
    if not robot or not os.path.exists(robot):
        print("SKIPPED: Cyclone DDS (cyclonedds-dev) is not installed; scripts/setup installs it")
        return SKIP
    a = dict(fjr=fjr, plant=plant, robot=robot, pd=pd, src=src, dom=dom)
    fails = []
    with tempfile.TemporaryDirectory(prefix="fjr_ros2_robot.") as tmp:
        cases = {"robot": lambda: case_robot(a, tmp, fails),
                 "peer_lost": lambda: case_robot(a, tmp, fails, stop_after=1000),
                 "plant_pd": lambda: case_plant_pd(a, tmp, fails),
                 "closed_loop": lambda: case_closed_loop(a, tmp, fails),
                 "veth": lambda: case_veth(a, tmp, fails)}
        if what not in cases:
            fails.append("unknown case " + what)
        elif cases[what]() == SKIP and not fails:
            return SKIP
    for f in fails:
        print("FAIL:", f)
    if not fails:
        print("ok")
    return 1 if fails else 0


if __name__ == "__main__":
    sys.exit(main())
