#!/usr/bin/env python3
"""Checks the top-level module graph of the analysis crate (ARCHITECTURE.md, Invariants).

An edge `a -> b` is a `crate::b` path in a file of module `a` (`use crate::{b, c::d}` groups
included; `crate::Name` re-exported at the crate root counts as its module). Test modules
(from the first `#[cfg(test)]` on) and comments are ignored. Fails when

- the graph has a cycle, or
- a numerics module imports a presentation module (`kinds`, `run`, `report`, `plot`).

Usage: python3 scripts/check-module-graph.py [analysis/src] [--edges]
"""
import os
import re
import sys

PRESENTATION = {"kinds", "run", "report", "plot"}
# Modules allowed to import presentation modules: the presentation layer itself and the
# composite views built on the numerics.
PRESENTERS = PRESENTATION | {"excitation"}


def strip(text):
    text = text.split("#[cfg(test)]")[0]
    text = re.sub(r"/\*.*?\*/", "", text, flags=re.S)
    return re.sub(r"//[^\n]*", "", text)


def group_items(text, start):
    """The top-level items of the brace group opening just before `start`."""
    depth, i, cur, items = 1, start, "", []
    while i < len(text) and depth:
        ch = text[i]
        depth += {"{": 1, "}": -1}.get(ch, 0)
        if depth == 0:
            break
        if ch == "," and depth == 1:
            items.append(cur)
            cur = ""
        else:
            cur += ch
        i += 1
    items.append(cur)
    return [it.strip() for it in items if it.strip()]


def root_reexports(lib_text):
    """Names re-exported at the crate root (`pub use m::{A, B}` / `pub use m::A`) -> module."""
    out = {}
    text = strip(lib_text)
    for m in re.finditer(r"pub\s+use\s+([a-z_][a-z0-9_]*)::\{", text):
        for it in group_items(text, m.end()):
            name = re.split(r"\s+as\s+", it)[-1].split("::")[-1].strip()
            out[name] = m.group(1)
    for m in re.finditer(r"pub\s+use\s+([a-z_][a-z0-9_]*)::([A-Za-z_][A-Za-z0-9_]*)\s*;", text):
        out[m.group(2)] = m.group(1)
    return out


def imports(text, modules, reexports):
    text = strip(text)
    names = set(re.findall(r"\bcrate::([A-Za-z_][A-Za-z0-9_]*)", text))
    for m in re.finditer(r"\bcrate::\{", text):
        for it in group_items(text, m.end()):
            mm = re.match(r"([A-Za-z_][A-Za-z0-9_]*)", it)
            if mm:
                names.add(mm.group(1))
    out = set()
    for n in names:
        if n in modules:
            out.add(n)
        elif n in reexports:
            out.add(reexports[n])
    return out


def graph(src):
    files = {}
    for root, _, fs in os.walk(src):
        for f in fs:
            if f.endswith(".rs"):
                p = os.path.join(root, f)
                rel = os.path.relpath(p, src).replace(os.sep, "/")
                if rel in ("lib.rs", "main.rs"):
                    continue
                top = rel.split("/")[0]
                files.setdefault(top[:-3] if top.endswith(".rs") else top, []).append(p)
    modules = set(files)
    reexports = root_reexports(open(os.path.join(src, "lib.rs")).read())
    g = {}
    for mod, paths in files.items():
        deps = set()
        for p in paths:
            deps |= imports(open(p).read(), modules, reexports)
        deps.discard(mod)
        g[mod] = sorted(deps)
    return g


def cycles(g):
    """Strongly connected components with more than one module (Tarjan)."""
    index, low, stack, on, out, counter = {}, {}, [], set(), [], [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in g.get(v, []):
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

    for v in sorted(g):
        if v not in index:
            visit(v)
    return out


def main():
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    src = args[0] if args else "analysis/src"
    g = graph(src)
    if "--edges" in sys.argv:
        for m in sorted(g):
            print(f"{m} -> {', '.join(g[m])}")
    bad = 0
    for comp in cycles(g):
        print(f"cycle: {' <-> '.join(comp)}")
        bad += 1
    for m, deps in sorted(g.items()):
        if m in PRESENTERS:
            continue
        for d in deps:
            if d in PRESENTATION:
                print(f"numerics module `{m}` imports presentation module `{d}`")
                bad += 1
    if bad:
        sys.exit(1)
    print(f"analysis module graph: {len(g)} modules, no cycle, numerics import no presentation")


if __name__ == "__main__":
    main()
