#!/usr/bin/python3
"""The floors of the code (README, "Where each piece lives"): each room includes only the rooms
below it, the two front ends (tools/, python/) do not know each other, and no two files of a
room include each other, even through others. Prints one line per breach and exits 1 on any."""
import pathlib
import re
import subprocess
import sys

# A room and the rooms it may include ("granmod/<name>/..."); the DEM's headers live under dem/.
BELOW = {
    "base": {"base"},
    "io": {"base", "io"},
    "theory": {"base", "theory"},
    "stats": {"base", "theory", "stats"},
    "dem_verify": {"base", "io", "theory", "stats", "dem"},
    "interop": {"base", "io", "theory", "stats", "dem", "interop"},
    "workflows": {"base", "io", "theory", "stats", "dem", "interop", "workflows"},
}
FRONT_ENDS = {"tools": "python", "python": "tools"}
INCLUDE = re.compile(r'^#include "([^"]+)"', re.M)


def sources(root, room):
    listed = subprocess.run(["git", "-C", root, "ls-files", "--", room], capture_output=True, text=True, check=True)
    return [root / name for name in listed.stdout.split() if name.endswith((".cpp", ".hpp"))]


def includes(path):
    return INCLUDE.findall(path.read_text(errors="replace"))


def floor_breaches(root):
    for room, allowed in BELOW.items():
        for path in sources(root, room):
            for name in includes(path):
                parts = name.split("/")
                if parts[0] == "granmod" and len(parts) > 2 and parts[1] not in allowed:
                    yield f"{path.relative_to(root)} ({room}) includes {name}, a room above it"
    for room, other in FRONT_ENDS.items():
        other_files = {p.name for p in sources(root, other)}
        for path in sources(root, room):
            for name in includes(path):
                if "/" not in name and name in other_files and not (path.parent / name).exists():
                    yield f"{path.relative_to(root)} ({room}) includes {other}'s {name}"
        cmake = root / room / "CMakeLists.txt"
        for target in ("granmod_cli_common",) if room == "python" else ("granmod_python",):
            if cmake.exists() and re.search(r"target_link_libraries\([^)]*\b" + target + r"\b", cmake.read_text()):
                yield f"{cmake.relative_to(root)} links {target}"


def include_cycles(root, room):
    """Cycles among a room's files, by the quoted includes that resolve inside the room."""
    files = {p.resolve() for p in sources(root, room)}
    graph = {}
    for path in files:
        targets = set()
        for name in includes(path):
            for base in (path.parent, *(root / room / "include", root / room / "src")):
                candidate = (base / name).resolve()
                if candidate in files:
                    targets.add(candidate)
                    break
        graph[path] = targets
    state, stack = {}, []

    def visit(node):
        state[node] = "open"
        stack.append(node)
        for target in sorted(graph[node]):
            if state.get(target) == "open":
                loop = stack[stack.index(target):] + [target]
                yield " -> ".join(str(p.relative_to(root.resolve())) for p in loop)
            elif target not in state:
                yield from visit(target)
        stack.pop()
        state[node] = "done"

    for node in sorted(graph):
        if node not in state:
            yield from visit(node)


def main():
    root = pathlib.Path(sys.argv[1])
    breaches = list(floor_breaches(root))
    for room in (*BELOW, *FRONT_ENDS):
        breaches += [f"{room} includes in a circle: {loop}" for loop in include_cycles(root, room)]
    for breach in breaches:
        print(breach)
    print(f"floors: {len(breaches)} breaches")
    return 1 if breaches else 0


if __name__ == "__main__":
    sys.exit(main())
