#!/usr/bin/env python3
"""Real summaries of `fjr run` (continuous, in-process, robust in-process, distributed) and
`fjr optimize` (in-process, distributed) validate against docs/summary.schema.json; every
property in the schema has a description; a summary with a wrong type or without `about` does
not validate (the check can fail). Distributed runs use DDS domain DOMAIN.

usage: test_summary_schema.py FJR_BINARY SOURCE_ROOT DOMAIN
"""
import copy
import json
import os
import subprocess
import sys
import tempfile

try:
    import jsonschema
except ImportError:
    print("FAIL: python3-jsonschema is not installed (scripts/setup installs it)")
    sys.exit(1)


def undescribed(node, where, out):
    """Paths of schema properties without a description."""
    if isinstance(node, dict):
        for k, v in (node.get("properties") or {}).items():
            if not isinstance(v, dict) or not v.get("description"):
                out.append(f"{where}.{k}")
        for k, v in node.items():
            undescribed(v, f"{where}.{k}", out)
    elif isinstance(node, list):
        for i, v in enumerate(node):
            undescribed(v, f"{where}[{i}]", out)
    return out


def main():
    fjr, src, dom = sys.argv[1], sys.argv[2], sys.argv[3]
    schema = json.load(open(os.path.join(src, "docs", "summary.schema.json")))
    jsonschema.Draft7Validator.check_schema(schema)
    v = jsonschema.Draft7Validator(schema)
    fails = [f"no description: {p}" for p in undescribed(schema, "schema", [])]
    paper = os.path.join(src, "scenarios", "paper_r10.yaml")
    robust = os.path.join(src, "scenarios", "robust_r10.yaml")
    runs = {
        "run --continuous": ["run", paper, "--continuous"],
        "run --in-process": ["run", paper, "--in-process"],
        "run robust --in-process": ["run", robust, "--in-process"],
        "run (distributed)": ["run", paper, "--domain", dom],
        "optimize --in-process": ["optimize", paper, "--in-process", "--max-evals", "3"],
        "optimize (distributed)": ["optimize", paper, "--max-evals", "3", "--domain", dom],
    }
    summaries = {}
    with tempfile.TemporaryDirectory(prefix="fjr_schema.") as tmp:
        for i, (name, args) in enumerate(runs.items()):
            out = os.path.join(tmp, str(i))
            p = subprocess.run([fjr] + args + ["--no-plot", "--out", out], capture_output=True,
                               text=True, timeout=180)
            try:
                s = json.load(open(os.path.join(out, "summary.json")))
            except (OSError, ValueError) as e:
                fails.append(f"{name}: exit {p.returncode}, no summary ({e}): {p.stderr[-300:]!r}")
                continue
            summaries[name] = s
            errors = sorted(v.iter_errors(s), key=lambda e: list(e.path))
            for e in errors[:5]:
                fails.append(f"{name}: {'/'.join(map(str, e.path))}: {e.message[:200]}")
            print(f"{name}: exit {p.returncode}, {len(errors)} schema error(s)")
    if "optimize --in-process" in summaries:
        s = summaries["optimize --in-process"]
        if s["mode"] != "continuous" or s["hold"] != "none" or s["optimizer"]["mode"] != "in-process":
            fails.append(f"optimize: top level {s['mode']}/{s['hold']}, optimizer.mode "
                         f"{s['optimizer'].get('mode')}")
        bad = copy.deepcopy(s)
        bad["members"][0]["J"] = "5.6"
        del bad["about"]
        if v.is_valid(bad):
            fails.append("a summary with a string J and no `about` validates")
    for f in fails:
        print("FAIL:", f)
    return 1 if fails else 0


if __name__ == "__main__":
    sys.exit(main())
