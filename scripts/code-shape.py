#!/usr/bin/python3
"""Lists the source files over 500 lines and the functions over 80 lines.

A function is a definition that starts at column 0 (the project's style for
free and member functions in .cpp files) and ends at the next line that is a
lone '}' at column 0. Usage: scripts/code-shape.py [FOLDER...] (default: the
library, app and test folders); exits 1 when anything is over.
"""
import pathlib
import re
import sys

MAX_FILE, MAX_FUNCTION = 500, 80
root = pathlib.Path(__file__).resolve().parent.parent
folders = sys.argv[1:] or ["common", "multibody", "surrogate", "synth", "apps", "tests"]
start = re.compile(r"^[A-Za-z_].*\(")
over = []
for folder in folders:
    for path in sorted((root / folder).rglob("*")):
        if path.suffix not in (".cpp", ".hpp"):
            continue
        lines = path.read_text(errors="replace").splitlines()
        name = path.relative_to(root)
        if len(lines) > MAX_FILE:
            over.append(f"{name}: {len(lines)} lines")
        k = 0
        while k < len(lines):
            line = lines[k]
            if start.match(line) and not line.startswith(("namespace", "#", "using", "template <", "TEST_CASE")):
                # the signature may span lines: it ends at a line ending in '{' (a definition) or ';' (a declaration)
                j = k
                while j < len(lines) and not lines[j].rstrip().endswith(("{", ";", "}")):
                    j += 1
                if j < len(lines) and lines[j].rstrip().endswith("{"):
                    end = j + 1
                    while end < len(lines) and lines[end] != "}":
                        end += 1
                    length = end - k + 1
                    if length > MAX_FUNCTION:
                        over.append(f"{name}:{k + 1}: {length}-line function {line.strip()[:60]}")
                    k = end
            k += 1
print("\n".join(over) if over else "no file over 500 lines, no function over 80")
sys.exit(1 if over else 0)
