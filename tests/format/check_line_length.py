#!/usr/bin/env python3
"""Fails, listing file:line:columns, when a source line is longer than .clang-format's limit.

The tree is not reformatted by clang-format as a whole (branches in flight would conflict), so
this check holds the one rule every hand-formatted line can keep: ColumnLimit (read from the
root's .clang-format). Columns are Unicode code points (a tab counts as one, and none is used).

Checked: C and C++ sources and headers (.h .hpp .c .cc .cpp, and the .h.in template) and
Python (.py) under the folders named below. Not checked, because they are not sources written
here: build trees inside the source tree (build*/, a pip build's python/build/), Python's
caches and setuptools metadata (__pycache__/, *.egg-info/); data such as the fuzz corpus and
the regression inputs (.json, .csv, .txt) and the prototype .patch files have none of the
extensions above.

  check_line_length.py <source dir>
"""
import os
import re
import sys

FOLDERS = ["models", "solvers", "toolbox", "tests", "bench", "examples", "validation", "python"]
EXTENSIONS = (".h", ".hpp", ".c", ".cc", ".cpp", ".h.in", ".py")


def skipped_dir(name):
    return name.startswith("build") or name == "__pycache__" or name.endswith(".egg-info") \
        or name.startswith(".")


def column_limit(root):
    with open(os.path.join(root, ".clang-format"), encoding="utf-8") as f:
        match = re.search(r"^ColumnLimit:\s*(\d+)", f.read(), re.M)
    if not match:
        sys.exit(".clang-format has no ColumnLimit")
    return int(match.group(1))


def main():
    root = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else ".")
    limit = column_limit(root)
    long_lines = []
    files = 0
    for folder in FOLDERS:
        for top, dirs, names in os.walk(os.path.join(root, folder)):
            dirs[:] = sorted(d for d in dirs if not skipped_dir(d))
            for name in sorted(names):
                if not name.endswith(EXTENSIONS):
                    continue
                path = os.path.join(top, name)
                files += 1
                with open(path, encoding="utf-8") as f:
                    for number, line in enumerate(f, 1):
                        width = len(line.rstrip("\r\n"))
                        if width > limit:
                            long_lines.append(f"{os.path.relpath(path, root)}:{number}: "
                                              f"{width} columns")
    if files == 0:
        sys.exit(f"no sources found under {root}")
    for entry in long_lines:
        print(entry)
    print(f"{len(long_lines)} lines over {limit} columns in {files} files")
    return 1 if long_lines else 0


if __name__ == "__main__":
    sys.exit(main())
