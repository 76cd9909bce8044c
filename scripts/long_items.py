#!/usr/bin/env python3
"""Lists the Rust functions over 120 lines and the files over 800 lines, outside tests.

    scripts/long_items.py [--functions N] [--files N] [ROOT]

Scans every `.rs` file of the workspace (ROOT, default the repository) except `target/`,
`tests/` folders, `fuzz/` artifacts and files declared as `#[cfg(test)] mod name;`. Inside a
file, `#[cfg(test)]` items (the `mod tests { … }` blocks) are left out of both counts. A
function's length runs from its `fn` line to its closing brace. Exit code 1 when anything is
listed, so the bar is checkable; the output is one line per item:
    path:line  fn name  LINES
    path  file  LINES (outside tests)
"""

import argparse
import os
import re
import sys

SKIP_DIRS = {"target", "tests", ".git", "node_modules"}
FN = re.compile(r"\bfn\s+([A-Za-z_][A-Za-z0-9_]*)")
CFG_TEST = re.compile(r"#\[cfg\((all\()?test\b")
MOD_DECL = re.compile(r"^\s*(pub(\([^)]*\))?\s+)?mod\s+([A-Za-z_][A-Za-z0-9_]*)\s*;")


def code_mask(text):
    """`text` with comments, strings and char literals blanked (newlines kept), so that
    braces and `fn` inside them are not counted."""
    out = []
    i, n = 0, len(text)
    while i < n:
        c = text[i]
        if text.startswith("//", i):
            j = text.find("\n", i)
            j = n if j < 0 else j
            out.append(" " * (j - i))
            i = j
        elif text.startswith("/*", i):
            depth, j = 1, i + 2
            while j < n and depth:
                if text.startswith("/*", j):
                    depth, j = depth + 1, j + 2
                elif text.startswith("*/", j):
                    depth, j = depth - 1, j + 2
                else:
                    j += 1
            out.append(re.sub(r"[^\n]", " ", text[i:j]))
            i = j
        elif c == "r" and re.match(r'r#*"', text[i:]) and (i == 0 or not text[i - 1].isalnum()):
            hashes = re.match(r"r(#*)\"", text[i:]).group(1)
            end = text.find('"' + hashes, i + 2 + len(hashes))
            j = n if end < 0 else end + 1 + len(hashes)
            out.append(re.sub(r"[^\n]", " ", text[i:j]))
            i = j
        elif c == '"':
            j = i + 1
            while j < n and text[j] != '"':
                j += 2 if text[j] == "\\" else 1
            out.append(re.sub(r"[^\n]", " ", text[i : j + 1]))
            i = j + 1
        elif c == "'":
            # a char literal ('a', '\n', '\u{..}') or a lifetime ('a)
            m = re.match(r"'(\\.[^']*|[^\\'])'", text[i:])
            if m:
                out.append(" " * len(m.group(0)))
                i += len(m.group(0))
            else:
                out.append(c)
                i += 1
        else:
            out.append(c)
            i += 1
    return "".join(out)


def matching_brace(code, open_at):
    depth = 0
    for j in range(open_at, len(code)):
        if code[j] == "{":
            depth += 1
        elif code[j] == "}":
            depth -= 1
            if depth == 0:
                return j
    return len(code) - 1


def test_spans(code):
    """Character spans of `#[cfg(test)]` items with a body (`mod tests { … }`, test fns)."""
    spans = []
    for m in CFG_TEST.finditer(code):
        brace = code.find("{", m.end())
        semi = code.find(";", m.end())
        if brace < 0 or (0 <= semi < brace):
            continue
        spans.append((m.start(), matching_brace(code, brace)))
    return spans


def test_module_files(root):
    """Files declared as `#[cfg(test)] mod name;` (test-only modules in their own file)."""
    files = set()
    for path in rust_files(root, with_test_files=True):
        lines = open(path, encoding="utf-8").read().splitlines()
        for k, line in enumerate(lines):
            m = MOD_DECL.match(line)
            if not m or not any(CFG_TEST.search(l) for l in lines[max(0, k - 2) : k]):
                continue
            name, here = m.group(3), os.path.dirname(path)
            stem = os.path.splitext(os.path.basename(path))[0]
            base = here if stem in ("mod", "lib", "main") else os.path.join(here, stem)
            for cand in (os.path.join(base, name + ".rs"), os.path.join(base, name, "mod.rs")):
                files.add(os.path.normpath(cand))
    return files


def rust_files(root, with_test_files=False):
    for dirpath, dirnames, filenames in os.walk(root):
        dirnames[:] = sorted(
            d for d in dirnames if d not in SKIP_DIRS and not (d == "tests" and not with_test_files)
        )
        for f in sorted(filenames):
            if f.endswith(".rs"):
                yield os.path.normpath(os.path.join(dirpath, f))


def scan(path, max_fn, max_file):
    text = open(path, encoding="utf-8").read()
    code = code_mask(text)
    spans = test_spans(code)
    in_test = lambda pos: any(a <= pos <= b for a, b in spans)
    line_of = lambda pos: code.count("\n", 0, pos) + 1
    found = []
    for m in FN.finditer(code):
        if in_test(m.start()):
            continue
        brace = code.find("{", m.end())
        semi = code.find(";", m.end())
        if brace < 0 or (0 <= semi < brace):
            continue  # a declaration without a body (trait item, extern)
        first, last = line_of(m.start()), line_of(matching_brace(code, brace))
        if last - first + 1 > max_fn:
            found.append((first, f"fn {m.group(1)}", last - first + 1))
    test_lines = sum(line_of(b) - line_of(a) + 1 for a, b in spans)
    lines = text.count("\n") + (0 if text.endswith("\n") else 1) - test_lines
    if lines > max_file:
        found.append((None, "file", lines))
    return found


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--functions", type=int, default=120, help="most lines of a function")
    ap.add_argument("--files", type=int, default=800, help="most lines of a file")
    ap.add_argument("root", nargs="?", default=os.path.join(os.path.dirname(__file__), ".."))
    args = ap.parse_args()
    root = os.path.normpath(args.root)
    skip = test_module_files(root)
    count = 0
    for path in rust_files(root):
        if path in skip:
            continue
        rel = os.path.relpath(path, root)
        for line, what, n in scan(path, args.functions, args.files):
            count += 1
            if line is None:
                print(f"{rel}  {what}  {n} lines (outside tests)")
            else:
                print(f"{rel}:{line}  {what}  {n} lines")
    print(f"{count} over the bar (functions > {args.functions} lines, files > {args.files})",
          file=sys.stderr)
    return 1 if count else 0


if __name__ == "__main__":
    sys.exit(main())
