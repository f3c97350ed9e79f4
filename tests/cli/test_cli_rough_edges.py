#!/usr/bin/env python3
"""Rough edges a new user hits, through the real `fjr` binary. One case per call:

  progress_one_line_per_update_off_a_terminal   `fjr optimize` progress: newline-terminated
      lines when stderr is a pipe, the carriage-return line only on a terminal (a pty);
  resume_mismatch_names_the_key_before_any_lane   `--resume DIR` with another R: exit 2, one
      line naming key 'cost.R' and both values, and no lane started;
  run_lanes_refused_in_one_line   `fjr run --lanes 2`: exit 2, one line pointing at fjr optimize;
  kill9_leaves_no_scenario_file_in_temp   (DDS) a launcher killed with SIGKILL leaves nothing
      in $TMPDIR; the scenario file is DIR/optimizer-scenario.yaml, gone after a normal run;
  sigterm_node_reported_as_stopped_by_signal   (DDS) a plant stopped by SIGTERM mid-episode is
      reported as stopped by a signal, never "exited with code 0";
  step_timeout_message_states_dds_step_timeout   (DDS) a SIGSTOPped controller: the reason
      names the configured dds.step_timeout (0.1 s), not only the client's longer limit;
  sigstop_node_ends_the_run_within_the_status_timeout   (DDS) a SIGSTOPped plant is named as
      lost within the status timeout (2.5 s, statuses every 0.25 s) and `fjr` exits within 1.5 s
      after that (it took 8.3 s: it waited for the stopped child as for a running one).

usage: test_cli_rough_edges.py FJR_BINARY SOURCE_ROOT CASE DOMAIN
"""
import json
import os
import pty
import re
import select
import signal
import subprocess
import sys
import tempfile
import threading
import time

PAPER = "scenarios/paper_r10.yaml"


def scenario_with_dds(src, tmp, dds):
    """paper_r10.yaml with a `dds:` section (YAML flow text)."""
    text = open(os.path.join(src, PAPER)).read()
    path = os.path.join(tmp, "s.yaml")
    with open(path, "w") as f:
        f.write(text.rstrip("\n") + "\ndds: " + dds + "\n")
    return path


class Launched:
    """A `fjr` process whose stderr lines are collected by a thread."""

    def __init__(self, argv, env=None):
        self.proc = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                     text=True, env=env)
        self.lines = []
        self.t = threading.Thread(target=self._read, daemon=True)
        self.t.start()
        self.out = ""

    def _read(self):
        for line in self.proc.stderr:
            self.lines.append(line)

    def wait_line(self, pattern, timeout):
        end = time.time() + timeout
        while time.time() < end:
            for line in list(self.lines):
                m = re.search(pattern, line)
                if m:
                    return m
            if self.proc.poll() is not None and not self.t.is_alive():
                break
            time.sleep(0.02)
        return None

    def finish(self, timeout):
        try:
            self.out, _ = self.proc.communicate(timeout=timeout)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.out, _ = self.proc.communicate()
            return None
        self.t.join(5)
        return self.proc.returncode

    def stderr(self):
        return "".join(self.lines)


def pid_alive(pid):
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().split(")")[-1].split()[0] != "Z"
    except OSError:
        return False


def started_pids(launched):
    m = launched.wait_line(r"started plant (\d+), reference (\d+), controller (\d+)", 30)
    return tuple(int(x) for x in m.groups()) if m else None


def case_progress(fjr, src, dom, tmp, fails):
    argv = [fjr, "optimize", os.path.join(src, PAPER), "--in-process", "--max-evals", "30",
            "--no-plot"]
    p = subprocess.run(argv + ["--out", os.path.join(tmp, "pipe")], capture_output=True,
                       text=True, timeout=120)
    evals = [l for l in p.stderr.split("\n") if l.startswith("[optimize] eval")]
    if p.returncode != 0 or "\r" in p.stderr or len(evals) < 2:
        fails.append(f"pipe: exit {p.returncode}, {len(evals)} eval lines, "
                     f"carriage returns: {p.stderr.count(chr(13))}: {p.stderr[-400:]!r}")
    # On a terminal: the line rewrites itself.
    master, slave = pty.openpty()
    proc = subprocess.Popen(argv + ["--out", os.path.join(tmp, "tty")], stdout=subprocess.DEVNULL,
                            stderr=slave)
    os.close(slave)
    got = b""
    end = time.time() + 120
    while time.time() < end:
        r, _, _ = select.select([master], [], [], 0.5)
        if r:
            try:
                chunk = os.read(master, 4096)
            except OSError:
                break
            if not chunk:
                break
            got += chunk
        elif proc.poll() is not None:
            break
    proc.wait(timeout=30)
    os.close(master)
    if proc.returncode != 0 or b"\r[optimize] eval" not in got:
        fails.append(f"tty: exit {proc.returncode}, output {got[-300:]!r}")


def case_resume(fjr, src, dom, tmp, fails):
    out = os.path.join(tmp, "o")
    p = subprocess.run([fjr, "optimize", os.path.join(src, PAPER), "--in-process", "--max-evals",
                        "3", "--no-plot", "--out", out], capture_output=True, text=True,
                       timeout=120)
    if p.returncode != 0:
        fails.append(f"first run: exit {p.returncode}: {p.stderr[-300:]!r}")
        return
    for mode in ([], ["--in-process"]):
        p = subprocess.run([fjr, "optimize", os.path.join(src, PAPER), "--R", "0.1", "--resume",
                            out, "--no-plot", "--domain", str(dom)] + mode,
                           capture_output=True, text=True, timeout=60)
        lines = p.stderr.strip().splitlines()
        want = f"key 'cost.R': the run in {out} has 10, this scenario 0.1"
        if p.returncode != 2 or len(lines) != 1 or want not in lines[0]:
            fails.append(f"resume {mode}: exit {p.returncode}, stderr {p.stderr[-500:]!r}")


def case_lanes(fjr, src, dom, tmp, fails):
    p = subprocess.run([fjr, "run", os.path.join(src, PAPER), "--lanes", "2", "--out",
                        os.path.join(tmp, "r")], capture_output=True, text=True, timeout=30)
    lines = p.stderr.strip().splitlines()
    if (p.returncode != 2 or len(lines) != 1 or "'--lanes'" not in lines[0]
            or "fjr optimize" not in lines[0]):
        fails.append(f"fjr run --lanes 2: exit {p.returncode}, stderr {p.stderr!r}")


def case_kill9(fjr, src, dom, tmp, fails):
    private_tmp = os.path.join(tmp, "tmpdir")
    os.mkdir(private_tmp)
    env = dict(os.environ, TMPDIR=private_tmp)
    scn = scenario_with_dds(src, tmp, "{domain: %d}" % dom)
    out = os.path.join(tmp, "killed")
    run = Launched([fjr, "optimize", scn, "--max-evals", "500", "--no-plot", "--out", out], env)
    lanes = started_pids(run)
    m = run.wait_line(r"started fjr-optimizer (\d+)", 30)
    if not lanes or not m:
        run.proc.kill()
        run.finish(10)
        fails.append(f"no lane or optimiser started: {run.stderr()[-500:]!r}")
        return
    opt = int(m.group(1))
    time.sleep(1.0)
    scenario_file = os.path.join(out, "optimizer-scenario.yaml")
    had_file = os.path.exists(scenario_file)
    run.proc.send_signal(signal.SIGKILL)
    run.finish(10)
    # Its children get SIGTERM (PR_SET_PDEATHSIG) and stop by themselves.
    end = time.time() + 30
    while time.time() < end and any(pid_alive(p) for p in lanes + (opt,)):
        time.sleep(0.1)
    left = [p for p in lanes + (opt,) if pid_alive(p)]
    if left:
        fails.append(f"processes still alive 30 s after the launcher's SIGKILL: {left}")
    leftovers = [f for f in os.listdir(private_tmp) if f.startswith("fjr-optimize")]
    if leftovers:
        fails.append(f"left in TMPDIR after kill -9: {leftovers}")
    if not had_file:
        fails.append(f"{scenario_file} did not exist while the run was going")
    # A normal run removes its scenario file.
    out2 = os.path.join(tmp, "normal")
    p = subprocess.run([fjr, "optimize", scn, "--max-evals", "2", "--no-plot", "--out", out2],
                       capture_output=True, text=True, timeout=120, env=env)
    if p.returncode != 0 or os.path.exists(os.path.join(out2, "optimizer-scenario.yaml")):
        fails.append(f"normal run: exit {p.returncode}, files {sorted(os.listdir(out2))}: "
                     f"{p.stderr[-300:]!r}")
    if os.listdir(private_tmp):
        fails.append(f"left in TMPDIR after a normal run: {os.listdir(private_tmp)}")


def long_run(fjr, src, dom, tmp, dds_extra=""):
    # 70,000 steps of 0.1 ms: several seconds over DDS, long enough to act mid-episode.
    scn = scenario_with_dds(src, tmp, "{domain: %d%s}" % (dom, dds_extra))
    out = os.path.join(tmp, "long")
    run = Launched([fjr, "run", scn, "--h", "0.0001", "--trace-every", "100", "--no-plot",
                    "--out", out])
    return run, out


def summary_reason(out):
    try:
        s = json.load(open(os.path.join(out, "summary.json")))
    except (OSError, ValueError):
        return None, ""
    return s.get("status"), ((s.get("members") or [{}])[0]).get("reason", "")


def case_sigterm(fjr, src, dom, tmp, fails):
    run, out = long_run(fjr, src, dom, tmp)
    pids = started_pids(run)
    ready = run.wait_line(r"ready in", 30)
    if not pids or not ready:
        run.proc.kill()
        run.finish(10)
        fails.append(f"the lane did not get ready: {run.stderr()[-500:]!r}")
        return
    time.sleep(0.3)
    os.kill(pids[0], signal.SIGTERM)  # the plant, a child of the fjr we started
    rc = run.finish(60)
    status, reason = summary_reason(out)
    # Either the launcher sees the child's clean exit first, or the lane client the node's
    # LANE_STOPPING announcement: both say that it stopped.
    said = "was stopped by signal 15 (SIGTERM) (it exited cleanly with code 143)" in reason or \
        "announced that it is stopping" in reason
    if rc != 3 or status not in ("peer_lost", "timeout") or "exited with code 0" in reason or \
            not said:
        fails.append(f"exit {rc}, status {status!r}, reason {reason!r}, "
                     f"stderr {run.stderr()[-400:]!r}")
    print("reason:", reason)


def case_step_timeout(fjr, src, dom, tmp, fails):
    # The client's own limit is dds.step_timeout + 2 s; only below the 2.5 s status loss of the
    # stopped controller does its message come first: 0.1 s + 2 s. Which comes first is a race
    # (statuses every 0.25 s), so up to 3 attempts; the client's message must name 0.1 s.
    for attempt in range(3):
        sub = os.path.join(tmp, f"a{attempt}")
        os.mkdir(sub)
        run, out = long_run(fjr, src, dom, sub, ", step_timeout: 0.1")
        pids = started_pids(run)
        ready = run.wait_line(r"ready in", 30)
        if not pids or not ready:
            run.proc.kill()
            run.finish(10)
            print(f"attempt {attempt}: the lane did not get ready: {run.stderr()[-300:]!r}")
            continue
        time.sleep(0.3)
        controller = pids[2]
        os.kill(controller, signal.SIGSTOP)  # a child of the fjr we started
        try:
            rc = run.finish(60)
        finally:
            if pid_alive(controller):
                os.kill(controller, signal.SIGCONT)
        status, reason = summary_reason(out)
        print(f"attempt {attempt}: exit {rc}, reason: {reason}")
        if reason.startswith("no progress on lane 0"):
            if rc != 3 or "dds.step_timeout = 0.1 s" not in reason:
                fails.append(f"exit {rc}, status {status!r}, reason {reason!r}")
            return
    fails.append("the client's no-progress message never came first in 3 attempts")


def case_sigstop(fjr, src, dom, tmp, fails):
    run, out = long_run(fjr, src, dom, tmp)
    pids = started_pids(run)
    ready = run.wait_line(r"ready in", 30)
    if not pids or not ready:
        run.proc.kill()
        run.finish(10)
        fails.append(f"the lane did not get ready: {run.stderr()[-300:]!r}")
        return
    time.sleep(0.3)
    plant = pids[0]
    t0 = time.monotonic()
    os.kill(plant, signal.SIGSTOP)  # a child of the fjr we started
    try:
        lost = run.wait_line(r"plant of lane 0 .* lost: no lane status for 2\.5 s", 30)
        t_lost = time.monotonic() - t0
        rc = run.finish(60)
        t_exit = time.monotonic() - t0
    finally:
        if pid_alive(plant):
            os.kill(plant, signal.SIGCONT)
    status, reason = summary_reason(out)
    print(f"named after {t_lost:.2f} s, fjr exited after {t_exit:.2f} s, exit {rc}: {reason}")
    # Statuses come every 0.25 s: the last one up to 0.25 s before the SIGSTOP, the check every
    # 10 ms. Then fjr stops the lane, computes the continuous reference and writes the summary.
    if not lost or t_lost > 2.5 + 0.3:
        fails.append(f"the plant was not named lost within 2.8 s ({t_lost:.2f} s): "
                     f"{run.stderr()[-400:]!r}")
    if rc != 3 or status != "peer_lost" or "plant of lane 0" not in reason:
        fails.append(f"exit {rc}, status {status!r}, reason {reason!r}")
    if t_exit > t_lost + 1.5:
        fails.append(f"fjr exited {t_exit - t_lost:.2f} s after naming the stopped plant "
                     f"(at most 1.5 s): {run.stderr()[-400:]!r}")
    end = time.time() + 10
    while time.time() < end and any(pid_alive(p) for p in pids):
        time.sleep(0.05)
    if any(pid_alive(p) for p in pids):
        fails.append(f"node processes left: {[p for p in pids if pid_alive(p)]}")


CASES = {
    "progress_one_line_per_update_off_a_terminal": case_progress,
    "resume_mismatch_names_the_key_before_any_lane": case_resume,
    "run_lanes_refused_in_one_line": case_lanes,
    "kill9_leaves_no_scenario_file_in_temp": case_kill9,
    "sigterm_node_reported_as_stopped_by_signal": case_sigterm,
    "step_timeout_message_states_dds_step_timeout": case_step_timeout,
    "sigstop_node_ends_the_run_within_the_status_timeout": case_sigstop,
}


def main():
    fjr, src, case, dom = sys.argv[1], sys.argv[2], sys.argv[3], int(sys.argv[4])
    fails = []
    with tempfile.TemporaryDirectory(prefix="fjr_rough.") as tmp:
        CASES[case](fjr, src, dom, tmp, fails)
    for f in fails:
        print("FAIL:", f)
    return 1 if fails else 0


if __name__ == "__main__":
    sys.exit(main())
