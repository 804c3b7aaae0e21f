#!/usr/bin/env bash
# The folders are layers: no folder of include/hyfrac and source/ includes,
# directly or through others, a folder that includes it back. Prints each
# cycle found and fails on any.
# usage: include_layering.sh SOURCE_DIR
set -euo pipefail
root="$1"
python3 - "$root" <<'PY'
import os, re, sys
root = sys.argv[1]
edges = {}
for top in ("include/hyfrac", "source"):
    base = os.path.join(root, top)
    for folder in sorted(os.listdir(base)):
        path = os.path.join(base, folder)
        if not os.path.isdir(path):
            continue
        for dirpath, _, files in os.walk(path):
            for f in files:
                text = open(os.path.join(dirpath, f), errors="replace").read()
                for used in re.findall(r"#include <hyfrac/([a-z_]+)/", text):
                    if used != folder:
                        edges.setdefault(folder, set()).add(used)
def reachable(a):
    seen, todo = set(), [a]
    while todo:
        for n in edges.get(todo.pop(), ()):
            if n not in seen:
                seen.add(n)
                todo.append(n)
    return seen
folders = set(edges) | {n for v in edges.values() for n in v}
groups = set()
for a in folders:
    group = frozenset(b for b in reachable(a) if a in reachable(b))
    if group:
        groups.add(group)
for g in sorted(groups, key=sorted):
    print(" <-> ".join(sorted(g)))
if groups:
    print("FAILED: folders that include each other (a cycle of layers)")
    sys.exit(1)
print("layers: no include cycle between folders")
PY
