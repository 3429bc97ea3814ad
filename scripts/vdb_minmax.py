#!/usr/bin/python3
"""Print per-grid value ranges of a VDB file as JSON, using Debian's python3-openvdb.

Run with /usr/bin/python3 (the system interpreter that has the binding), not a virtualenv:

    /usr/bin/python3 scripts/vdb_minmax.py FILE.vdb

Output: {grid: {"type", "active", "min", "max", ...}}. "min"/"max" are what grid.evalMinMax()
returns. For scalar grids that is the minimum and maximum active value. For vector grids
OpenVDB's evalMinMax keeps a running value that is replaced only when a new value is smaller
(larger) in every component at once, so the pair it returns is order-dependent; each vector
grid therefore also gets "component_min"/"component_max" (per-component extremes over the
active values) and "length_min"/"length_max" (extremes of the vector length), computed by
iterating the active values. Exit code 2 when the binding cannot be imported, 3 on a bad file.
"""
import json
import math
import sys

try:
    import openvdb as vdb
except ImportError:
    try:
        import pyopenvdb as vdb
    except ImportError:
        print("vdb_minmax.py: neither 'openvdb' nor 'pyopenvdb' can be imported", file=sys.stderr)
        sys.exit(2)


def as_json_value(v):
    if isinstance(v, (tuple, list)):
        return [float(x) for x in v]
    return float(v)


def vector_extremes(grid):
    cmin = [math.inf] * 3
    cmax = [-math.inf] * 3
    lmin, lmax = math.inf, -math.inf
    for item in grid.citerOnValues():
        v = item["value"]
        for c in range(3):
            cmin[c] = min(cmin[c], v[c])
            cmax[c] = max(cmax[c], v[c])
        length = math.sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2])
        lmin = min(lmin, length)
        lmax = max(lmax, length)
    if lmin > lmax:
        return {}
    return {"component_min": cmin, "component_max": cmax, "length_min": lmin, "length_max": lmax}


def main():
    if len(sys.argv) != 2:
        print("usage: vdb_minmax.py FILE.vdb", file=sys.stderr)
        return 2
    try:
        grids, _ = vdb.readAll(sys.argv[1])
    except Exception as e:  # the binding raises plain RuntimeError/IOError for bad files
        print(f"vdb_minmax.py: cannot read {sys.argv[1]}: {e}", file=sys.stderr)
        return 3
    out = {}
    for grid in grids:
        lo, hi = grid.evalMinMax()
        entry = {
            "type": grid.valueTypeName,
            "active": int(grid.activeVoxelCount()),
            "min": as_json_value(lo),
            "max": as_json_value(hi),
        }
        if isinstance(lo, (tuple, list)):
            entry.update(vector_extremes(grid))
        out[grid.name] = entry
    json.dump(out, sys.stdout, indent=1, sort_keys=True)
    sys.stdout.write("\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
