"""What the documents and the code's comments name exists:

- every repository path (src/..., tools/..., tests/..., docs/..., include/...,
  bench/..., data/...) and every module file name (fx_*.c, dyn_*.h, cmd_*.c,
  ...) named in docs/*.md, README.md, bench/README.md, data/README.md or in
  a comment of src/, include/ or tools/ is a file or folder of the tree;
- every function or test named in backticks in those documents (`fx_...`,
  `fe_...`, `red_...`, `dyn_...`, `eig_...`, `par_...`, `cli_...`,
  `run_...`) is an identifier of the sources or a test of meson.build;
- every option a document gives to `flexcms CMD` is one CMD --help lists;
- src/dyn/dyn_impl.h's list of the files of src/dyn names each of them,
  and docs/architecture.md every file of src/ and tools/ (the commands'
  cmd_*.c by that pattern);
- nothing under docs/, src/, include/, tools/ or bench/ points at a
  DESIGN.md: the design notes are outside the repository (the theory the
  code needs is docs/theory.md).

The checks are run on planted mistakes first, so that they can fail.

Usage: docs_refs.py FLEXCMS REPO_ROOT"""
import os
import re
import subprocess
import sys

fx, root = os.path.abspath(sys.argv[1]), sys.argv[2]
fails = []

tree = set()
for d, dirs, names in os.walk(root):
    dirs[:] = [x for x in dirs if x != ".git" and not x.startswith("build")]
    for n in names:
        tree.add(os.path.relpath(os.path.join(d, n), root))
folders = {os.path.dirname(f) for f in tree}
folders |= {p for f in folders for p in [f[:i] for i, c in enumerate(f) if c == "/"]}
bases = {os.path.basename(f) for f in tree}


def read(rel):
    with open(os.path.join(root, rel), encoding="utf-8", errors="replace") as f:
        return f.read()


TOP = ("src/", "tools/", "tests/", "docs/", "include/", "bench/", "data/")
PATH = re.compile(r"(?<![\w${}=.<>*-])((?:[\w.-]+/)*[\w-]+\.(?:c|h|md|py|sh|geo|inp|yaml))\b")
MODULE = re.compile(r"^(fx|fe|red|dyn|eig|par|cmd|run|cli|test|frf)_\w+\.[ch]$")
PLACEHOLDER = re.compile(r"(?<![A-Za-z])[A-Z]{3,}(?![a-z])")      # tools/cmd_NAME.c, DIR/...


def missing_paths(where, text):
    out = []
    for m in PATH.finditer(text):
        ref = m.group(1)
        if PLACEHOLDER.search(ref):
            continue
        if ref.startswith("../"):
            ref = os.path.normpath(os.path.join(os.path.dirname(where), ref))
        if ref.startswith(TOP):
            if ref not in tree and ref.rstrip("/") not in folders:
                out.append(f"{where}: names {ref}, which does not exist")
        elif "/" not in ref and MODULE.match(ref) and ref not in bases:
            out.append(f"{where}: names {ref}, which does not exist")
    return out


def comments(text):
    return "\n".join(re.findall(r"/\*.*?\*/|//[^\n]*", text, re.S))


docs = sorted(f for f in tree if f.endswith(".md") and
              (f.startswith("docs/") or f in ("README.md", "bench/README.md", "data/README.md")))
code = sorted(f for f in tree if f.startswith(("src/", "include/", "tools/")) and
              f.endswith((".c", ".h")))

# the path check can fail
planted = missing_paths("x.c", "see src/dyn/dyn_nowhere.c and dyn_body.c, not tools/cmd_NAME.c")
if len(planted) != 2:
    fails.append(f"the path check found {planted} in a text naming two missing files")
for f in docs:
    fails += missing_paths(f, read(f))
for f in code:
    fails += missing_paths(f, comments(read(f)))

# functions and tests named in the documents
idents = set()
for f in tree:
    if f.endswith((".c", ".h", ".py", ".sh", "meson.build")):
        idents.update(re.findall(r"\b[a-z][a-z0-9_]*\b", read(f)))
FUNC = re.compile(r"`((?:fx|fe|red|dyn|eig|par|cli|run)_[a-z0-9_]+)(?:\(\))?`")
if FUNC.findall("`fx_no_such_function()`") != ["fx_no_such_function"]:
    fails.append("the function check does not see a function in backticks")
nfunc = 0
for f in docs:
    for fn in sorted(set(FUNC.findall(read(f)))):
        nfunc += 1
        if fn not in idents:
            fails.append(f"{f}: names {fn}, which no source file or test defines")

# options given to flexcms CMD in the documents
top = subprocess.run([fx, "--help"], capture_output=True, text=True).stdout
commands = re.findall(r"^  ([a-z][a-z-]*)  ", top, re.M)
helps = {}
for c in commands:
    r = subprocess.run([fx, c, "--help"], capture_output=True, text=True)
    helps[c] = set(re.findall(r"--[a-z][a-z0-9-]*", r.stdout))
CALL = re.compile(r"flexcms (%s)\b((?:(?!flexcms )[^`\n|;])*)" % "|".join(commands))
nopt = 0
for f in docs:
    for ln, line in enumerate(read(f).splitlines(), 1):
        for m in CALL.finditer(line):
            for opt in re.findall(r"(?<![\w-])--[a-z][a-z0-9-]*", m.group(2)):
                nopt += 1
                if opt not in helps[m.group(1)]:
                    fails.append(f"{f}:{ln}: flexcms {m.group(1)} {opt}: not in its --help")
if "--no-such" in helps.get("reduce", {"--no-such"}):
    fails.append("reduce --help lists --no-such")

# dyn_impl.h's list of the files of src/dyn
head = read("src/dyn/dyn_impl.h").split("#ifndef", 1)[0]
listed = set(re.findall(r"\b(dyn_\w+\.c)\b", head))
for f in sorted(tree):
    if f.startswith("src/dyn/") and f.endswith(".c") and os.path.basename(f) not in listed:
        fails.append(f"src/dyn/dyn_impl.h's file list does not name {os.path.basename(f)}")

# docs/architecture.md names every file of src/ and tools/
arch = read("docs/architecture.md")
for f in sorted(tree):
    b = os.path.basename(f)
    if (f.startswith("src/") or f.startswith("tools/")) and b.endswith((".c", ".h")):
        if b not in arch and not (b.startswith("cmd_") and "cmd_*.c" in arch):
            fails.append(f"docs/architecture.md does not name {f}")

# no pointer to the design notes outside the repository
for f in sorted(tree):
    if f.startswith(("docs/", "src/", "include/", "tools/", "bench/")) or f == "README.md":
        if f.endswith((".c", ".h", ".md", ".py", ".sh")) and "DESIGN.md" in read(f):
            fails.append(f"{f} points at DESIGN.md, which is not in the repository")

for f in fails:
    print("FAIL:", f)
print(f"docs_refs: {len(docs)} documents, {len(code)} source files, {nfunc} functions, "
      f"{nopt} options, {len(fails)} failed")
sys.exit(1 if fails else 0)
