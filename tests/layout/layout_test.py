#!/usr/bin/python3
"""The module layout of DESIGN.md, checked on the source tree.

Usage: layout_test.py SOURCE_DIR CHECK, CHECK one of:
  dependencies  each module includes headers of the modules below it only
  umbrellas     each module's umbrella header ballistic/M.h includes all its public headers
  functions     no function of the libraries, the program or the Python module is longer than 80 lines
"""
import pathlib
import re
import sys

# Module -> the modules it may use (DESIGN.md's table; core at the bottom).
ALLOWED = {
    "core": set(),
    "stimulus": {"core"},
    "staircase": {"core"},
    "logging": {"core"},
    "analysis": {"core", "stimulus"},
    "display": {"core", "stimulus"},
    "experiment": {"core", "stimulus", "staircase", "logging", "analysis", "display"},
    "server": {"core", "stimulus", "staircase", "logging", "analysis", "experiment"},
}
MAX_FUNCTION_LINES = 80


def sources(root, module):
    d = root / module
    return sorted(p for p in d.rglob("*") if p.suffix in (".h", ".cpp"))


def check_dependencies(root):
    problems = []
    for module, allowed in ALLOWED.items():
        for p in sources(root, module):
            for n, line in enumerate(p.read_text().splitlines(), 1):
                m = re.match(r'\s*#include "ballistic/(\w+)[/.]', line)
                if m and m.group(1) != module and m.group(1) not in allowed:
                    problems.append(f"{p.relative_to(root)}:{n}: {module} includes {m.group(1)} ({line.strip()})")
    return problems


def check_umbrellas(root):
    problems = []
    for module in ALLOWED:
        inc = root / module / "include" / "ballistic"
        umbrella = inc / f"{module}.h"
        if not umbrella.exists():
            problems.append(f"{umbrella.relative_to(root)}: missing")
            continue
        text = umbrella.read_text()
        if f"ballistic::{module}" not in text.split("#pragma once")[0]:
            problems.append(f"{umbrella.relative_to(root)}: its top comment does not name ballistic::{module}")
        for h in sorted((inc / module).glob("*.h")):
            if f'#include "ballistic/{module}/{h.name}"' not in text:
                problems.append(f"{umbrella.relative_to(root)}: does not include ballistic/{module}/{h.name}")
    return problems


def strip(src):
    src = re.sub(r'R"\((.*?)\)"', lambda m: '""' + "\n" * m.group(1).count("\n"), src, flags=re.S)
    src = re.sub(r"//[^\n]*", "", src)
    src = re.sub(r'"(\\.|[^"\\\n])*"', '""', src)
    return re.sub(r"'(\\.|[^'\\\n])'", "''", src)


FUNCTION_HEADER = re.compile(r"\)\s*(const)?\s*(noexcept)?\s*(override)?\s*(->[^{]*)?\s*(:[^{;]*)?$")
CONTROL = re.compile(r"\b(if|for|while|switch|catch)\s*\(")


def function_lengths(path):
    """(lines, first line, header) of every function body outside another function's body."""
    s = strip(path.read_text())
    stack, found, header_start, line = [], [], 0, 1
    for i, c in enumerate(s):
        if c == "\n":
            line += 1
        elif c == "{":
            header = s[header_start:i].strip()
            last = header.split("\n")[-1] if header else ""
            inside = any(kind == "f" for kind, _, _ in stack)
            is_function = not inside and FUNCTION_HEADER.search(header) and not CONTROL.search(last)
            stack.append(("f" if is_function else "o", line, last[:90]))
            header_start = i + 1
        elif c == "}":
            if stack:
                kind, start, name = stack.pop()
                if kind == "f":
                    found.append((line - start + 1, start, name))
            header_start = i + 1
        elif c == ";":
            header_start = i + 1
    return found


def check_functions(root):
    problems = []
    for module in [*ALLOWED, "python"]:  # the libraries, the program and the Python module
        for p in sources(root, module):
            for n, start, name in function_lengths(p):
                if n > MAX_FUNCTION_LINES:
                    problems.append(f"{p.relative_to(root)}:{start}: {n} lines (at most {MAX_FUNCTION_LINES}): {name}")
    return problems


def main():
    root, check = pathlib.Path(sys.argv[1]), sys.argv[2]
    problems = {"dependencies": check_dependencies, "umbrellas": check_umbrellas, "functions": check_functions}[check](root)
    for p in problems:
        print(p)
    print(f"layout {check}: {len(problems)} problem(s)")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
