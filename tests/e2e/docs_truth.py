"""The documents and help texts tell the truth about the tree and the tool:

- every docs/*.md is linked from docs/README.md;
- the statements issue 16 found untrue are not back in any document;
- every file under data/ is named in data/README.md;
- README.md's hand-build apt-get list is tools/quickstart.sh's package list;
- every option each command's --help lists (every --long and -x in its
  option lines) is accepted by that command: getopt never says
  "unrecognized option" or "invalid option" for it;
- the top-level help's line for assemble names the mesh formats it reads,
  and simulate --help says it integrates spatial mechanisms too.

Usage: docs_truth.py FLEXCMS REPO_ROOT"""
import os
import re
import subprocess
import sys

fx, root = os.path.abspath(sys.argv[1]), sys.argv[2]
fails = []


def read(*path):
    with open(os.path.join(root, *path), encoding="utf-8") as f:
        return f.read()


# docs/README.md links every document.
index = read("docs", "README.md")
linked = set(re.findall(r"\]\(([\w.-]+\.md)(?:#[\w-]*)?\)", index))
for name in sorted(os.listdir(os.path.join(root, "docs"))):
    if name.endswith(".md") and name != "README.md" and name not in linked:
        fails.append(f"docs/{name} is not linked from docs/README.md")

# Statements issue 16 found untrue stay gone from the documents: spatial
# studies refused, matrices-only field mass "the current reducer", a plan
# that the tree does not hold.
stale = [r"dim = 3 is refused", r"refused today", r"the current reducer", r"\bthe plan\b"]
docs = [os.path.join("docs", n) for n in os.listdir(os.path.join(root, "docs")) if n.endswith(".md")]
for doc in docs + ["README.md", os.path.join("data", "README.md")]:
    text = read(doc)
    for pat in stale:
        for mo in re.finditer(pat, text):
            line = text.count("\n", 0, mo.start()) + 1
            fails.append(f"{doc}:{line}: says '{mo.group(0)}', which is not true")

# data/README.md names every bundled file (by its path under data/ or, in a
# row that names a sibling by path, by its bare name).
data_readme = read("data", "README.md")
for d, _, files in os.walk(os.path.join(root, "data")):
    for f in files:
        rel = os.path.relpath(os.path.join(d, f), os.path.join(root, "data"))
        if rel == "README.md":
            continue
        if f"`{rel}`" not in data_readme and f"`{f}`" not in data_readme:
            fails.append(f"data/{rel} is not in data/README.md")

# README's hand-build list is quickstart's.
qs = re.search(r'packages="([^"]*)"', read("tools", "quickstart.sh")).group(1).split()
m = re.search(r"```sh\napt-get install (.*?)\nmeson setup", read("README.md"), re.S)
readme_pkgs = []
for line in (m.group(1) if m else "").splitlines():
    readme_pkgs += line.split("#")[0].replace("\\", " ").split()
if set(readme_pkgs) != set(qs):
    fails.append("README's apt-get list differs from tools/quickstart.sh's: only in README "
                 f"{sorted(set(readme_pkgs) - set(qs))}, only in quickstart "
                 f"{sorted(set(qs) - set(readme_pkgs))}")


def run(*args):
    return subprocess.run([fx] + list(args), capture_output=True, text=True, timeout=60,
                          stdin=subprocess.DEVNULL)


top = run("--help").stdout
commands = re.findall(r"^  ([a-z][a-z-]*)  ", top, re.M)
if len(commands) < 10:
    fails.append(f"top-level help lists {len(commands)} commands: {commands}")
assemble_line = next((l for l in top.splitlines() if l.startswith("  assemble ")), "")
for ext in (".inp", ".msh", ".unv"):
    if ext not in assemble_line:
        fails.append(f"top-level help: assemble does not name {ext}: {assemble_line!r}")
if "spatial" not in run("simulate", "--help").stdout:
    fails.append("simulate --help does not say it takes spatial mechanisms")

nopts = 0
for cmd in commands:
    text = run(cmd, "--help").stdout
    body = text.split("\nOptions:", 1)[-1]
    opts = set()
    for line in body.splitlines():
        if not line.startswith("  "):
            continue
        opts.update(re.findall(r"(?<![\w-])(--[a-z][a-z0-9-]*)", line))
        short = re.match(r"^  (-[A-Za-z]),", line)
        if short:
            opts.add(short.group(1))
    if not opts:
        fails.append(f"{cmd} --help lists no options")
    for opt in sorted(opts):
        nopts += 1
        # An option that takes an argument consumes '--help'; either way
        # getopt must know it.
        r = run(cmd, opt, "--help")
        if re.search(r"unrecognized option|invalid option", r.stderr):
            fails.append(f"{cmd} --help lists {opt}, which {cmd} refuses: {r.stderr.strip()}")
# The test must be able to fail: an option that does not exist is refused.
r = run("reduce", "--no-such-option", "--help")
if not re.search(r"unrecognized option", r.stderr):
    fails.append(f"an unknown option is not refused as unrecognized: {r.stderr!r}")

for f in fails:
    print("FAIL:", f)
print(f"docs_truth: {len(commands)} commands, {nopts} options, {len(fails)} failed")
sys.exit(1 if fails else 0)
