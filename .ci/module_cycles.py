#!/usr/bin/env python3
# Usage (not run by CI: cargo-modules takes ~25 min to build here):
#   cargo install cargo-modules --version 0.27.0 --locked
#   cargo modules dependencies --lib --no-externs --no-sysroot --no-owns > /tmp/deps.dot
#   python3 .ci/module_cycles.py /tmp/deps.dot
# tests/layers.rs is the check CI runs (it reads `crate::` paths, function bodies included).
"""Module-level cycle check on cargo-modules' resolved "uses" graph.
cargo-modules' own --acyclic flags every type that a method of its own mentions (Model -> Model::new), so the
item graph is collapsed here to modules: each item belongs to the innermost `mod` node on its path, and an edge
A -> B between two items becomes an edge between their top-level modules (and, second report, between modules)."""
import re, sys, collections
dot = open(sys.argv[1]).read()
mods = set(re.findall(r'^\s*"([^"]+)" \[label="[^|"]*mod\|', dot, re.M)) | {"posture_opt"}
def module_of(path):
    while path not in mods:
        path = path.rsplit("::", 1)[0]
    return path
def top(path):
    parts = module_of(path).split("::")
    return "::".join(parts[:2])
edges = re.findall(r'^\s*"([^"]+)" -> "([^"]+)" \[label="uses"', dot, re.M)
def report(key, name):
    g = collections.defaultdict(set); ex = {}
    for a, b in edges:
        ka, kb = key(a), key(b)
        if ka != kb and not kb.startswith(ka + "::") and not ka.startswith(kb + "::") and ka != "posture_opt":
            g[ka].add(kb); ex.setdefault((ka, kb), (a, b))
    # Tarjan SCC
    idx = {}; low = {}; st = []; on = set(); sccs = []; c = [0]
    def sc(v):
        idx[v] = low[v] = c[0]; c[0] += 1; st.append(v); on.add(v)
        for w in g.get(v, ()):
            if w not in idx: sc(w); low[v] = min(low[v], low[w])
            elif w in on: low[v] = min(low[v], idx[w])
        if low[v] == idx[v]:
            s = []
            while True:
                w = st.pop(); on.discard(w); s.append(w)
                if w == v: break
            if len(s) > 1: sccs.append(s)
    sys.setrecursionlimit(10000)
    for v in list(g):
        if v not in idx: sc(v)
    nodes = set(g) | {b for s in g.values() for b in s}
    print(f"{name}: {len(nodes)} modules, {sum(len(s) for s in g.values())} module-to-module edges, {len(sccs)} cycles")
    for s in sccs:
        print("  cycle among:", ", ".join(sorted(s)))
        for a in s:
            for b in g[a]:
                if b in s: print(f"    {a} -> {b}   e.g. {ex[(a,b)][0]} uses {ex[(a,b)][1]}")
    return len(sccs)
n = report(top, "top-level modules")
m = report(module_of, "all modules (parent/child edges excluded)")
sys.exit(1 if n else 0)
