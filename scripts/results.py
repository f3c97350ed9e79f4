#!/usr/bin/env python3
"""Reads fjr output folders (summary.json, trace.csv, history.csv); used by scripts/demo and
scripts/test-docker.

  results.py table DIR            the summary table of a run or an optimisation
  results.py compare DIR REF      exit 0 when DIR reproduces REF bit for bit: every member's J
                                  (and the optimiser's best J and gains) as the same double,
                                  trace.csv and history.csv byte for byte; prints both J
Exit codes: 0 ok / identical, 1 different, 2 a missing or unreadable file.
"""
import json
import os
import struct
import sys


def load(d):
    p = os.path.join(d, "summary.json")
    try:
        with open(p) as f:
            return json.load(f)
    except (OSError, ValueError) as e:
        print(f"results.py: {p}: {e}", file=sys.stderr)
        sys.exit(2)


def fmt(x, spec):
    return "null" if x is None else format(x, spec)


def table(d):
    s = load(d)
    print(f"{s.get('scenario')}: mode {s.get('mode')}, h = {s.get('h_s')} s, hold {s.get('hold')}, "
          f"status {s.get('status')}, wall {fmt(s.get('wall_s'), '.2f')} s")
    o = s.get("optimizer")
    if o:
        g = ", ".join(format(v, ".6g") for v in o.get("best_gains", []))
        print(f"optimizer {o.get('algorithm')}: {o.get('evaluations')} evaluations, "
              f"{o.get('episodes')} episodes, {o.get('lanes')} lane(s), restarts {o.get('restarts')}")
        print(f"  start J {fmt(o.get('start_J'), '.10g')}  ->  best J {fmt(o.get('best_J'), '.10g')} "
              f"({o.get('best_J_which')})")
        print(f"  best gains [{g}], continuous J {fmt(o.get('best_J_continuous'), '.10g')}")
    cols = ["member", "status", "J", "J_e", "int_du2", "u0", "tube_e1", "tube_e2", "tube_e3", "tube_e4"]
    print("  ".join(f"{c:>13}" for c in cols))
    for m in s.get("members", []):
        tube = m.get("tube_s") or {}
        row = [str(m.get("member")), str(m.get("status")), fmt(m.get("J"), ".11g"),
               fmt(m.get("J_e"), ".8g"), fmt(m.get("int_du2"), ".8g"), fmt(m.get("u0"), ".8g")]
        row += [fmt(tube.get(f"e{i}"), ".4g") for i in range(1, 5)]
        print("  ".join(f"{c:>13}" for c in row))
        if m.get("reason"):
            print(f"       reason: {m['reason']}")


def bits(x):
    return "null" if x is None else struct.pack("<d", x).hex()


def compare(d, ref):
    a, b = load(d), load(ref)
    ok = True
    ma, mb = a.get("members", []), b.get("members", [])
    if len(ma) != len(mb):
        print(f"members: {len(ma)} in {d}, {len(mb)} in {ref}")
        ok = False
    for x, y in zip(ma, mb):
        same = bits(x.get("J")) == bits(y.get("J")) and x.get("gains") == y.get("gains")
        print(f"member {x.get('member')}: J {x.get('J')!r} ({a.get('mode')}) vs {y.get('J')!r} "
              f"({b.get('mode')}): {'identical' if same else 'DIFFERENT'}")
        ok &= same
    oa, ob = a.get("optimizer"), b.get("optimizer")
    if oa or ob:
        oa, ob = oa or {}, ob or {}
        for k in ("best_J", "best_J_continuous", "start_J"):
            same = bits(oa.get(k)) == bits(ob.get(k))
            print(f"optimizer {k}: {oa.get(k)!r} vs {ob.get(k)!r}: {'identical' if same else 'DIFFERENT'}")
            ok &= same
        for k in ("best_gains", "evaluations", "episodes"):
            if k == "episodes" and oa.get("lanes") != ob.get("lanes"):
                # The episode count is a function of the live lanes (a batch is split over
                # them); a run that lost a lane on the way (and re-ran its episodes on the
                # others) ends with fewer, and no J or gain changes with it.
                print(f"optimizer episodes: {oa.get(k)} on {oa.get('lanes')} lane(s) at the end vs "
                      f"{ob.get(k)} on {ob.get('lanes')}: not compared (the lanes differ)")
                continue
            same = oa.get(k) == ob.get(k)
            print(f"optimizer {k}: {oa.get(k)} vs {ob.get(k)}: {'identical' if same else 'DIFFERENT'}")
            ok &= same
    for name in ("trace.csv", "history.csv"):
        pa, pb = os.path.join(d, name), os.path.join(ref, name)
        if not os.path.exists(pa) and not os.path.exists(pb):
            continue
        try:
            with open(pa, "rb") as f:
                ta = f.read()
            with open(pb, "rb") as f:
                tb = f.read()
        except OSError as e:
            print(f"results.py: {e}", file=sys.stderr)
            sys.exit(2)
        same = ta == tb
        la, lb = ta.count(b"\n"), tb.count(b"\n")
        print(f"{name}: {la} vs {lb} lines, {len(ta)} vs {len(tb)} bytes: "
              f"{'identical' if same else 'DIFFERENT'}")
        ok &= same
    return 0 if ok else 1


def main(argv):
    if len(argv) == 3 and argv[1] == "table":
        table(argv[2])
        return 0
    if len(argv) == 4 and argv[1] == "compare":
        return compare(argv[2], argv[3])
    print(__doc__.strip(), file=sys.stderr)
    return 2


if __name__ == "__main__":
    sys.exit(main(sys.argv))
