#!/usr/bin/env python3
"""Lines per C++ and Python file and per function body (C++: brace matching; Python: its own
parser's line numbers), for the size limits in CONTRIBUTING.md: no file over 600 lines, no
function over 120.

usage: scripts/code_size.py [--top N] DIR...   (prints the largest files and functions)
"""
import ast
import re
import sys
from pathlib import Path


def strip(text):
    """Text with comments, string and char literals blanked (newlines kept)."""
    out, i, n = [], 0, len(text)
    while i < n:
        c = text[i]
        if text.startswith("//", i):
            j = text.find("\n", i)
            j = n if j < 0 else j
            i = j
        elif text.startswith("/*", i):
            j = text.find("*/", i + 2)
            j = n if j < 0 else j + 2
            out.append("\n" * text.count("\n", i, j))
            i = j
        elif text.startswith('R"', i):
            m = re.match(r'R"([^(]*)\(', text[i:])
            end = text.find(")" + m.group(1) + '"', i) if m else -1
            j = n if end < 0 else end + len(m.group(1)) + 2
            out.append('""' + "\n" * text.count("\n", i, j))
            i = j
        elif c in "\"'":
            j = i + 1
            while j < n and text[j] != c:
                j += 2 if text[j] == "\\" else 1
            out.append(c + c)
            i = j + 1
        else:
            out.append(c)
            i += 1
    return "".join(out)


def functions(path):
    """(name, lines) of each outermost-in-its-scope function body: a '{' after ')' (with
    const/noexcept/override/-> type between) that does not open a namespace/class/lambda
    inside another function."""
    text = strip(path.read_text())
    result, stack = [], []  # stack of (kind, start_line, name)
    line = 1
    for i, c in enumerate(text):
        if c == "\n":
            line += 1
        elif c == "{":
            head = text[max(0, i - 300):i]
            head = head[max(head.rfind(";"), head.rfind("}"), head.rfind("{")) + 1:]
            in_func = any(k == "f" for k, _, _ in stack)
            m = re.search(r"([~\w:]+)\s*\([^()]*(?:\([^()]*\)[^()]*)*\)\s*(?:const|noexcept|override|mutable|final|\s|->\s*[\w:<>,\s*&]+)*$", head)
            if m and not in_func and not re.search(r"\b(if|for|while|switch|catch)\s*\(", head[m.start():]) \
                    and m.group(1) not in ("if", "for", "while", "switch", "catch"):
                stack.append(("f", line, m.group(1)))
            else:
                stack.append(("b", line, ""))
        elif c == "}":
            if stack:
                kind, start, name = stack.pop()
                if kind == "f":
                    result.append((name, line - start + 1, start))
    return result


def python_functions(path):
    """(name, lines, start) of each function and method, decorators left out."""
    tree = ast.parse(path.read_text(), str(path))
    return [(node.name, node.end_lineno - node.lineno + 1, node.lineno)
            for node in ast.walk(tree)
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef))]


def main(argv):
    top = 15
    if len(argv) > 1 and argv[0] == "--top":
        top, argv = int(argv[1]), argv[2:]
    files = sorted(p for d in argv for p in Path(d).rglob("*")
                   if p.suffix in (".cpp", ".hpp", ".py") and "node_modules" not in p.parts)
    sizes = sorted(((len(p.read_text().splitlines()), str(p)) for p in files), reverse=True)
    funcs = sorted(((n, f"{p}:{s} {name}") for p in files
                    for name, n, s in (python_functions(p) if p.suffix == ".py" else functions(p))),
                   reverse=True)
    print("largest files (lines):")
    for n, p in sizes[:top]:
        print(f"  {n:5d}  {p}")
    print("largest functions (lines):")
    for n, f in funcs[:top]:
        print(f"  {n:5d}  {f}")
    bad = [s for s in sizes if s[0] > 600] + [f for f in funcs if f[0] > 120]
    for n, what in bad:  # named even when the top N leaves it out
        print(f"over the limit: {n:5d}  {what}")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
