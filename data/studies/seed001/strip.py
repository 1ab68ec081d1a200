"""Writes strip.inp: seed 001's aluminium coupler as a plane-stress strip.

The coupler of Tables 1-2 (280 mm, A = 40 mm^2, I = 9 mm^4) as a solid
rectangle: depth h = sqrt(12 I / A) = 1.643 mm in the mechanism's plane
(the bending direction), width b = A / h = 24.34 mm out of it (the plane
elements' thickness).  NX x NY linear quadrilaterals with incompatible modes
(CPS4I), corner nodes counter-clockwise from the lower left, so each
element's eta = +1 side is its upper edge.  NX is odd: an element centre
sits at midspan, where the gauge is.  Node sets END_A, END_B are the end
edges, tied to joint centre nodes by the pipeline (reduce --joint).

Usage: python3 strip.py > strip.inp"""
import math

L, A, I = 0.280, 40e-6, 9e-12
h = math.sqrt(12 * I / A)
b = A / h
NX, NY = 141, 2
print("** Seed 001 (ICIAME 2014, Tables 1-2): the flexible aluminium coupler as a")
print("** plane-stress strip, %d x %d CPS4I, L = 280 mm, depth h = %.4f mm, thickness" % (NX, NY, 1e3 * h))
print("** b = %.4f mm (A = b h = 40 mm^2, I = b h^3 / 12 = 9 mm^4), E = 71 GPa, nu = 0.33," % (1e3 * b))
print("** rho = 2770 kg/m^3, SI units.  Written by strip.py.")
print("*NODE")
nid = lambda i, j: 1 + i + (NX + 1) * j
for j in range(NY + 1):
    for i in range(NX + 1):
        print("%d, %.9f, %.9f, 0.0" % (nid(i, j), L * i / NX, -h / 2 + h * j / NY))
print("*ELEMENT, TYPE=CPS4I, ELSET=STRIP")
e = 0
for j in range(NY):
    for i in range(NX):
        e += 1
        print("%d, %d, %d, %d, %d" % (e, nid(i, j), nid(i + 1, j), nid(i + 1, j + 1), nid(i, j + 1)))
print("*NSET, NSET=END_A")
print(", ".join(str(nid(0, j)) for j in range(NY + 1)))
print("*NSET, NSET=END_B")
print(", ".join(str(nid(NX, j)) for j in range(NY + 1)))
print("*MATERIAL, NAME=AL")
print("*ELASTIC")
print("71.0e9, 0.33")
print("*DENSITY")
print("2770.0")
print("*SOLID SECTION, ELSET=STRIP, MATERIAL=AL")
print("%.9g" % b)
