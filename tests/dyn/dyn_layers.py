#!/usr/bin/env python3
"""The files of src/dyn call each other one way: no cycle in their graph.

Usage: dyn_layers.py NM LIBRARY.a [ARCHITECTURE.md]
                                      (the graph of the library's src/dyn objects;
                                       with the doc, its table's levels must be
                                       the graph's and name every file)
       dyn_layers.py --listing FILE   (the graph of a saved `nm` listing)
       dyn_layers.py --planted FILE   (the check itself: FILE is a listing with
                                       one planted cycle, a.c -> b.c -> c.c -> a.c;
                                       exits 0 when exactly that cycle is found,
                                       and a.h <-> b.h in a scratch #include tree)

The graph is read from the symbol tables the linker sees (`nm` of each
object file in the static library): file A depends on file B when A
has an undefined symbol (U) that B defines (T, D, B, R, ...).  This
catches every call and every use of a global between files, whichever
header declared it (a prototype added by hand, a call through a macro),
and nothing that is only mentioned in a comment; calls inside one file
and static inline functions of dyn_impl.h are not edges.  A cycle means
some file cannot be read (or tested) before the ones it calls: the
script prints each cycle and exits 1; otherwise it prints the files in
an order where each one uses only files above it, and exits 0.

With the doc, the #include graph of src/dyn and include/flexcms (each
file's #include "..." lines, resolved in its own folder and include/) is
checked for a cycle too, the same way.
"""
import os
import re
import subprocess
import sys

PREFIX = "src_dyn_"


def parse(listing):
    """{file: (defined, undefined)} of the src/dyn objects in an nm listing."""
    files, cur = {}, None
    for line in listing.splitlines():
        m = re.match(r"^(\S+)\.o:$", line.strip())
        if m:
            name = m.group(1)
            cur = None
            if name.startswith(PREFIX):
                cur = name[len(PREFIX):]
                files[cur] = (set(), set())
            continue
        if cur is None or not line.strip():
            continue
        parts = line.split()
        kind, sym = parts[-2], parts[-1]
        if kind == "U":
            files[cur][1].add(sym)
        elif kind.isupper() and kind not in "UNW":
            files[cur][0].add(sym)
        elif kind in "W":
            files[cur][0].add(sym)
    return files


def graph(files):
    owner = {}
    for f, (defined, _) in files.items():
        for s in defined:
            owner[s] = f
    edges = {f: {} for f in files}
    for f, (_, undef) in files.items():
        for s in undef:
            g = owner.get(s)
            if g and g != f:
                edges[f].setdefault(g, []).append(s)
    return edges


def cycles(edges):
    """The strongly connected components with more than one file (Tarjan)."""
    index, low, stack, on, out, n = {}, {}, [], set(), [], [0]

    def visit(v):
        index[v] = low[v] = n[0]
        n[0] += 1
        stack.append(v)
        on.add(v)
        for w in sorted(edges[v]):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in sorted(edges):
        if v not in index:
            visit(v)
    return out


def include_graph(root):
    """{file: {included: []}} over src/dyn/* and include/flexcms/*.h."""
    files = {}
    for d in ("src/dyn", "include/flexcms"):
        for n in sorted(os.listdir(os.path.join(root, d))):
            if n.endswith((".c", ".h")):
                files[d + "/" + n] = None
    edges = {f: {} for f in files}
    for f in files:
        with open(os.path.join(root, f)) as fp:
            for inc in re.findall(r'^\s*#\s*include\s+"([^"]+)"', fp.read(), re.M):
                for cand in (os.path.dirname(f) + "/" + inc, "include/" + inc):
                    if cand in files:
                        edges[f][cand] = [inc]
                        break
    return edges


def layers(edges):
    """Files by level: level 0 uses no other file, level k only lower ones."""
    level = {}

    def lv(v):
        if v not in level:
            level[v] = 1 + max((lv(w) for w in edges[v]), default=-1)
        return level[v]

    for v in edges:
        lv(v)
    return level


def main(argv):
    if len(argv) == 3 and argv[1] == "--planted":
        with open(argv[2]) as f:
            bad = cycles(graph(parse(f.read())))
        want = [["dyn_a.c", "dyn_b.c", "dyn_c.c"]]
        print("found %s, planted %s" % (bad, want))
        # and an #include cycle planted in a scratch tree: a.h -> b.h -> a.h
        import tempfile
        with tempfile.TemporaryDirectory() as root:
            for d in ("src/dyn", "include/flexcms"):
                os.makedirs(os.path.join(root, d))
            for me, other in (("a.h", "b.h"), ("b.h", "a.h"), ("c.c", "a.h")):
                with open(os.path.join(root, "src/dyn", me), "w") as fp:
                    fp.write('#include "%s"\n' % other)
            ibad = cycles(include_graph(root))
        iwant = [["src/dyn/a.h", "src/dyn/b.h"]]
        print("found %s, planted %s" % (ibad, iwant))
        return 0 if bad == want and ibad == iwant else 1
    if len(argv) == 3 and argv[1] == "--listing":
        with open(argv[2]) as f:
            listing = f.read()
    elif len(argv) in (3, 4):
        listing = subprocess.run([argv[1], argv[2]], check=True, capture_output=True,
                                 text=True).stdout
    else:
        print(__doc__, file=sys.stderr)
        return 2
    files = parse(listing)
    if len(files) < 2:
        print("dyn_layers: fewer than two src/dyn objects in the listing", file=sys.stderr)
        return 2
    edges = graph(files)
    bad = cycles(edges)
    if bad:
        for comp in bad:
            print("cycle among %s:" % ", ".join(comp))
            for f in comp:
                for g in sorted(edges[f]):
                    if g in comp:
                        print("  %s -> %s (%s)" % (f, g, ", ".join(sorted(edges[f][g])[:4])))
        return 1
    level = layers(edges)
    for f in sorted(files, key=lambda v: (level[v], v)):
        print("%d %-16s uses %s" % (level[f], f, ", ".join(sorted(edges[f])) or "-"))
    if len(argv) == 4:   # docs/architecture.md's table: "| LEVEL | dyn_x.c | owns |"
        with open(argv[3]) as f:
            doc = dict((m.group(2), int(m.group(1))) for m in
                       re.finditer(r"^\| (\d+) \| (dyn_\w+\.c) \|", f.read(), re.M))
        wrong = ["%s: the doc says level %s, the objects %d" % (f, doc.get(f, "nothing"),
                                                                level[f])
                 for f in sorted(files) if doc.get(f) != level[f]]
        wrong += ["%s: in the doc, not in the library" % f for f in sorted(doc)
                  if f not in files]
        for w in wrong:
            print("docs/architecture.md: " + w)
        if wrong:
            return 1
        print("docs/architecture.md gives every file its level")
        root = os.path.dirname(os.path.dirname(os.path.abspath(argv[3])))
        inc = include_graph(root)
        bad = cycles(inc)
        for comp in bad:
            print("#include cycle among %s" % ", ".join(comp))
        if bad:
            return 1
        print("#include graph of %d files of src/dyn and include/flexcms: no cycle, "
              "%d edges" % (len(inc), sum(len(v) for v in inc.values())))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
