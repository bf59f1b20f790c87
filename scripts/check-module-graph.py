#!/usr/bin/env python3
"""Checks the top-level module graph of a crate (ARCHITECTURE.md, Invariants).

An edge `a -> b` is a `crate::b` path in a file of module `a` (`use crate::{b, c::d}` groups
included; `crate::Name` re-exported at the crate root counts as its module). The crate root
(`lib.rs` or `main.rs`) is a node too, `crate`: a module that names an item defined there
(`crate::AppState`) depends on it, and the root depends on each module its own code uses
(`module::item` outside its `mod` and `pub use` lines). Test code (from the first
`#[cfg(test)]` of a file on, and files named `tests.rs`) and comments are ignored. Fails when

- the graph has a cycle, or
- in the analysis crate, a numerics module imports a presentation module (`kinds`, `run`,
  `report`, `plot`).

Usage: python3 scripts/check-module-graph.py [SRC_DIR ...] [--edges]   (default analysis/src)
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


ROOT = "crate"


def root_items(text):
    """Names of the items the crate root defines itself (not re-exports)."""
    text = strip(text)
    return set(
        re.findall(
            r"(?:pub(?:\([^)]*\))?\s+)?(?:struct|enum|fn|const|trait|type|static|union)\s+([A-Za-z_][A-Za-z0-9_]*)",
            text,
        )
    )


def root_imports(text, modules):
    """Modules the root's own code uses (`m::x` or `crate::m`), its `mod`/`pub use` lines aside."""
    text = strip(text)
    text = re.sub(r"(?m)^\s*(pub(\([^)]*\))?\s+)?mod\s+\w+\s*;", "", text)
    text = re.sub(r"(?s)\bpub\s+use\s+[^;]*;", "", text)
    used = set(re.findall(r"(?<![\w:])([a-z_][a-z0-9_]*)::", text))
    used |= set(re.findall(r"\bcrate::([a-z_][a-z0-9_]*)", text))
    return {m for m in used if m in modules}


def graph(src):
    files = {}
    root_file = None
    for root, _, fs in os.walk(src):
        for f in fs:
            if f.endswith(".rs"):
                p = os.path.join(root, f)
                rel = os.path.relpath(p, src).replace(os.sep, "/")
                if rel in ("lib.rs", "main.rs"):
                    if rel == "lib.rs" or root_file is None:
                        root_file = p
                    continue
                if f == "tests.rs":
                    continue
                top = rel.split("/")[0]
                files.setdefault(top[:-3] if top.endswith(".rs") else top, []).append(p)
    modules = set(files)
    root_text = open(root_file).read() if root_file else ""
    reexports = root_reexports(root_text)
    own = root_items(root_text) - set(reexports)
    g = {}
    for mod, paths in files.items():
        deps = set()
        for p in paths:
            text = open(p).read()
            deps |= imports(text, modules, reexports)
            named = set(re.findall(r"\bcrate::([A-Za-z_][A-Za-z0-9_]*)", strip(text)))
            if named & own:
                deps.add(ROOT)
        deps.discard(mod)
        g[mod] = sorted(deps)
    g[ROOT] = sorted(root_imports(root_text, modules))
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


def check(src):
    """Prints the findings for one crate's source dir; returns how many."""
    g = graph(src)
    if "--edges" in sys.argv:
        for m in sorted(g):
            print(f"{src}: {m} -> {', '.join(g[m])}")
    bad = 0
    for comp in cycles(g):
        print(f"{src}: cycle: {' <-> '.join(comp)}")
        bad += 1
    analysis = os.path.normpath(src).split(os.sep)[-2:] == ["analysis", "src"]
    for m, deps in sorted(g.items()):
        if not analysis or m in PRESENTERS or m == ROOT:
            continue
        for d in deps:
            if d in PRESENTATION:
                print(f"{src}: numerics module `{m}` imports presentation module `{d}`")
                bad += 1
    if not bad:
        extra = ", numerics import no presentation" if analysis else ""
        print(f"{src}: module graph: {len(g)} modules, no cycle{extra}")
    return bad


def main():
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    bad = sum(check(src) for src in (args or ["analysis/src"]))
    if bad:
        sys.exit(1)


if __name__ == "__main__":
    main()
