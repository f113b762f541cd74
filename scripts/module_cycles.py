#!/usr/bin/env python3
"""Module dependency cycles in src/: which top-level modules import each other.

Reads every `use crate::a::...` (and `crate::a::` paths in the code) per file, maps each file
to its top-level module, and prints the strongly connected components with more than one
module, with one importing line per edge. Exit status 1 if any cycle exists.

usage: scripts/module_cycles.py [--files]   (--files: the graph between files instead)
"""
import os, re, sys
from collections import defaultdict

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "src")
by_file = "--files" in sys.argv

def module_of(path):
    rel = os.path.relpath(path, ROOT)
    parts = rel[:-3].split(os.sep)
    if parts[-1] == "mod":
        parts = parts[:-1]
    if not by_file:
        parts = parts[:1]
    return "::".join(parts) or "lib"

files = []
for d, _, fs in os.walk(ROOT):
    files += [os.path.join(d, f) for f in fs if f.endswith(".rs")]
mods = {module_of(f) for f in files}
edges = defaultdict(dict)
pat = re.compile(r"crate::((?:\w+::)*\w+)")
for f in files:
    src = module_of(f)
    text = open(f, encoding="utf-8").read()
    # Test modules may import anything.
    text = text.split("#[cfg(test)]\nmod tests")[0]
    for n, line in enumerate(text.splitlines(), 1):
        if line.lstrip().startswith("//"):
            continue
        for m in pat.finditer(line):
            path = m.group(1).split("::")
            # The longest prefix that is a module.
            tgt = None
            for k in range(len(path), 0, -1):
                cand = "::".join(path[:k])
                if cand in mods:
                    tgt = cand
                    break
            if tgt is None or tgt == src or tgt in ("lib",):
                continue
            if not by_file:
                tgt = tgt.split("::")[0]
            edges[src].setdefault(tgt, f"{os.path.relpath(f, ROOT)}:{n}")

# Tarjan's SCC.
index, low, stack, on, sccs = {}, {}, [], set(), []
def strong(v, counter=[0]):
    index[v] = low[v] = counter[0]; counter[0] += 1
    stack.append(v); on.add(v)
    for w in edges.get(v, {}):
        if w not in index:
            strong(w); low[v] = min(low[v], low[w])
        elif w in on:
            low[v] = min(low[v], index[w])
    if low[v] == index[v]:
        comp = []
        while True:
            w = stack.pop(); on.discard(w); comp.append(w)
            if w == v:
                break
        if len(comp) > 1:
            sccs.append(sorted(comp))
sys.setrecursionlimit(10000)
for v in sorted(mods):
    if v not in index:
        strong(v)
for comp in sccs:
    print("cycle:", " ".join(comp))
    for a in comp:
        for b, where in sorted(edges.get(a, {}).items()):
            if b in comp:
                print(f"  {a} -> {b}   ({where})")
if not sccs:
    print("no module cycles")
sys.exit(1 if sccs else 0)
