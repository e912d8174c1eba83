#!/usr/bin/python3
"""The longest function bodies of the project's C++ (issue 23's measure): a brace-matching count
of every block at namespace scope whose opening line reads like a function (it has a parameter
list), from its opening line to its closing brace, lambdas inside it included.

    /usr/bin/python3 bench/function_lengths.py [COUNT=10]     (run in the repository)
"""
import re
import subprocess
import sys


def function_lengths(path):
    lengths = []
    stack = []  # (is_namespace_or_type, first line, its text)
    for number, line in enumerate(open(path, encoding="utf-8").read().split("\n")):
        code = re.sub(r"//.*", "", line)
        code = re.sub(r'"(\\.|[^"\\])*"', '""', code)
        code = re.sub(r"'(\\.|[^'\\])*'", "''", code)
        for ch in code:
            if ch == "{":
                scope = bool(re.match(r"\s*(namespace|extern|struct|class|enum|union)\b", line))
                stack.append((scope, number, line.strip()))
            elif ch == "}" and stack:
                scope, first, text = stack.pop()
                if not scope and all(s for s, _, _ in stack) and ("(" in text or ")" in text):
                    lengths.append((number - first + 1, path, first + 1, text[:70]))
    return lengths


files = subprocess.run(["git", "ls-files", "*.cpp", "*.hpp"], capture_output=True, text=True, check=True).stdout.split()
count = int(sys.argv[1]) if len(sys.argv) > 1 else 10
for length, path, line, text in sorted((l for f in files for l in function_lengths(f)), reverse=True)[:count]:
    print(f"{length:5d}  {path}:{line}  {text}")
