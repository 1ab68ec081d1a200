#!/usr/bin/env python3
"""A flexible link with links fixed to it, a tool point on it, and URDFs
found through --package (issue 19), on the KR5 of Debian's dart-doc with
its wrist joints made fixed (the wrist and the palm fixed to the forearm):

- `flexcms link ... forearm` makes the wrist and palm a rigid attachment
  of the forearm: their mass on one node at their centre of mass, tied by
  RBE2 to the forearm's surface near the fixed joint; the attachment's mass
  is the URDF's wrist + palm (1e-12) and the deck's total mass (flexcms
  assemble) the forearm's + theirs (1e-12);
- in the limit of a very stiff material (7e12 Pa) the robot with the
  flexible forearm swings under gravity as the rigid robot whose forearm
  <inertial> is the FE forearm's, the wrist and palm merged into it by the
  URDF reader (0.3 s, h = 1e-4): joint angles and the tool point on the
  palm (carried by the attachment node's recovered rows) to 1e-5; the
  aluminium forearm differs by more than 10 times that (the check can
  fail);
- the URDF is written with package:// mesh paths and the study names it
  package://kr5w/kr5-fixed.urdf: `simulate` and `linearize --package`
  find both, and without the package it is refused naming it;
- refused: a moving joint on a link fixed to the flexible link, a
  --package that is not NAME=DIR.

Usage: urdf_fixed_child.py FLEXCMS GMSH URDF WORKDIR
"""
import csv
import json
import os
import re
import shutil
import subprocess
import sys

fails = 0
JOINTS = ["shoulder_yaw", "shoulder_pitch", "elbow_pitch", "elbow_roll"]
POSE = [0.4, -0.6, 0.9, 0.7]


def expect(ok, what):
    global fails
    if not ok:
        fails += 1
        print("FAIL:", what, file=sys.stderr)


def run(args, ok=True):
    p = subprocess.run(args, capture_output=True, text=True)
    if ok and p.returncode != 0:
        print(p.stderr, file=sys.stderr)
        sys.exit(f"failed: {' '.join(args)}")
    return p


def fixed_urdf(text, joints):
    """The URDF with the named joints fixed and package:// mesh paths."""
    for j in joints:
        text = re.sub(r'(name="%s"\s+type=")revolute"' % j, r'\1fixed"', text)
    return text.replace('filename="meshes/', 'filename="package://kr5/meshes/')


def study(path, urdf, flexible=None):
    pose = ", ".join(f"{j}: {q}" for j, q in zip(JOINTS, POSE))
    text = f'dim: 3\nrobot:\n  urdf: "{urdf}"\n  pose: {{{pose}}}\n'
    text += "  tool: {link: palm, offset: [0.05, 0, 0]}\n"
    if flexible:
        text += "  flexible:\n" + "".join(
            f'    {k}: {{file: "{v}", modes: all}}\n' for k, v in flexible.items())
    text += "gravity: [0, 0, -9.81]\nanalysis: {t_end: 0.3, step: 1.0e-4}\n"
    text += "outputs:\n  every: 10\n  channels: [" + ", ".join(
        [f"angle {j}" for j in JOINTS] + ["position forearm.tool"]) + "]\n"
    with open(path, "w") as f:
        f.write(text)
    return path


def history(path):
    with open(path) as f:
        rows = [r for r in csv.reader(line for line in f if not line.startswith("#"))]
    return rows[0], [[float(x) for x in r] for r in rows[1:]]


def main():
    flexcms, gmsh, urdf, work = sys.argv[1:5]
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    kr5 = os.path.dirname(urdf)
    text = open(urdf).read()
    fx = os.path.join(work, "kr5-fixed.urdf")
    with open(fx, "w") as f:
        f.write(fixed_urdf(text, ["wrist_pitch", "wrist_roll"]))
    pk = ["--package", "kr5=" + kr5]
    stiff = os.path.join(work, "stiff")
    j = json.loads(run([flexcms, "link", fx, "forearm", "-o", stiff, "-n", "10", "--size",
                        "0.03", "--gmsh", gmsh, "--material", "E=7e12,nu=0.33,rho=2700",
                        "--json"] + pk).stdout)
    al = os.path.join(work, "al")
    ja = json.loads(run([flexcms, "link", fx, "forearm", "-o", al, "-n", "10", "--mesh",
                         j["mesh"], "--json"] + pk).stdout)
    att = [q for q in j["joints"] if q["bore"] == "pad"]
    mass = {m.group(1): float(m.group(2)) for m in re.finditer(
        r'<link\s+name="(\w+)">\s*<inertial>.*?<mass\s+value="([^"]+)"', text, re.S)}
    m_att = mass["wrist"] + mass["palm"]
    expect(len(att) == 1 and att[0]["joint"] == "wrist_pitch" and att[0]["link"] == "wrist" and
           abs(att[0]["mass"] / m_att - 1) < 1e-12 and att[0]["bore_nodes"] >= 3,
           f"one attachment, wrist + palm {m_att} kg: {att}")
    total = json.loads(run([flexcms, "assemble", j["deck"], "--json"]).stdout)["mass"][0]
    expect(abs(total / (mass["forearm"] + m_att) - 1) < 1e-12,
           f"deck mass {total} against forearm + wrist + palm {mass['forearm'] + m_att}")
    print(f"forearm with wrist and palm fixed: attachment {att[0]['mass']:.6g} kg on node "
          f"{att[0]['node']} ({att[0]['bore_nodes']} pad nodes), deck {total:.6g} kg",
          file=sys.stderr)
    # the rigid reference: the forearm's <inertial> the FE forearm's
    fe = j["fe"]
    m = re.search(r'(<link\s+name="forearm">\s*<inertial>)(.*?)(</inertial>)', text, re.S)
    c, t = fe["centre"], fe["inertia"]
    inertial = (f'<origin xyz="{c[0]!r} {c[1]!r} {c[2]!r}" rpy="0 0 0"/>'
                f'<mass value="{fe["mass"]!r}"/>'
                f'<inertia ixx="{t[0]!r}" iyy="{t[1]!r}" izz="{t[2]!r}" ixy="{t[3]!r}" '
                f'iyz="{t[4]!r}" ixz="{t[5]!r}"/>')
    with open(os.path.join(work, "kr5-rigid.urdf"), "w") as f:
        f.write(fixed_urdf(text[:m.start(2)] + inertial + text[m.end(2):],
                           ["wrist_pitch", "wrist_roll"]))
    pw = pk + ["--package", "kr5w=" + work]

    def simulate(name, yaml):
        out = os.path.join(work, name)
        run([flexcms, "simulate", yaml, "-o", out, "-q"] + pw)
        return history(os.path.join(out, "history.csv"))
    hr, rr = simulate("rigid", study(os.path.join(work, "rigid.yaml"),
                                     "package://kr5w/kr5-rigid.urdf"))
    hs, rs = simulate("stiff-run", study(os.path.join(work, "stiff.yaml"),
                                         "package://kr5w/kr5-fixed.urdf",
                                         {"forearm": j["body"]}))
    ha, ra = simulate("al-run", study(os.path.join(work, "al.yaml"),
                                      "package://kr5w/kr5-fixed.urdf", {"forearm": ja["body"]}))
    expect(hr == hs == ha and len(rr) == len(rs) == len(ra) == 301, "same channels and samples")

    def worst(a, b):
        da = max(abs(x - y) for p, q in zip(a, b) for x, y in zip(p[1:5], q[1:5]))
        dp = max(abs(x - y) for p, q in zip(a, b) for x, y in zip(p[5:8], q[5:8]))
        return da, dp
    move = max(abs(r[k] - rr[0][k]) for r in rr for k in range(1, 5))
    ds, dps = worst(rs, rr)
    da, dpa = worst(ra, rr)
    print(f"  under gravity 0.3 s (the joints move {move:.3g} rad): stiff forearm against the "
          f"rigid robot: angles {ds:.2e} rad, tool {dps:.2e} m; aluminium {da:.2e} rad, "
          f"{dpa:.2e} m", file=sys.stderr)
    expect(move > 0.3, "the robot moves")
    expect(ds < 1e-5 and dps < 1e-5, "the stiff limit equals the rigid robot to 1e-5")
    expect(da > 10 * ds and dpa > 10 * dps, "the aluminium forearm differs more")
    # linearize takes --package too; without it the study's URDF is refused
    lz = os.path.join(work, "stiff.yaml")
    r = run([flexcms, "linearize", lz, "--json"] + pw, ok=False)
    expect(r.returncode == 0 and json.loads(r.stdout)["dofs"] > 0, "linearize --package: " +
           r.stderr)
    for cmd in (["simulate", lz, "-o", os.path.join(work, "nopkg")], ["linearize", lz]):
        r = run([flexcms] + cmd, ok=False)
        expect(r.returncode == 1 and "package 'kr5w' is not known (give --package kr5w=DIR)"
               in r.stderr, f"{cmd[0]} without --package: " + r.stderr)
        r = run([flexcms] + cmd + ["--package", "kr5w"], ok=False)
        expect(r.returncode == 2 and "--package: expected NAME=DIR" in r.stderr,
               f"{cmd[0]} --package kr5w: " + r.stderr)
    # flexcms run --package: the link stage (the URDF and its meshes by
    # package), reduce with the attachment recovered, the study with ${body}
    sy = os.path.join(work, "one.yaml")
    with open(sy, "w") as f:
        f.write(open(os.path.join(work, "stiff.yaml")).read()
                .replace(j["body"], "${body}").replace("t_end: 0.3", "t_end: 0.01"))
    pl = os.path.join(work, "pipeline.yaml")
    with open(pl, "w") as f:
        f.write('model:\n  link: {urdf: "package://kr5w/kr5-fixed.urdf", link: forearm, '
                'size: 0.06}\nreduce: {interface: [JOINTS], recover: ATTACH, modes: 4}\n'
                'simulate: {study: one.yaml}\n')
    po = os.path.join(work, "p.out")
    r = run([flexcms, "run", pl, "-o", po] + pw, ok=False)
    ninja = open(os.path.join(po, "build.ninja")).read() if r.returncode == 0 else ""
    report = open(os.path.join(po, "report.md")).read() if r.returncode == 0 else ""
    cmds = [ln for ln in ninja.splitlines() if " link " in ln or " simulate " in ln]
    expect(r.returncode == 0 and len(cmds) >= 2 and all("kr5w=" in ln for ln in cmds) and
           "## Link from the URDF" in report and "forearm.tool" in report,
           "run --package: the link and simulate stages: " + r.stderr[-2000:])
    r = run([flexcms, "run", pl, "-o", os.path.join(work, "p2.out")] + pk, ok=False)
    expect(r.returncode == 1 and "stage link failed" in r.stderr and
           "package 'kr5w' is not known" in r.stderr, "run without kr5w: " + r.stderr[-1000:])
    # a moving joint on a link fixed to the flexible link
    bad = os.path.join(work, "kr5-wrist.urdf")
    with open(bad, "w") as f:
        f.write(fixed_urdf(text, ["wrist_pitch"]))
    r = run([flexcms, "link", bad, "forearm", "-o", os.path.join(work, "b"), "-n", "4"] + pk,
            ok=False)
    expect(r.returncode == 1 and "kr5-wrist.urdf:" in r.stderr and "joint 'wrist_roll' moves "
           "link 'palm' on link 'wrist', which is fixed to the flexible link 'forearm'" in
           r.stderr, "moving joint on an attachment: " + r.stderr)
    if fails:
        sys.exit(f"urdf_fixed_child: {fails} failure(s)")
    print("urdf_fixed_child: ok", file=sys.stderr)


main()
