#!/usr/bin/python3
"""SciPy peer: the lowest NEV modes of K x = lambda M x by eigsh in
shift-invert mode (SuperLU factorization of K - sigma M, ARPACK).
Usage: scipy_eigsh.py DIR NEV  (DIR holds K.mtx and M.mtx).  Prints JSON."""
import json
import resource
import sys
import time

import numpy as np
import scipy
import scipy.io
import scipy.sparse.linalg as sla


def full(A):
    A = A.tocsc()
    return (A + A.T - scipy.sparse.diags(A.diagonal())).tocsc()


def main():
    d, nev = sys.argv[1], int(sys.argv[2])
    t0 = time.perf_counter()
    K = scipy.io.mmread(d + "/K.mtx")
    M = scipy.io.mmread(d + "/M.mtx")
    # mmread already expands 'symmetric' files to both triangles.
    K, M = K.tocsc(), M.tocsc()
    tread = time.perf_counter() - t0
    # The same automatic shift as flexcms: -1e-9 max K_ii / M_ii.
    kd, md = K.diagonal(), M.diagonal()
    sigma = -1e-9 * np.max(kd[md > 0] / md[md > 0])
    t0 = time.perf_counter()
    w, _ = sla.eigsh(K, k=nev, M=M, sigma=sigma, which="LM")
    tsolve = time.perf_counter() - t0
    f = np.sqrt(np.sort(w)) / (2 * np.pi)
    print(json.dumps({"peer": "scipy eigsh", "scipy": scipy.__version__, "n": K.shape[0],
                      "read_s": tread, "solve_s": tsolve, "f_hz": list(f),
                      "peak_rss_bytes": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024}))


main()
