#!/usr/bin/env python3
"""The network flags are declared once (runtime/fjr/runtime/network_flags.hpp): `fjr run`,
`fjr optimize`, `fjr profile` and every node program list --interface, --peer,
--discovery-server, --no-multicast and --max-participants-per-host with the same text.

usage: test_cli_network_flags.py FJR_BINARY [NODE_PROGRAM ...]
"""
import re
import subprocess
import sys

FLAGS = ["--interface", "--peer", "--discovery-server", "--no-multicast",
         "--max-participants-per-host"]


def flag_lines(cmd):
    p = subprocess.run(cmd + ["--help"], capture_output=True, text=True, timeout=30)
    if p.returncode != 0:
        raise SystemExit(f"{' '.join(cmd)} --help: exit {p.returncode}: {p.stderr!r}")
    found, flag = {}, None
    for line in p.stdout.splitlines():
        m = re.match(r"\s*(-[-a-zA-Z]*)(.*)$", line)
        if m:  # an option's line (a long name puts its description on the next line)
            flag = m.group(1) if m.group(1) in FLAGS else None
            if flag:
                found[flag] = m.group(2)
        elif flag and line.strip():
            found[flag] += " " + line
        else:
            flag = None
    return {f: " ".join(t.split()) for f, t in found.items()}  # the columns differ per program


def main():
    fjr, nodes = sys.argv[1], sys.argv[2:]
    programs = [[fjr, "run"], [fjr, "optimize"], [fjr, "profile"]] + [[n] for n in nodes]
    want = flag_lines(programs[0])
    fails = [f"fjr run --help lacks {f}" for f in FLAGS if f not in want]
    for cmd in programs[1:]:
        got = flag_lines(cmd)
        for f in FLAGS:
            if got.get(f) != want.get(f):
                fails.append(f"{' '.join(cmd)} --help: {f} {got.get(f)!r}, "
                             f"fjr run --help: {want.get(f)!r}")
    for f in fails:
        print("FAIL", f)
    if fails:
        sys.exit(1)
    print(f"ok   {len(FLAGS)} network flags, the same help in {len(programs)} programs")


if __name__ == "__main__":
    main()
