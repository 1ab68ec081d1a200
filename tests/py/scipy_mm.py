"""Matrix Market interoperability with SciPy (Debian's python3-scipy).

Files SciPy writes load in flexcms, and files flexcms writes load in SciPy,
with bit-identical values.  Usage: scipy_mm.py MM_COPY WORKDIR
"""
import os
import subprocess
import sys

import numpy as np
import scipy.io
import scipy.sparse as sp

mm_copy, work = sys.argv[1], sys.argv[2]
os.makedirs(work, exist_ok=True)
rng = np.random.default_rng(20261214)
fails = 0


def check(name, A):
    global fails
    src = os.path.join(work, name + "_scipy.mtx")
    out = os.path.join(work, name + "_flexcms.mtx")
    scipy.io.mmwrite(src, A, precision=17)
    subprocess.run([mm_copy, src, out], check=True)
    B = scipy.io.mmread(out)
    D = (sp.csr_matrix(A) != sp.csr_matrix(B)).nnz
    if A.shape != B.shape or D:
        print(f"{name}: {D} entries differ after the flexcms round trip")
        fails += 1
    else:
        print(f"{name}: {A.shape[0]}x{A.shape[1]}, {sp.csr_matrix(A).nnz} entries identical")


# Symmetric, with values that need all 17 digits; and a rectangular general one.
R = sp.random(60, 60, density=0.1, random_state=1, format="coo")
R.data = rng.standard_normal(R.nnz) * 10.0 ** rng.integers(-200, 200, R.nnz)
S = (R + R.T + sp.identity(60) / 3.0).tocoo()
check("symmetric", S)
G = sp.random(25, 40, density=0.2, random_state=2, format="coo")
G.data = rng.standard_normal(G.nnz) / 7.0
check("general", G)
print(f"{2 - fails} passed, {fails} failed")
sys.exit(1 if fails else 0)
