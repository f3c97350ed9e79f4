#!/usr/bin/env python3
"""`fjr fmu export` (docs/fmi.md): every modelDescription.xml it writes is well formed
(xmllint --noout and xml.etree) and keeps the FMI 2.0 / 3.0 rules on its variables (name,
valueReference, causality, variability, initial, start, units, ModelStructure); the archive
holds the library where the version wants it; the scenario's values are the start values; a
scenario that no FMU can hold is one line and exit 2.

usage: test_fmu_description.py FJR SOURCE_ROOT"""
import os
import re
import shutil
import subprocess
import sys
import tempfile
import xml.etree.ElementTree as ET
import zipfile

FJR, ROOT = sys.argv[1], sys.argv[2]
SCENARIO = os.path.join(ROOT, "scenarios", "paper_r10.yaml")
PLATFORM = {2: "linux64", 3: "x86_64-linux"}
CAUSALITIES = {"parameter", "calculatedParameter", "input", "output", "local", "independent"}
VARIABILITIES = {"constant", "fixed", "tunable", "discrete", "continuous"}
failures = []


def check(ok, what):
    if not ok:
        failures.append(what)


def variables(root, version):
    out = []
    for index, v in enumerate(root.find("ModelVariables"), start=1):
        typed = v if version == 3 else v.find("Real")
        check(typed is not None, f"variable {v.get('name')}: no Real element")
        out.append((index, v, typed if typed is not None else v))
    return out


def check_variable(name, v, typed, units):
    caus, var, init = v.get("causality"), v.get("variability"), v.get("initial")
    start = typed.get("start")
    check(caus in CAUSALITIES, f"{name}: causality {caus}")
    check(var in VARIABILITIES, f"{name}: variability {var}")
    if caus == "independent":
        check(start is None and init is None and var == "continuous", f"{name}: independent")
    if caus == "input":
        check(start is not None and init is None, f"{name}: an input needs a start, no initial")
    if caus == "parameter":
        check(var in ("fixed", "tunable") and init == "exact" and start is not None,
              f"{name}: a parameter is fixed/tunable, initial exact, with a start")
    if var == "constant":
        check(caus in ("output", "local") and init == "exact" and start is not None,
              f"{name}: a constant is output/local, initial exact, with a start")
    if caus == "output":
        check(init == "calculated" and start is None, f"{name}: output calculated, no start")
    if typed.get("unit") is not None:
        check(typed.get("unit") in units, f"{name}: unit {typed.get('unit')} not defined")
    if start is not None:
        float(start)


def check_structure(root, version, vars_, outputs):
    ms = root.find("ModelStructure")
    inputs = {(i if version == 2 else int(v.get("valueReference")))
              for i, v, _ in vars_ if v.get("causality") == "input"}
    key = "index" if version == 2 else "valueReference"
    listed = ms.findall("Outputs/Unknown") if version == 2 else ms.findall("Output")
    got = [int(u.get(key)) for u in listed]
    check(got == outputs, f"ModelStructure outputs {got} != {outputs}")
    for u in listed:
        deps = [int(d) for d in (u.get("dependencies") or "").split()]
        check(set(deps) <= inputs, f"output {u.get(key)} depends on non-inputs {deps}")
    initial = ms.findall("InitialUnknowns/Unknown") if version == 2 else ms.findall("InitialUnknown")
    check([int(u.get(key)) for u in initial] == outputs, "InitialUnknowns are not the outputs")


def check_description(xml, version, role):
    root = ET.fromstring(xml)
    check(root.tag == "fmiModelDescription" and root.get("fmiVersion") == f"{version}.0",
          f"{role} FMI {version}: root")
    token = root.get("guid" if version == 2 else "instantiationToken") or ""
    check(re.fullmatch(r"\{[0-9a-f]{8}-[0-9a-f]{4}-[0-9a-f]{4}-[0-9a-f]{4}-[0-9a-f]{12}\}",
                       token) is not None, f"token {token}")
    cs = root.find("CoSimulation")
    check(cs is not None and cs.get("modelIdentifier") == f"fjr_{role}", "modelIdentifier")
    units = {u.get("name") for u in root.iter("Unit")}
    vars_ = variables(root, version)
    names = [v.get("name") for _, v, _ in vars_]
    vrs = [int(v.get("valueReference")) for _, v, _ in vars_]
    check(len(set(names)) == len(names), "duplicate names")
    check(len(set(vrs)) == len(vrs), "duplicate value references")
    for _, v, typed in vars_:
        check_variable(v.get("name"), v, typed, units)
    outputs = [(i if version == 2 else int(v.get("valueReference")))
               for i, v, _ in vars_ if v.get("causality") == "output"]
    check_structure(root, version, vars_, outputs)
    starts = {v.get("name"): typed.get("start") for _, v, typed in vars_}
    return names, starts


def export(out, role, version):
    p = subprocess.run([FJR, "fmu", "export", SCENARIO, "--role", role, "--fmi", str(version),
                        "--out", out], capture_output=True, text=True, timeout=60)
    check(p.returncode == 0, f"export {role} {version}: exit {p.returncode} {p.stderr}")
    return p.stdout.strip()


def main():
    tmp = tempfile.mkdtemp(prefix="fjr-fmu-xml-")
    xmllint = shutil.which("xmllint")
    try:
        for version in (2, 3):
            for role in ("controller", "plant"):
                path = export(os.path.join(tmp, str(version)), role, version)
                with zipfile.ZipFile(path) as z:
                    check(z.testzip() is None, f"{path}: CRC")
                    members = set(z.namelist())
                    lib = f"binaries/{PLATFORM[version]}/fjr_{role}.so"
                    check({"modelDescription.xml", lib, "resources/fjr_fmu.txt"} <= members,
                          f"{path}: entries {sorted(members)}")
                    xml = z.read("modelDescription.xml")
                    z.extract("modelDescription.xml", tmp)
                if xmllint:
                    r = subprocess.run([xmllint, "--noout", os.path.join(tmp, "modelDescription.xml")],
                                       capture_output=True, text=True, timeout=30)
                    check(r.returncode == 0, f"xmllint {role} {version}: {r.stderr}")
                names, starts = check_description(xml, version, role)
                if role == "controller":
                    check(["x1", "x2", "x3", "x4"] == names[1:5] and "u" in names, "controller I/O")
                    check(float(starts["lambda2"]) == -703.66, f"lambda2 {starts['lambda2']}")
                    check(float(starts["model.Jm"]) == 0.004, "model.Jm")
                else:
                    check(float(starts["k"]) == 31.0 and float(starts["h"]) == 0.001, "k, h")
                    check("node2.x4" in names and "node3.x1" not in names, "node outputs")
        # A scenario no FMU can hold: one line, exit 2.
        bad = os.path.join(tmp, "affine.yaml")
        with open(SCENARIO) as f, open(bad, "w") as g:
            g.write(f.read().replace("hold: zoh", "hold: affine"))
        p = subprocess.run([FJR, "fmu", "export", bad, "--role", "plant", "--out", tmp],
                           capture_output=True, text=True, timeout=60)
        check(p.returncode == 2 and len(p.stderr.strip().splitlines()) == 1 and
              "zero-order hold" in p.stderr, f"affine export: {p.returncode} {p.stderr!r}")
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    for f in failures:
        print("FAIL:", f)
    print(f"{len(failures)} failures" if failures else "modelDescription.xml: all checks passed")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
