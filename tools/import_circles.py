#!/usr/bin/env python3
"""Lists the pairs of files of one crate that import each other; exits 1 when there are any
(run by .ci/run).

A file imports another when its code (outside its `#[cfg(test)]` module) names a path into the
other's module: `crate::a::b`, `super::b`, or a module declared beside it. `mod` declarations
are not imports. A crate's or module's root file (`lib.rs`, `main.rs`, `mod.rs`) is its table of
contents: it re-exports its modules' items and may hold the error type they share, as
`mpao-query/src/lib.rs` does, so pairs with a root are not counted.
"""

import glob
import os
import re
import sys

PATH = re.compile(r"\b(crate|super|self)((?:::\w+)+|::\{[^;]*)")
NOISE = re.compile(r"//.*|\"(\\.|[^\"\\])*\"")


def module_of(root, path):
    """The module path (a tuple) of the file `path` of the crate whose `src` is `root`."""
    rel = os.path.relpath(path, root)[:-3].split(os.sep)
    if rel[-1] in ("lib", "main", "mod"):
        rel = rel[:-1]
    return tuple(rel)


def code_of(path):
    """The file's code before its test module, without comments and strings."""
    lines = open(path, encoding="utf-8").read().split("\n")
    end = next((i for i, l in enumerate(lines) if l.startswith("#[cfg(test)]")), len(lines))
    return "\n".join(NOISE.sub("", l) for l in lines[:end])


def targets(module, code, modules):
    """The modules of `modules` that `code`, in `module`, names paths into."""
    found = set()
    # Paths that start at a child module the file declares (`mod x;` … `x::Item`).
    for child in re.findall(r"\bmod (\w+)\s*;", code):
        if re.search(r"(?<![:\w])" + child + r"::", code):
            found.add(module + (child,))
    for head, tail in PATH.findall(code):
        base = {"crate": (), "super": module[:-1], "self": module}[head]
        groups = re.findall(r"\w+(?:::\w+)*", tail.replace("{", " "))
        if tail.startswith("::{"):
            names = [base + tuple(g.split("::")) for g in groups]
        else:
            names = [base + tuple(tail.strip(":").split("::"))]
        for name in names:
            while name and name not in modules:
                name = name[:-1]
            if name != module:
                found.add(name)
    return found


def circles(src):
    """The pairs of modules of the crate at `src` that import each other."""
    files = glob.glob(os.path.join(src, "**", "*.rs"), recursive=True)
    modules = {module_of(src, f): f for f in files}
    edges = {m: targets(m, code_of(f), modules) for m, f in modules.items()}
    pairs = set()
    for a, outs in edges.items():
        for b in outs:
            roots = [os.path.basename(modules[m]) in ("lib.rs", "main.rs", "mod.rs") for m in (a, b)]
            if a in edges.get(b, ()) and a != b and not any(roots):
                pairs.add(tuple(sorted((modules[a], modules[b]))))
    return sorted(pairs)


def main():
    roots = sorted(glob.glob("crates/*/src")) + ["python/src"]
    rows = [f"{a} <-> {b}" for root in roots for a, b in circles(root)]
    for row in rows:
        print(row)
    return 1 if rows else 0


if __name__ == "__main__":
    sys.exit(main())
