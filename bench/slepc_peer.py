#!/usr/bin/python3
"""SLEPc through python3-slepc4py on the K, M that `flexcms assemble --mtx`
wrote: Krylov-Schur, shift-and-invert about a small negative target, KSP
preonly, PC Cholesky by CHOLMOD or MUMPS: the strongest peer measured when
the project began (issue 21: SLEPc 3.18 with CHOLMOD 10.7 s, with MUMPS
16.0 s on the 200k-DOF clamped S4 box, 20 modes).  Times the solve alone (set-up, factorization and
iterations: EPSSetUp + EPSSolve), one thread, one process.

Usage: slepc_peer.py MTX_DIR NEV cholmod|mumps
Prints one JSON object: solver, setup_s, solve_s, frequencies_hz."""
import json
import math
import os
import sys
import time

# Debian's PETSc and SLEPc are not found without these (the alternatives are
# not set by the packages).
os.environ.setdefault("PETSC_DIR", "/usr/lib/petscdir/petsc3.18/x86_64-linux-gnu-real")
os.environ.setdefault("SLEPC_DIR", "/usr/lib/slepcdir/slepc3.18/x86_64-linux-gnu-real")
import numpy as np  # noqa: E402
import scipy.io  # noqa: E402
import scipy.sparse as sp  # noqa: E402
import slepc4py  # noqa: E402

slepc4py.init([sys.argv[0]])
from petsc4py import PETSc  # noqa: E402
from slepc4py import SLEPc  # noqa: E402


def petsc_mat(A):
    A = sp.csr_matrix(A)
    A.sort_indices()
    return PETSc.Mat().createAIJ(size=A.shape, csr=(A.indptr.astype(PETSc.IntType),
                                                   A.indices.astype(PETSc.IntType), A.data))


def full(path):
    A = scipy.io.mmread(path).tocsr()
    # a symmetric file may come upper-stored only: mirror it
    if (sp.triu(A, 1) != 0).nnz and not (sp.tril(A, -1) != 0).nnz:
        A = A + sp.triu(A, 1).T
    return A


def main():
    if len(sys.argv) != 4 or sys.argv[3] not in ("cholmod", "mumps"):
        sys.exit(__doc__)
    d, nev, solver = sys.argv[1], int(sys.argv[2]), sys.argv[3]
    K, M = full(os.path.join(d, "K.mtx")), full(os.path.join(d, "M.mtx"))
    scale = np.max(K.diagonal() / np.where(M.diagonal() > 0, M.diagonal(), np.inf))
    Kp, Mp = petsc_mat(K), petsc_mat(M)
    Kp.setOption(PETSc.Mat.Option.SYMMETRIC, True)
    Mp.setOption(PETSc.Mat.Option.SYMMETRIC, True)
    eps = SLEPc.EPS().create()
    eps.setOperators(Kp, Mp)
    eps.setProblemType(SLEPc.EPS.ProblemType.GHEP)
    eps.setType(SLEPc.EPS.Type.KRYLOVSCHUR)
    eps.setDimensions(nev)
    eps.setTolerances(1e-11, 1000)
    eps.setTarget(-1e-9 * scale)
    eps.setWhichEigenpairs(SLEPc.EPS.Which.TARGET_MAGNITUDE)
    st = eps.getST()
    st.setType(SLEPc.ST.Type.SINVERT)
    ksp = st.getKSP()
    ksp.setType(PETSc.KSP.Type.PREONLY)
    pc = ksp.getPC()
    pc.setType(PETSc.PC.Type.CHOLESKY)
    pc.setFactorSolverType(solver)
    t0 = time.perf_counter()
    eps.setUp()
    t1 = time.perf_counter()
    eps.solve()
    t2 = time.perf_counter()
    lam = sorted(eps.getEigenvalue(k).real for k in range(min(nev, eps.getConverged())))
    print(json.dumps({"solver": "SLEPc Krylov-Schur sinvert, %s Cholesky" % solver,
                      "dofs": K.shape[0], "setup_s": t1 - t0, "solve_s": t2 - t0,
                      "frequencies_hz": [math.copysign(math.sqrt(abs(x)), x) / (2 * math.pi)
                                         for x in lam]}))


main()
