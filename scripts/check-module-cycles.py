#!/usr/bin/env python3
"""Finds import circles among sibling modules of a Rust crate (test code left out).

Usage: scripts/check-module-cycles.py [CRATE_SRC_DIR ...]   (default: core/src trainer-cli/src)

A crate's modules form a tree (`a.rs` + `a/b.rs`, or `a/mod.rs` + `a/b.rs`). For every module
with children, this builds the graph among its children: child X depends on child Y when any
non-test file in X's subtree names a path in Y's subtree (`use crate::...`, `use super::...`,
`use self::...`, brace groups expanded, and inline `crate::y::f()` paths). Strongly connected
components with more than one child are circles; each is printed with one example reference
per edge. Files named tests.rs, files under a tests/ folder and inline `#[cfg(test)] mod tests
{ ... }` blocks are test code. Exits 1 when any circle is found, else prints one summary line.
"""

import os
import re
import sys


def module_path(src, path):
    rel = os.path.relpath(path, src)[: -len(".rs")].split(os.sep)
    if rel[-1] in ("mod", "lib", "main"):
        rel = rel[:-1]
    return tuple(rel)


def strip_tests(text):
    """Drops comments, string literals (roughly) and inline `#[cfg(test)] mod x { ... }` blocks."""
    text = re.sub(r"//[^\n]*", "", text)
    text = re.sub(r'"(?:\\.|[^"\\])*"', '""', text)
    out, i = [], 0
    for m in re.finditer(r"#\[cfg\(test\)\]\s*(?:pub(?:\([^)]*\))?\s+)?mod\s+\w+\s*\{", text):
        if m.start() < i:
            continue
        out.append(text[i : m.start()])
        depth, j = 1, m.end()
        while j < len(text) and depth:
            depth += {"{": 1, "}": -1}.get(text[j], 0)
            j += 1
        i = j
    out.append(text[i:])
    return "".join(out)


def expand_use(tree):
    """`a::{b, c::{d, e}}` -> [a::b, a::c::d, a::c::e]."""
    tree = re.sub(r"\s+", "", tree)
    brace = tree.find("{")
    if brace < 0:
        return [re.sub(r"\bas\w+$", "", tree)]
    prefix, inner = tree[:brace], tree[brace + 1 : tree.rfind("}")]
    parts, depth, start = [], 0, 0
    for k, ch in enumerate(inner):
        if ch == "{":
            depth += 1
        elif ch == "}":
            depth -= 1
        elif ch == "," and depth == 0:
            parts.append(inner[start:k])
            start = k + 1
    parts.append(inner[start:])
    return [p for part in parts if part for p in expand_use(prefix + part)]


def references(text):
    refs = []
    for m in re.finditer(r"\buse\s+([^;]+);", text):
        refs.extend(expand_use(m.group(1)))
    body = re.sub(r"\buse\s+[^;]+;", "", text)
    refs.extend(m.group(0) for m in re.finditer(r"\b(?:crate|super|self)(?:::\w+)+", body))
    return refs


def resolve(ref, here, is_dir_module):
    """The absolute module path (a tuple) a reference names, from the module `here`."""
    segs = [s for s in ref.split("::") if s]
    if not segs:
        return None
    if segs[0] == "crate":
        return tuple(segs[1:])
    base = list(here)
    if segs[0] == "self":
        return tuple(base + segs[1:])
    if segs[0] != "super":
        return None
    while segs and segs[0] == "super":
        base = base[:-1]
        segs = segs[1:]
    return tuple(base + segs)


def sccs(nodes, edges):
    index, low, stack, on, out, counter = {}, {}, [], set(), [], [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in sorted(edges.get(v, ())):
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
            out.append(sorted(comp))

    for v in sorted(nodes):
        if v not in index:
            visit(v)
    return out


def check(src):
    files = {}
    for root, dirs, names in os.walk(src):
        dirs[:] = [d for d in dirs if d != "tests"]
        for n in names:
            if n.endswith(".rs") and n != "tests.rs":
                p = os.path.join(root, n)
                files[p] = module_path(src, p)
    modules = set(files.values())
    refs = []  # (from module, to absolute path, file, text)
    for path, mod in files.items():
        with open(path, encoding="utf-8") as f:
            text = strip_tests(f.read())
        for r in references(text):
            target = resolve(r, mod, False)
            if target is not None:
                refs.append((mod, target, path, r))
    circles = 0
    parents = {m[:k] for m in modules for k in range(len(m))}
    for parent in sorted(parents):
        children = {m[len(parent)] for m in modules if len(m) > len(parent) and m[: len(parent)] == parent}
        if len(children) < 2:
            continue
        edges, example = {}, {}
        for frm, to, path, r in refs:
            if len(frm) <= len(parent) or frm[: len(parent)] != parent:
                continue
            if len(to) <= len(parent) or to[: len(parent)] != parent:
                continue
            a, b = frm[len(parent)], to[len(parent)]
            if a != b and b in children:
                edges.setdefault(a, set()).add(b)
                example.setdefault((a, b), f"{os.path.relpath(path)}: {r}")
        for comp in sccs(children, edges):
            if len(comp) < 2:
                continue
            circles += 1
            where = "::".join(("crate",) + parent)
            print(f"circle in {src} under {where}: {' <-> '.join(comp)}")
            for a in comp:
                for b in sorted(edges.get(a, ())):
                    if b in comp:
                        print(f"  {a} -> {b}   ({example[(a, b)]})")
    return circles, len(modules)


def main():
    srcs = sys.argv[1:] or ["core/src", "trainer-cli/src"]
    total, mods = 0, 0
    for src in srcs:
        c, m = check(src)
        total += c
        mods += m
    if total:
        sys.exit(1)
    print(f"no import circles among sibling modules ({mods} modules in {', '.join(srcs)})")


if __name__ == "__main__":
    main()
