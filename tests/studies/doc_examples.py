"""Runs every shell example of README.md and docs/*.md, so the docs cannot
rot: in fenced blocks marked sh, shell, console or bash, each line starting
with `flexcms` or `gmsh` (or `$ flexcms`, `$ gmsh`; continued by a trailing
backslash) is a
command.  Commands of one file run in order in one scratch folder holding a
link to data/, with the flexcms under test first on PATH; any non-zero exit
fails the test.

Usage: doc_examples.py FLEXCMS REPO_ROOT OUTDIR"""
import glob
import os
import re
import shutil
import subprocess
import sys

fx, root, out = sys.argv[1:4]
fence = re.compile(r"^\s*```\s*(\w*)")


def commands(path):
    cmds, lang, cont = [], None, None
    for line in open(path, encoding="utf-8"):
        m = fence.match(line)
        if m:
            lang = None if lang is not None else m.group(1)
            continue
        if lang not in ("sh", "shell", "console", "bash"):
            continue
        text = line.rstrip("\n")
        if cont is not None:
            cont += " " + text.strip()
        else:
            s = text.strip()
            if s.startswith("$ "):
                s = s[2:]
            if not s.startswith(("flexcms ", "gmsh ")):
                continue
            cont = s
        if cont.endswith("\\"):
            cont = cont[:-1].rstrip()
            continue
        cmds.append(cont)
        cont = None
    return cmds


env = dict(os.environ)
env["PATH"] = os.path.dirname(os.path.abspath(fx)) + os.pathsep + env.get("PATH", "")
env["OPENBLAS_NUM_THREADS"] = "1"
docs = [os.path.join(root, "README.md")] + sorted(glob.glob(os.path.join(root, "docs", "*.md")))
fails = total = 0
for doc in docs:
    cmds = commands(doc)
    if not cmds:
        continue
    name = os.path.relpath(doc, root)
    work = os.path.join(out, name.replace("/", "_"))
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    os.symlink(os.path.join(root, "data"), os.path.join(work, "data"))
    for c in cmds:
        total += 1
        r = subprocess.run(c, shell=True, cwd=work, env=env, capture_output=True, text=True)
        ok = r.returncode == 0
        print("%s %s: %s" % ("ok  " if ok else "FAIL", name, c))
        if not ok:
            fails += 1
            print("  exit %d\n  %s" % (r.returncode, (r.stderr or r.stdout).strip()[-2000:]))
print("doc_examples: %d commands, %d failed" % (total, fails))
sys.exit(fails != 0 or total == 0)
