#!/usr/bin/python3
"""Lists the C++ functions longer than a limit (default 150 lines) under the given folders.

A brace-counting heuristic, not a parser: comments, string and character literals are blanked,
then every `{` is classified by the text before it (since the previous `;`, `{` or `}`): a
namespace, a class/struct/union/enum, or, when that text ends in a parameter list (optionally
followed by const, noexcept, override, a trailing return type or a constructor's initializer
list), a function. Lambdas and blocks inside a function count towards it. A function's length
runs from the first line of its signature to its closing brace, as an editor shows it.

usage: tools/long_functions.py [--limit N] [PATH ...]   (default: engine stabilizer/core)
Exit status: 0; the last line is "over N: COUNT".
"""

import argparse
import os
import re

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SCOPE = re.compile(r"\b(namespace|class|struct|union|enum)\b")
CONTROL = re.compile(r"^\s*(if|for|while|switch|catch|do|else|try|return)\b")


def blank_comments_and_literals(text):
    out, i, n = [], 0, len(text)
    while i < n:
        c = text[i]
        if text.startswith("//", i):
            j = text.find("\n", i)
            j = n if j < 0 else j
            out.append(" " * (j - i))
            i = j
        elif text.startswith("/*", i):
            j = text.find("*/", i + 2)
            j = n if j < 0 else j + 2
            out.append(re.sub(r"[^\n]", " ", text[i:j]))
            i = j
        elif text.startswith('R"', i) and (i == 0 or not (text[i - 1].isalnum() or text[i - 1] == "_")):
            m = re.match(r'R"([^(\s]*)\(', text[i:])
            end = text.find(")" + m.group(1) + '"', i) if m else -1
            j = n if end < 0 else end + len(m.group(1)) + 2
            out.append(re.sub(r"[^\n]", " ", text[i:j]))
            i = j
        elif c in "\"'":
            if c == "'" and i > 0 and text[i - 1].isalnum():  # digit separator 1'000
                out.append(c)
                i += 1
                continue
            j = i + 1
            while j < n and text[j] != c and text[j] != "\n":
                j += 2 if text[j] == "\\" else 1
            out.append(c + " " * (min(j, n) - i - 1) + (c if j < n else ""))
            i = j + 1
        else:
            out.append(c)
            i += 1
    return "".join(out)


def is_function_header(header):
    h = " ".join(header.split())
    if not h or CONTROL.match(h) or SCOPE.search(h.split("(")[0]):
        return False
    if h.startswith("#") or h.endswith("=") or h.endswith(","):
        return False
    # a constructor's initializer list: "X::X(...) : a_(..), b_{..}" -- keep what precedes " : "
    h = re.split(r"\)\s*:(?!:)", h, maxsplit=1)[0] + ")" if re.search(r"\)\s*:(?!:)", h) else h
    h = re.sub(r"\s*->\s*[\w:<>,\s*&]+$", "", h)  # trailing return type
    h = re.sub(r"(\s+(const|noexcept|override|final|mutable|&|&&))+\s*$", "", h)
    return h.endswith(")") and re.search(r"[\w>\]~=]\s*\(", h) is not None


def functions_in(path):
    with open(path, encoding="utf-8", errors="replace") as f:
        text = blank_comments_and_literals(f.read())
    stack, header, header_line, line = [], "", None, 1
    for c in text:
        if c == "\n":
            line += 1
        if c == "{":
            if "function" in (kind for kind, _, _ in stack):
                kind = "block"
            elif SCOPE.search(header.split("(")[0]) and not is_function_header(header):
                kind = "scope"
            elif is_function_header(header):
                kind = "function"
            else:
                kind = "block"
            stack.append((kind, header_line or line, " ".join(header.split())))
            header, header_line = "", None
        elif c == "}":
            if stack:
                kind, start, name = stack.pop()
                if kind == "function":
                    yield start, line, name
            header, header_line = "", None
        elif c == ";":
            header, header_line = "", None
        else:
            if header_line is None and not c.isspace():
                header_line = line
            header += c


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--limit", type=int, default=150)
    parser.add_argument("paths", nargs="*", default=["engine", "stabilizer/core"])
    args = parser.parse_args()
    found = []
    for top in args.paths:
        for folder, _, names in os.walk(os.path.join(ROOT, top)):
            for name in sorted(names):
                if name.endswith((".cpp", ".hpp", ".h", ".inc", ".cc")):
                    path = os.path.join(folder, name)
                    for start, end, header in functions_in(path):
                        if end - start + 1 > args.limit:
                            found.append((end - start + 1, os.path.relpath(path, ROOT), start,
                                          re.sub(r"\s*\(.*", "", header)))
    for length, path, start, name in sorted(found, key=lambda f: (f[1], f[2])):
        print(f"{length:5d}  {path}:{start}  {name.split()[-1] if name.split() else name}")
    print(f"over {args.limit}: {len(found)}")


if __name__ == "__main__":
    main()
