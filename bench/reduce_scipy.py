"""The SciPy peer of flexcms reduce: Craig-Bampton on the same K and M
(Matrix Market, as 'flexcms assemble --mtx' writes them) with SciPy's own
tools: SuperLU of K_ii (SciPy has no sparse Cholesky), constraint modes by
one multi-column solve with that factor, ARPACK shift-invert (sigma = 0)
reusing the factor, and the block formulas.  Prints JSON timings.
Usage: reduce_scipy.py DIR NODE_A NODE_B NMODES
"""
import json
import sys
import time

import numpy as np
import scipy.io
import scipy.sparse as sp
import scipy.sparse.linalg as sla

d, na, nb_node, m = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4])
t = {}
t0 = time.perf_counter()
K = sp.csc_matrix(scipy.io.mmread(f"{d}/K.mtx"))
M = sp.csc_matrix(scipy.io.mmread(f"{d}/M.mtx"))
dofs = np.loadtxt(f"{d}/dofs.txt", comments=("#", "%"), dtype=np.int64)
t["read"] = time.perf_counter() - t0
n = K.shape[0]
isb = (dofs[:, 0] == na) | (dofs[:, 0] == nb_node)
b, i = np.flatnonzero(isb), np.flatnonzero(~isb)
t0 = time.perf_counter()
Kii, Kib, Kbb = K[i][:, i].tocsc(), K[i][:, b].toarray(), K[b][:, b].toarray()
Mii, Mib, Mbb = M[i][:, i].tocsc(), M[i][:, b].toarray(), M[b][:, b].toarray()
t["partition"] = time.perf_counter() - t0
t0 = time.perf_counter()
lu = sla.splu(Kii)
t["factorization"] = time.perf_counter() - t0
t0 = time.perf_counter()
Psi = -lu.solve(Kib)
t["constraint modes"] = time.perf_counter() - t0
t0 = time.perf_counter()
OPinv = sla.LinearOperator(Kii.shape, matvec=lu.solve, dtype=float)
w, Phi = sla.eigsh(Kii, k=m, M=Mii, sigma=0, which="LM", OPinv=OPinv)
order = np.argsort(w)
w, Phi = w[order], Phi[:, order]
t["eigensolve"] = time.perf_counter() - t0
t0 = time.perf_counter()
Kcb_bb = Kbb + Kib.T @ Psi
W = Mii @ Psi
Mbb_hat = Mbb + Mib.T @ Psi + Psi.T @ Mib + Psi.T @ W
Mbe = Mib.T @ Phi + W.T @ Phi
t["projection"] = time.perf_counter() - t0
t["total"] = sum(v for k, v in t.items() if k != "read")
print(json.dumps({"n": n, "nb": int(b.size), "nm": m, "timings_s": t,
                  "freq_hz": list(np.sqrt(w) / (2 * np.pi)),
                  "kbb_norm": float(np.linalg.norm(Kcb_bb))}))
