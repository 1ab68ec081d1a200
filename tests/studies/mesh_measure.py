"""Measure of a gmsh mesh (area of a quad4/quad8 shell or plane mesh, volume
of a tet10 mesh) by Gauss quadrature of the isoparametric map, and the nodes
of each physical group; read with meshio, independently of flexcms.

Usage: mesh_measure.py MESH.msh  -> prints one JSON object."""
import collections
import json
import sys

import meshio
import numpy as np


def quad_dn(n, xi, eta):
    """Derivatives of the quad4 / quad8 (serendipity) shape functions."""
    c = [(-1, -1), (1, -1), (1, 1), (-1, 1)]
    dx, de = np.zeros(n), np.zeros(n)
    for k, (a, b) in enumerate(c):
        if n == 4:
            dx[k], de[k] = a * (1 + b * eta) / 4, b * (1 + a * xi) / 4
        else:
            dx[k] = a * (1 + b * eta) * (2 * a * xi + b * eta) / 4
            de[k] = b * (1 + a * xi) * (a * xi + 2 * b * eta) / 4
    if n == 8:   # mid-side nodes of edges 01, 12, 23, 30
        dx[4], de[4] = -xi * (1 - eta), -(1 - xi * xi) / 2
        dx[5], de[5] = (1 - eta * eta) / 2, -eta * (1 + xi)
        dx[6], de[6] = -xi * (1 + eta), (1 - xi * xi) / 2
        dx[7], de[7] = -(1 - eta * eta) / 2, -eta * (1 - xi)
    return dx, de


def area(points, quads):
    g = [-np.sqrt(0.6), 0.0, np.sqrt(0.6)]
    w = [5 / 9, 8 / 9, 5 / 9]
    total = 0.0
    for e in quads:
        x = points[e]
        for i in range(3):
            for j in range(3):
                dx, de = quad_dn(len(e), g[i], g[j])
                total += w[i] * w[j] * np.linalg.norm(np.cross(dx @ x, de @ x))
    return total


# tet10 in meshio (VTK) order: corners, then edges 01 12 02 03 13 23
TET_EDGES = [(0, 1), (1, 2), (0, 2), (0, 3), (1, 3), (2, 3)]


def tet10_dn(l):
    """d N / d (l1, l2, l3) with l0 = 1 - l1 - l2 - l3."""
    dl = np.array([[-1, -1, -1], [1, 0, 0], [0, 1, 0], [0, 0, 1]], float)
    d = np.zeros((10, 3))
    for i in range(4):
        d[i] = (4 * l[i] - 1) * dl[i]
    for k, (i, j) in enumerate(TET_EDGES):
        d[4 + k] = 4 * (l[i] * dl[j] + l[j] * dl[i])
    return d


def volume(points, tets):
    # degree-3 rule (Keast 5-point): exact for the cubic Jacobian of tet10
    pts = [([0.25] * 4, -4 / 5)]
    for k in range(4):
        l = [1 / 6] * 4
        l[k] = 0.5
        pts.append((l, 9 / 20))
    total, jmin = 0.0, np.inf
    for e in tets:
        x = points[e]
        for l, w in pts:
            j = np.linalg.det((tet10_dn(l).T @ x))
            jmin = min(jmin, j)
            total += w / 6 * j
    return total, jmin


def main():
    m = meshio.read(sys.argv[1])
    counts = collections.Counter()
    for c in m.cells:
        counts[c.type] += len(c.data)
    out = {"cells": dict(counts), "nodes": len(m.points)}
    quads = [c.data for c in m.cells if c.type in ("quad", "quad8")]
    tets = [c.data for c in m.cells if c.type == "tetra10"]
    if tets:
        out["volume"], out["min_jacobian"] = volume(m.points, np.vstack(tets))
    elif quads:
        out["area"] = area(m.points, np.vstack(quads))
    groups = {}
    for name, (tag, dim) in m.field_data.items():
        nodes = set()
        for c, phys in zip(m.cells, m.cell_data["gmsh:physical"]):
            sel = c.data[phys == tag]
            if len(sel) and c.dim == dim:
                nodes.update(sel.ravel().tolist())
        groups[name] = len(nodes)
    out["group_nodes"] = groups
    json.dump(out, sys.stdout)
    print()


main()
