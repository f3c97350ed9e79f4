#!/usr/bin/env python3
"""The ROS 2 package's URDF: check_urdf (urdfdom) parses it, it has the two revolute joints link
and motor, and its inertias are the paper scenario's (scenarios/paper_r10.yaml, plant:): the
link's inertia about the joint axis (about the centre of mass plus m l^2) is I, its m g l is
Mgl, the rotor's is Jm; the ros2_control section gives the motor an effort command.

usage: test_urdf.py SOURCE_ROOT CHECK_URDF  (CHECK_URDF empty: skipped, liburdfdom-tools missing)
"""
import os
import re
import subprocess
import sys
import xml.etree.ElementTree as ET

SKIP = 77
G = 9.80665


def main():
    src, check = sys.argv[1], sys.argv[2] if len(sys.argv) > 2 else ""
    if not check:
        print("SKIPPED: check_urdf is not installed (Debian liburdfdom-tools; scripts/setup)")
        return SKIP
    urdf = os.path.join(src, "ros2", "package", "fjr_robot", "urdf", "fjr_robot.urdf")
    fails = []
    r = subprocess.run([check, urdf], stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                       text=True, timeout=60)
    print(r.stdout.strip())
    if r.returncode != 0 or "Successfully Parsed" not in r.stdout:
        fails.append(f"check_urdf exited {r.returncode}")
    with open(os.path.join(src, "scenarios", "paper_r10.yaml")) as f:
        plant_line = next(line for line in f if line.startswith("plant:"))
    plant = {k: float(v) for k, v in re.findall(r"(\w+):\s*([-0-9.e]+)", plant_line)}
    root = ET.parse(urdf).getroot()
    joints = {j.get("name"): j for j in root.findall("joint")}
    for name, child in (("link", "link_body"), ("motor", "motor_rotor")):
        j = joints.get(name)
        if j is None or j.get("type") != "revolute" or j.find("child").get("link") != child:
            fails.append(f"no revolute joint {name} to {child}")
    links = {lk.get("name"): lk for lk in root.findall("link")}
    body = links["link_body"].find("inertial")
    m = float(body.find("mass").get("value"))
    l = abs(float(body.find("origin").get("xyz").split()[2]))
    iyy = float(body.find("inertia").get("iyy"))
    rotor = float(links["motor_rotor"].find("inertial/inertia").get("iyy"))
    got = {"I": iyy + m * l * l, "Mgl": m * G * l, "Jm": rotor}
    for k, v in got.items():
        print(f"{k}: URDF {v:.12g}, scenario {plant[k]:.12g}")
        if abs(v - plant[k]) > 1e-9 * max(1.0, abs(plant[k])):
            fails.append(f"{k} = {v} in the URDF, {plant[k]} in the scenario")
    rc = root.find("ros2_control")
    motor_cmd = [] if rc is None else [
        c.get("name") for j in rc.findall("joint") if j.get("name") == "motor"
        for c in j.findall("command_interface")]
    if motor_cmd != ["effort"]:
        fails.append(f"the motor's command interfaces are {motor_cmd}, expected [effort]")
    for f in fails:
        print("FAIL:", f)
    return 1 if fails else 0


if __name__ == "__main__":
    sys.exit(main())
