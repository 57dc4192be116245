#!/usr/bin/env python3
"""Lists the functions outside tests that run past 100 lines, in the workspace's crates and the
Python package's Rust sources; exits 1 when there are any (run by .ci/run).

A function spans from its `fn` line to the line where its braces close; code after a file's
first `#[cfg(test)]` is a test module and is not counted. Strings, chars and line comments are
stripped before braces are counted.
"""

import glob
import re
import sys

LIMIT = 100
FN = re.compile(r"\s*(pub(\([\w:]+\))? )?(const )?(async )?(unsafe )?fn (\w+)")
NOISE = re.compile(r"//.*|\"(\\.|[^\"\\])*\"|'(\\.|[^'\\])'")


def long_functions(path):
    """(line, name, length) of each function in `path` longer than LIMIT lines."""
    lines = open(path, encoding="utf-8").read().split("\n")
    end = next((i for i, l in enumerate(lines) if l.startswith("#[cfg(test)]")), len(lines))
    found = []
    for start in range(end):
        m = FN.match(lines[start])
        if not m:
            continue
        depth, opened, last = 0, False, start
        for last in range(start, end):
            code = NOISE.sub("", lines[last])
            depth += code.count("{") - code.count("}")
            opened = opened or "{" in code
            if (opened and depth <= 0) or (not opened and code.rstrip().endswith(";")):
                break
        length = last - start + 1
        if opened and length > LIMIT:
            found.append((start + 1, m[6], length))
    return found


def main():
    files = sorted(glob.glob("crates/*/src/**/*.rs", recursive=True) + glob.glob("python/src/**/*.rs", recursive=True))
    rows = [f"{f}:{line} {name} ({n} lines)" for f in files for line, name, n in long_functions(f)]
    for row in rows:
        print(row)
    if rows:
        print(f"{len(rows)} functions outside tests over {LIMIT} lines", file=sys.stderr)
    return 1 if rows else 0


if __name__ == "__main__":
    sys.exit(main())
