#!/usr/bin/env python3
"""flexcms link on the KUKA KR5's bicep (Debian dart-doc), against
references that go through no element of flexcms:

- the FE mass, centre and inertia tensor (the body file's, density scaled
  to the URDF mass) against the STL's enclosed solid by the divergence
  theorem over its triangles, computed here (signed tetrahedra from the
  origin): the tet10 mesh's surface is the STL's triangles, so only
  round-off remains;
- the reduced body's free-free frequencies (scipy's eigh of K_cb, M_cb)
  against `flexcms modes` of the written deck (the same mesh, ties and
  density): Rayleigh-Ritz upper bounds, within 1.5 % for the first three
  elastic modes with 10 fixed-interface modes;
- bad inputs refused with the file and what is wrong: the shoulder's open
  STL, a missing mesh file, the ground link, a --mesh that is not there,
  an unknown --bore joint.

Usage: urdf_link.py FLEXCMS GMSH URDF WORKDIR
"""
import json
import os
import shutil
import struct
import subprocess
import sys

import h5py
import numpy as np
import scipy.linalg

fails = 0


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


def stl_props(path):
    """Volume, centre and tensor (about the centre) of the closed STL."""
    d = open(path, "rb").read()
    n = struct.unpack("<I", d[80:84])[0]
    rec = np.dtype([("n", "<3f4"), ("v", "<9f4"), ("a", "<u2")])
    T = np.frombuffer(d[84:84 + 50 * n], dtype=rec)["v"].reshape(-1, 3, 3).astype(float)
    a, b, c = T[:, 0], T[:, 1], T[:, 2]
    v = np.einsum("ij,ij->i", a, np.cross(b, c)) / 6.0     # signed tetrahedra from 0
    V = v.sum()
    s = a + b + c                                          # 4 x their centroids
    cen = (v[:, None] * s).sum(0) / 4.0 / V
    # second moments of each tetrahedron (0, a, b, c): v/20 (sum vk vk' + s s')
    S = np.zeros((3, 3))
    for k in range(len(v)):
        S += v[k] / 20.0 * (np.outer(a[k], a[k]) + np.outer(b[k], b[k]) +
                            np.outer(c[k], c[k]) + np.outer(s[k], s[k]))
    S -= V * np.outer(cen, cen)
    I = np.trace(S) * np.eye(3) - S                        # tensor, Ixy = -int x y
    return V, cen, I


def main():
    flexcms, gmsh, urdf, work = sys.argv[1:5]
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    meshes = os.path.join(os.path.dirname(urdf), "meshes")
    out = os.path.join(work, "bicep")
    p = run([flexcms, "link", urdf, "bicep", "-o", out, "-n", "10", "--size", "0.03",
             "--gmsh", gmsh, "--json"])
    j = json.loads(p.stdout)
    expect("density is scaled by 0.371" in p.stderr, "the >20% density warning: " + p.stderr)
    V, cen, I = stl_props(os.path.join(meshes, "bicep.STL"))
    rho = j["material"]["rho"]
    m_urdf = j["urdf_inertial"]["mass"]
    expect(abs(j["fe"]["mass"] / m_urdf - 1) < 1e-12, f"FE mass {j['fe']['mass']} != URDF")
    expect(abs(rho * V / m_urdf - 1) < 1e-12, f"rho V {rho * V} against URDF mass {m_urdf}")
    expect(abs(j["material"]["density_factor"] - m_urdf / (2700 * V)) < 1e-12 *
           j["material"]["density_factor"], "density factor")
    dc = np.abs(np.array(j["fe"]["centre"]) - cen).max()
    t = j["fe"]["inertia"]
    Ife = np.array([[t[0], t[3], t[5]], [t[3], t[1], t[4]], [t[5], t[4], t[2]]])
    di = np.abs(Ife - rho * I).max() / (rho * I[0, 0])
    print(f"bicep: V {V:.10g} m^3, rho {rho:.8g}, factor {j['material']['density_factor']:.6g};"
          f" centre {dc:.2e} m, tensor {di:.2e} of Ixx from the STL's", file=sys.stderr)
    expect(dc < 1e-12, f"centre off the STL's by {dc}")
    expect(di < 1e-10, f"tensor off the STL's by {di} of Ixx")
    # the URDF's own inertial: the centre and diagonal near (the URDF is the
    # CAD solid, the STL its tessellation)
    du = np.abs(np.array(j["urdf_inertial"]["centre"]) - cen).max()
    print(f"  URDF centre {du:.2e} m from the STL's; URDF products of inertia "
          f"{j['urdf_inertial']['inertia'][3:]} against the STL's {list(rho * np.array([I[0, 1], I[1, 2], I[2, 0]]))}",
          file=sys.stderr)
    expect(du < 1e-4, "URDF centre near the STL's")
    expect(len(j["joints"]) == 2 and all(q["bore_nodes"] >= 20 for q in j["joints"]),
           "two bores found")
    # free-free: the reduced body against flexcms modes of the same deck
    pm = run([flexcms, "modes", j["deck"], "-n", "10", "--json"])
    full = np.array(json.loads(pm.stdout)["frequencies_hz"])[6:9]
    with h5py.File(j["body"], "r") as f:
        w = scipy.linalg.eigh(f["K"][()], f["M"][()], eigvals_only=True)
    red = np.sqrt(np.abs(w)) / (2 * np.pi)
    expect(np.all(red[:6] < 1.0), f"six rigid-body modes: {red[:6]}")
    red = red[6:9]
    err = red / full - 1
    print(f"  free-free elastic Hz: full {full}, reduced {red}, {err}", file=sys.stderr)
    expect(np.all(err > -1e-9), "reduced frequencies are upper bounds")
    expect(np.all(err < 0.015), "reduced within 1.5 % of the full")
    # RBE3 ties on the same mesh: the bores deform freely (the joint node
    # follows their least-squares rigid fit), so the free link is softer
    # than with RBE2's rigid bores, its mass the same
    p3 = run([flexcms, "link", urdf, "bicep", "-o", out, "--name", "rbe3", "--mesh", j["mesh"],
              "--tie", "rbe3", "-n", "10", "--json"])
    j3 = json.loads(p3.stdout)
    expect(j3["tie"] == "rbe3" and "*DISTRIBUTING COUPLING" in open(j3["deck"]).read(),
           "the RBE3 deck")
    expect(abs(j3["fe"]["mass"] / j["fe"]["mass"] - 1) < 1e-12, "RBE3: the same FE mass")
    full3 = np.array(json.loads(run([flexcms, "modes", j3["deck"], "-n", "10", "--json"])
                                .stdout)["frequencies_hz"])[6:9]
    with h5py.File(j3["body"], "r") as f:
        w3 = scipy.linalg.eigh(f["K"][()], f["M"][()], eigvals_only=True)
    red3 = (np.sqrt(np.abs(w3)) / (2 * np.pi))[6:9]
    print(f"  RBE3: free-free elastic Hz full {full3} (RBE2 {full}), reduced {red3}",
          file=sys.stderr)
    expect(np.all(full3 < full), "RBE3 free link softer than RBE2's")
    expect(np.all(red3 / full3 - 1 > -1e-9) and np.all(red3 / full3 - 1 < 0.015),
           "RBE3: reduced within 1.5 % above the full")
    # -q: nothing but errors (the phase lines forced on with FX_PROGRESS_MIN=0)
    env = dict(os.environ, FX_PROGRESS_MIN="0")
    dq = ["link", urdf, "bicep", "-o", out, "--name", "quiet", "--mesh", j["mesh"],
          "--deck-only"]
    loud = subprocess.run([flexcms] + dq, capture_output=True, text=True, env=env)
    quiet = subprocess.run([flexcms] + dq + ["-q"], capture_output=True, text=True, env=env)
    expect(loud.returncode == 0 and "flexcms: fe element matrices:" in loud.stderr,
           "without -q the phase lines: " + loud.stderr)
    expect(quiet.returncode == 0 and quiet.stdout == "" and quiet.stderr == "",
           "link -q prints nothing: " + quiet.stdout + quiet.stderr)
    # bad inputs
    r = run([flexcms, "link", urdf, "shoulder", "-o", os.path.join(work, "sh"), "-n", "4",
             "--gmsh", gmsh], ok=False)
    expect(r.returncode == 1 and "shoulder.STL" in r.stderr and "not a closed surface" in
           r.stderr, "open STL refused: " + r.stderr)
    r = run([flexcms, "link", urdf, "world", "-o", os.path.join(work, "w"), "-n", "4"], ok=False)
    expect(r.returncode == 1 and "'world' is the ground" in r.stderr, "ground link: " + r.stderr)
    r = run([flexcms, "link", urdf, "bicep", "-o", os.path.join(work, "m"), "-n", "4", "--mesh",
             os.path.join(work, "nosuch.msh")], ok=False)
    expect(r.returncode == 1 and "nosuch.msh" in r.stderr, "missing --mesh: " + r.stderr)
    r = run([flexcms, "link", urdf, "bicep", "-o", os.path.join(work, "m"), "-n", "4", "--bore",
             "nosuch=0.1:0.1"], ok=False)
    expect(r.returncode == 1 and "no joint 'nosuch'" in r.stderr, "unknown --bore: " + r.stderr)
    bad = os.path.join(work, "missing.urdf")
    with open(urdf) as f:
        text = f.read()
    with open(bad, "w") as f:
        f.write(text.replace("meshes/bicep.STL", os.path.join(meshes, "nosuch.STL")))
    r = run([flexcms, "link", bad, "bicep", "-o", os.path.join(work, "x"), "-n", "4"], ok=False)
    expect(r.returncode == 1 and "nosuch.STL" in r.stderr and "cannot open" in r.stderr,
           "missing STL: " + r.stderr)
    r = run([flexcms, "link", urdf, "bicep", "-o", out, "--deck-only", "-n", "4"], ok=False)
    expect(r.returncode == 2 and "--deck-only makes no body" in r.stderr, "--deck-only -n")
    r = run([flexcms, "link", urdf, "bicep", "-o", out, "-n", "4", "--tie", "rbe9"], ok=False)
    expect(r.returncode == 2 and "--tie: expected rbe2 or rbe3" in r.stderr, "--tie rbe9")
    r = run([flexcms, "link", urdf, "bicep", "-o", out, "-n", "4", "--name", "../x"], ok=False)
    expect(r.returncode == 1 and "cannot name the link's files" in r.stderr and
           not os.path.exists(os.path.join(work, "x.inp")), "--name ../x: " + r.stderr)
    # the pipeline's link model: both keys needed, one model only
    for model, msg in (("link: {urdf: r.urdf}", "needs urdf: (the robot) and link:"),
                       ("{mesh: m.inp, link: {urdf: r.urdf, link: b}}", "exactly one of")):
        pl = os.path.join(work, "p.yaml")
        with open(pl, "w") as f:
            f.write(f"model: {model}\nreduce: {{interface: [JOINTS], modes: 2}}\n"
                    if model.startswith("{") else f"model:\n  {model}\n")
        r = run([flexcms, "run", pl, "-o", os.path.join(work, "p.out")], ok=False)
        expect(r.returncode == 1 and msg in r.stderr and "p.yaml:" in r.stderr,
               f"pipeline model {model}: " + r.stderr)
    if fails:
        sys.exit(f"urdf_link: {fails} failure(s)")
    print("urdf_link: ok", file=sys.stderr)


main()
