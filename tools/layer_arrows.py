#!/usr/bin/python3
"""Lists the folder -> folder #include arrows inside a library and the ones that run back up.

The layer order is the one the library's CMakeLists.txt builds its areas in (the
`foreach(area ...)` line of stabilizer/core/CMakeLists.txt, the order docs/architecture.md
states); files directly under src/ or include/dvs/<lib>/ (quaternion.hpp) sit below every area.
An arrow A -> B exists when a file of area A (src/A/... or include/dvs/<lib>/A/...) includes a
file of area B ("dvs/<lib>/B/..." or a relative "../B/..."); it runs up when B comes after A.

usage: tools/layer_arrows.py [LIBRARY_DIR]   (default: stabilizer/core)
Prints every arrow (the files behind the ones that run up), the count of #include lines behind
the upward arrows, and last "up: N", the number of folder -> folder arrows that run up.
Exit status: 0.
"""

import os
import re
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
INCLUDE = re.compile(r'^\s*#\s*include\s*"([^"]+)"')
BELOW_ALL = "(top level)"


def layer_order(lib_dir):
    with open(os.path.join(lib_dir, "CMakeLists.txt"), encoding="utf-8") as f:
        match = re.search(r"foreach\s*\(\s*area\s+([^)]*)\)", f.read())
    if not match:
        sys.exit(f"{lib_dir}/CMakeLists.txt: no foreach(area ...) line giving the layer order")
    return [BELOW_ALL] + match.group(1).split()


def area_of(parts):
    """The area of a path given as components below src/ or include/dvs/<lib>/."""
    return parts[0] if len(parts) > 1 else BELOW_ALL


def source_files(lib_dir, lib_name):
    for base, prefix in ((os.path.join(lib_dir, "src"), "src"),
                         (os.path.join(lib_dir, "include", "dvs", lib_name), "include")):
        for folder, _, names in os.walk(base):
            for name in sorted(names):
                if name.endswith((".cpp", ".hpp", ".h", ".inc")):
                    path = os.path.join(folder, name)
                    yield path, os.path.relpath(path, base).split(os.sep)


def included_area(include, file_parts, lib_name):
    prefix = f"dvs/{lib_name}/"
    if include.startswith(prefix):
        return area_of(include[len(prefix):].split("/"))
    if "/" not in include and not include.startswith("dvs"):
        return area_of(file_parts)  # same folder
    if include.startswith("../"):
        # relative to the including file's folder, below src/ or include/dvs/<lib>/
        joined = os.path.normpath(os.path.join(*file_parts[:-1], include)).split(os.sep)
        return area_of(joined)
    return None  # another library's header


def main():
    lib_dir = os.path.join(ROOT, sys.argv[1] if len(sys.argv) > 1 else "stabilizer/core")
    lib_name = os.path.basename(os.path.normpath(lib_dir))
    order = layer_order(lib_dir)
    rank = {area: i for i, area in enumerate(order)}
    arrows = {}
    for path, parts in source_files(lib_dir, lib_name):
        source = area_of(parts)
        with open(path, encoding="utf-8") as f:
            for line in f:
                m = INCLUDE.match(line)
                if not m:
                    continue
                target = included_area(m.group(1), parts, lib_name)
                if target is None or target == source:
                    continue
                arrows.setdefault((source, target), []).append(os.path.relpath(path, ROOT))
    print("layer order (bottom first): " + " ".join(order))
    unknown = sorted({a for edge in arrows for a in edge if a not in rank})
    if unknown:
        print("areas missing from the CMake order: " + " ".join(unknown))
    up = 0
    for (source, target), files in sorted(arrows.items(),
                                          key=lambda e: (rank.get(e[0][0], 99), e[0][1])):
        runs_up = rank.get(target, 99) > rank.get(source, 99)
        up += runs_up
        print(f"{'UP  ' if runs_up else '    '}{source} -> {target}"
              f"{'  (' + ', '.join(sorted(set(files))) + ')' if runs_up else ''}")
    up_lines = sum(len(files) for (source, target), files in arrows.items()
                   if rank.get(target, 99) > rank.get(source, 99))
    print(f"arrows: {len(arrows)} folder -> folder, "
          f"{sum(len(f) for f in arrows.values())} #include lines")
    print(f"up #include lines: {up_lines}")
    print(f"up: {up}")


if __name__ == "__main__":
    main()
