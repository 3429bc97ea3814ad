#!/usr/bin/env bash
# The end-to-end run, before and after: `plume-cli run SCENE` by two builds one after the other
# on the same machine (docs/benchmarks.md, "The end-to-end run"), with each run's wall time,
# peak memory, stage seconds and the feature stages, and the ratios side by side.
#
# Usage: bench/bench_run.sh BEFORE_CLI AFTER_CLI [SCENE] [-- extra run options]
#   e.g. bench/bench_run.sh /tmp/old/build/app/plume-cli build/app/plume-cli builtin:rising-smoke
# The scene is opened once first (a builtin's simulation is cached), so neither run pays for it.
# Output folders: ${PLUME_BENCH_DIR:-/tmp/plume-bench-run}/{before,after}.
set -euo pipefail
before=$1
after=$2
scene=${3:-builtin:rising-smoke}
shift $(($# < 3 ? $# : 3))
[[ ${1:-} == -- ]] && shift
root=${PLUME_BENCH_DIR:-/tmp/plume-bench-run}
mkdir -p "$root"
"$after" info "$scene" -q > /dev/null
for which in before after; do
  bin=${!which}
  rm -rf "${root:?}/$which"
  /usr/bin/time -f "%e %M" -o "$root/$which.time" "$bin" run "$scene" -q --out "$root/$which" "$@" > "$root/$which.log" 2>&1
done
/usr/bin/python3 - "$root" <<'EOF'
import json, sys
root = sys.argv[1]
rows = {}
for which in ("before", "after"):
    wall, peak_kb = open(f"{root}/{which}.time").read().split()
    run = json.load(open(f"{root}/{which}/run.json"))
    r = {"wall s": float(wall), "peak MB": int(peak_kb) / 1024}
    for s in run["stages"]:
        r[f"{s['stage']} s"] = s["seconds"]
        if s["stage"] == "render":
            for k, v in s["details"]["seconds"].items():
                if k != "per_frame":
                    r[f"  render: {k} s"] = v
            for k, v in s["details"].get("features", {}).get("stage_seconds", {}).items():
                r[f"    features: {k} s"] = v
    rows[which] = r
keys = list(dict.fromkeys(list(rows["before"]) + list(rows["after"])))
print(f"{'measure':<36} {'before':>10} {'after':>10} {'after/before':>13}")
for k in keys:
    b, a = rows["before"].get(k), rows["after"].get(k)
    fmt = lambda v: f"{'—':>10}" if v is None else f"{v:10.1f}"
    ratio = f"{a / b:13.2f}" if a is not None and b else f"{'—':>13}"
    print(f"{k:<36} {fmt(b)} {fmt(a)} {ratio}")
EOF
