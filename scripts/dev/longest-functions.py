#!/usr/bin/env python3
"""longest-functions.py [DIR ...] [--top N] [--max LINES]

Lists the longest function bodies of the project's C++ sources (default: core/ geometry/
catalyst/ app/ gui/), longest first, as `lines  file:line  name`. A function is a brace
block opened at namespace or class scope after a parameter list; its length runs from
the line of its name to its closing brace. Lambdas and local classes count towards the
function that holds them. With --max, exits 1 when a function is longer (for CI).

The parser strips comments, strings and character literals, then follows the braces; it
is made for this code base's style (clang-format, one definition per block), not for
every C++ program.
"""
import argparse
import os
import re
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
DEFAULT_DIRS = ["core", "geometry", "catalyst", "app", "gui"]
# a block that holds definitions: a namespace or a class body (an enum's braces hold none)
SCOPE_HEAD = re.compile(r"^\s*(inline\s+)?(namespace|class|struct|union)\b")
CONTROL_WORDS = re.compile(r"\b(if|for|while|switch|catch|do|else|try)\s*(\(|$)")


def strip(text):
    """Comments, strings and character literals blanked out, newlines kept."""
    out, i, n = [], 0, len(text)
    while i < n:
        c = text[i]
        if text.startswith("//", i):
            j = text.find("\n", i)
            i = n if j < 0 else j
        elif text.startswith("/*", i):
            j = text.find("*/", i + 2)
            j = n if j < 0 else j + 2
            out.append("\n" * text.count("\n", i, j))
            i = j
        elif c == 'R' and text.startswith('R"', i):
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
    # preprocessor lines (with their continuations) are no part of a header
    return re.sub(r"^[ \t]*#(?:[^\n]*\\\n)*[^\n]*", "", "".join(out), flags=re.M)


def without_template_head(header):
    """The header without its leading template parameter lists (whose default arguments
    would read as an initialiser)."""
    while True:
        m = re.match(r"\s*template\s*<", header)
        if not m:
            return header
        depth, k = 1, m.end()
        while k < len(header) and depth:
            depth += {"<": 1, ">": -1}.get(header[k], 0)
            k += 1
        header = header[k:]


def function_name(header):
    """The qualified name before the parameter list of a definition's header, or None."""
    depth, end = 0, None
    for k, ch in enumerate(header):
        if ch == "(":
            if depth == 0 and end is None:
                end = k
            depth += 1
        elif ch == ")":
            depth -= 1
    if end is None:
        return None
    qualified = re.search(r"((?:\w+(?:<[^<>]*>)?::)*(?:operator\s*\S+|~?\w+))\s*$", header[:end])
    return qualified.group(1) if qualified else None


def functions(path):
    text = strip(open(path, encoding="utf-8").read())
    stack = []  # per open brace: "scope", "function" or "other"
    header_start, results = 0, []
    line_of = lambda pos: text.count("\n", 0, pos) + 1
    func_open = None
    i = 0
    while i < len(text):
        ch = text[i]
        if ch == "{":
            if all(kind == "scope" for kind in stack):
                header = text[header_start:i]
                flat = " ".join(header.split())
                flat = re.sub(r"__attribute__\s*\(\((?:[^()]|\([^()]*\))*\)\)\s*", "", flat)
                flat = without_template_head(re.sub(r"\[\[[^\]]*\]\]\s*", "", flat))
                name = function_name(flat)
                before = flat.rstrip()
                in_init_list = re.search(r"\)\s*(const\s*)?(noexcept\s*)?:(?!:)", flat) is not None
                if SCOPE_HEAD.search(flat) and not re.search(r"=\s*$", before):
                    kind = "scope"
                elif name and not CONTROL_WORDS.search(flat) and not re.search(r"=\s*[^=]*$", flat.split("(")[0]) \
                        and not (in_init_list and re.search(r"\w$", before)):
                    kind = "function"
                    func_open = (name, header_start + len(header) - len(header.lstrip()))
                elif in_init_list and re.search(r"\w$", before):
                    kind = "init"  # a brace initialiser in a constructor's list: part of the header
                elif flat.startswith('extern ""') or flat == "":
                    kind = "scope"
                else:
                    kind = "other"
            else:
                kind = "other"
            stack.append(kind)
            if kind == "scope":
                header_start = i + 1
        elif ch == "}":
            kind = stack.pop() if stack else "scope"
            if kind == "function" and func_open:
                name, start = func_open
                results.append((line_of(i) - line_of(start) + 1, line_of(start), name))
                func_open = None
            if kind != "init" and all(k == "scope" for k in stack):
                header_start = i + 1
        elif ch == ";" and all(kind == "scope" for kind in stack):
            header_start = i + 1
        i += 1
    return results


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("dirs", nargs="*", default=DEFAULT_DIRS)
    ap.add_argument("--top", type=int, default=25)
    ap.add_argument("--max", type=int, help="exit 1 if a function is longer than this")
    args = ap.parse_args()
    found = []
    for d in args.dirs:
        for base, _, files in os.walk(os.path.join(ROOT, d)):
            for f in sorted(files):
                if f.endswith((".cpp", ".hpp", ".h", ".cc")):
                    path = os.path.join(base, f)
                    for length, line, name in functions(path):
                        found.append((length, os.path.relpath(path, ROOT), line, name))
    found.sort(key=lambda r: (-r[0], r[1], r[2]))
    for length, path, line, name in found[: args.top]:
        print("%5d  %s:%d  %s" % (length, path, line, name))
    print("%d functions; longest %d lines" % (len(found), found[0][0] if found else 0))
    if args.max is not None:
        over = [r for r in found if r[0] > args.max]
        if over:
            print("%d longer than %d lines" % (len(over), args.max))
            sys.exit(1)


if __name__ == "__main__":
    main()
