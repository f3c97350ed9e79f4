#!/usr/bin/env python3
"""`fjr run --record FILE.mcap` of the paper scenario, read by MCAP readers fjr did not write.

tools/mcap-check/check.js (installed by scripts/setup: @mcap/core, @foxglove/rosmsg,
@foxglove/rosmsg2-serialization from the npm registry) reads every record, checks both CRCs,
the statistics and the summary metadata, decodes every message with its ros2msg schema and
compares it with trace.csv. The run is --in-process (the recording is fed by the trace rows,
the same in every mode). Also: a --record path that cannot be created is exit 2.

usage: test_mcap_record.py FJR SOURCE_ROOT
(skipped when node or tools/mcap-check/node_modules is missing.)
"""
import os
import shutil
import subprocess
import sys
import tempfile

SKIP = 77


def main():
    fjr, src = sys.argv[1:3]
    tool = os.path.join(src, "tools", "mcap-check")
    node = shutil.which("node")
    if not node or not os.path.isdir(os.path.join(tool, "node_modules", "@mcap", "core")):
        print("SKIPPED: the MCAP checker is not installed (node and tools/mcap-check/node_modules;"
              " scripts/setup installs them)")
        return SKIP
    fails = []
    with tempfile.TemporaryDirectory(prefix="fjr_mcap.") as tmp:
        out, mcap = os.path.join(tmp, "run"), os.path.join(tmp, "paper_r10.mcap")
        r = subprocess.run([fjr, "run", os.path.join(src, "scenarios", "paper_r10.yaml"),
                            "--in-process", "--no-plot", "--out", out, "--record", mcap],
                           stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, timeout=120)
        print(r.stdout.strip().splitlines()[-2] if r.stdout.strip() else "")
        if r.returncode != 0:
            fails.append(f"fjr run --record exited {r.returncode}: {r.stderr[-500:]}")
        else:
            c = subprocess.run([node, os.path.join(tool, "check.js"), mcap,
                                os.path.join(out, "trace.csv"), "/fjr"],
                               stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                               timeout=120)
            print(c.stdout.strip())
            if c.returncode != 0:
                fails.append(f"check.js exited {c.returncode}")
        bad = subprocess.run([fjr, "run", os.path.join(src, "scenarios", "paper_r10.yaml"),
                              "--in-process", "--no-plot", "--out", out, "--record",
                              os.path.join(tmp, "no", "such", "dir", "x.mcap")],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                             timeout=60)
        if bad.returncode != 2 or "--record" not in bad.stderr:
            fails.append(f"an uncreatable --record file: exit {bad.returncode}, {bad.stderr!r}")
    for f in fails:
        print("FAIL:", f)
    return 1 if fails else 0


if __name__ == "__main__":
    sys.exit(main())
