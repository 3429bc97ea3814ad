#!/usr/bin/env bash
# Runs a corpus of damaged VDB files (scripts/corrupt_corpus.py) through `plume-cli features` and
# reports how each one ended.
#
# Usage: scripts/corrupt-run.sh [--cli PATH (default build/app/plume-cli)]
#          [--corpus DIR (default: generate the full corpus into $TMPDIR/plume-corrupt)]
#          [--out DIR (default $TMPDIR/plume-corrupt-run)] [--jobs J (default 1)]
#
# Each case gets a scene (plume-cli import of its shared scene, the volume's "files" replaced by
# the damaged file's absolute path, so every frame reads that one file) and one run of
#   timeout --foreground -s KILL 10 plume-cli --memory-limit 2G -q features scene.json --frames F:F ...
# under /usr/bin/time. The reference is the same run on the undamaged file, once per (scene,
# frame). Classes: exit3 (error with a message), exit0-identical (outputs equal the reference's;
# EXR capDate and JSON timings ignored), exit0-warned (outputs differ and stderr has a warning,
# new against the reference, naming the damaged file), exit0-valid (outputs differ, the case is a
# valid VDB of another frame), exit0-leafvalues (a flip in a leaf's stored values: outputs differ
# without a warning — a valid value the format keeps no checksum of; listed, not a failure, and
# test_vdb checks the damage stays in that one leaf); failures: exit0-silent, timeout, crash, exit4, exit3-nomsg,
# other-exit, not-run (the binary could not be started). A message line over 600 characters or
# with non-printable bytes is a failure too.
# Writes OUT/results.tsv and prints a summary; exit 1 when anything failed.
set -euo pipefail
cd "$(dirname "$0")/.."

CLI=build/app/plume-cli
CORPUS=""
OUT="${TMPDIR:-/tmp}/plume-corrupt-run"
JOBS=1
LIMIT_S=10
PY=/usr/bin/python3
# A small, fast feature run: draft quality at 64 pixels wide (about a second per case).
# (A string, not an array: it has to reach the exported functions that xargs runs.)
FEATURE_OPTS="--quality draft --width 64"

usage() { sed -n '2,22p' "$0" | sed 's/^# \{0,1\}//'; exit 2; }

while [[ $# -gt 0 ]]; do
  case "$1" in
    --cli) CLI="$2"; shift 2 ;;
    --corpus) CORPUS="$2"; shift 2 ;;
    --out) OUT="$2"; shift 2 ;;
    --jobs) JOBS="$2"; shift 2 ;;
    -h|--help) usage ;;
    *) echo "corrupt-run.sh: unknown argument '$1'" >&2; usage ;;
  esac
done
CLI="$(realpath "$CLI")"
[[ -x "$CLI" ]] || { echo "corrupt-run.sh: no plume-cli at $CLI" >&2; exit 2; }
# Worker threads per run, so that the parallel jobs share the cores instead of fighting for them.
THREADS=$(( $(nproc) / JOBS )); (( THREADS >= 1 )) || THREADS=1

# Python helpers: scene files, output comparison, message checks, the summary.
write_helper() {
  cat >"$OUT/helper.py" <<'PY'
import json, os, re, statistics, sys
cmd, args = sys.argv[1], sys.argv[2:]

def lines(path):  # stderr lines as bytes
    with open(path, "rb") as f:
        return f.read().splitlines()

def show(b):  # one message line, printable and at most 300 characters, for the TSV
    s = b.decode("utf-8", "backslashreplace").replace("\t", " ")
    s = "".join(c if c.isprintable() else f"\\x{ord(c):02x}" for c in s)
    return s[:300] + ("..." if len(s) > 300 else "")

def exr_body(path):  # the EXR's bytes with the capDate attribute's value blanked
    data = bytearray(open(path, "rb").read())
    m = re.search(rb"capDate\0string\0(....)", data[:4096], re.S)
    if m:
        n = int.from_bytes(m.group(1), "little")
        data[m.end():m.end() + n] = b"\0" * n
    return bytes(data)

def json_body(path):  # a sidecar without its timings (keys ending in _s)
    def strip(v):
        if isinstance(v, dict):
            return {k: strip(x) for k, x in v.items() if not k.endswith("_s") and k != "seconds"}
        return [strip(x) for x in v] if isinstance(v, list) else v
    return strip(json.load(open(path)))

if cmd == "scene":  # IMPORTED VDB OUT SOURCE: the imported scene reading one VDB file for every frame
    scene = json.load(open(args[0]))
    scene["volume"]["files"] = os.path.abspath(args[1])
    # Surface meshes: import writes them relative to the imported scene's folder; the scene
    # written here lies elsewhere, so make them absolute.
    base = os.path.dirname(os.path.abspath(args[0]))
    for s in scene.get("surfaces", []):
        if "obj" in s and not os.path.isabs(s["obj"]):
            s["obj"] = os.path.normpath(os.path.join(base, s["obj"]))
    json.dump(scene, open(args[2], "w"), indent=1)
elif cmd == "cases":  # MANIFEST: one tab-separated line per case
    for c in json.load(open(args[0])):
        print("\t".join(str(c.get(k, "")) for k in
                        ("name", "scene", "frame", "region", "kind", "file", "source", "valid_vdb")))
elif cmd == "same":  # REF_OUT OUT: exit 0 when every output file has the reference's content
    a, b = sorted(os.listdir(args[0])), sorted(os.listdir(args[1]))
    if a != b:
        sys.exit(1)
    for n in a:
        p, q = os.path.join(args[0], n), os.path.join(args[1], n)
        load = exr_body if n.endswith(".exr") else json_body if n.endswith(".json") else \
            (lambda x: open(x, "rb").read())
        if load(p) != load(q):
            sys.exit(1)
elif cmd == "message":  # REF_ERR REF_VDB ERR VDB: the first error line or new warning naming VDB
    ref = {l.replace(args[1].encode(), b"<FILE>") for l in lines(args[0])}
    err = [l for l in lines(args[2]) if l.strip()]
    new = [l for l in err if l.replace(args[3].encode(), b"<FILE>") not in ref]
    warned = [l for l in new if b"warning" in l.lower() and args[3].encode() in l]
    errors = [l for l in new if b"warning" not in l.lower()]
    first = warned[0] if warned else errors[0] if errors else new[0] if new else b""
    flags = []
    if any(len(l.decode("utf-8", "replace")) > 600 for l in err):
        flags.append("long")
    if any(not l.decode("utf-8", "replace").isprintable() for l in err):
        flags.append("nonprint")
    if errors and args[3].encode() not in b"\n".join(errors) and \
            os.path.basename(args[3]).encode() not in b"\n".join(errors):
        flags.append("nopath")
    print("warned" if warned else "plain", ",".join(flags) or "-", show(first) or "-", sep="\t")
elif cmd == "summary":  # RESULTS: counts per class and region, times, memory, failures
    rows = [l.rstrip("\n").split("\t") for l in open(args[0])][1:]
    good = {"exit3", "exit0-identical", "exit0-warned", "exit0-valid", "exit0-leafvalues"}
    classes = sorted({r[6] for r in rows})
    regions = ["header", "descriptor", "grid-meta", "topology", "data"]
    print(f"{'class':16s}" + "".join(f"{x:>11s}" for x in regions + ["all"]))
    for c in classes:
        n = [sum(1 for r in rows if r[6] == c and r[1] == g) for g in regions]
        print(f"{c:16s}" + "".join(f"{x:>11d}" for x in n + [sum(n)]))
    kinds = sorted({r[2] for r in rows})
    print("per kind: " + ", ".join(f"{k} " + "/".join(f"{c} {sum(1 for r in rows if r[2] == k and r[6] == c)}"
          for c in classes if any(r[2] == k and r[6] == c for r in rows)) for k in kinds))
    secs, mem = [float(r[4]) for r in rows], [float(r[5]) for r in rows]
    print(f"cases {len(rows)}; seconds max {max(secs):.2f}, median {statistics.median(secs):.2f}; "
          f"peak memory max {max(mem):.0f} MB")
    bad = [r for r in rows if r[6] not in good or r[7] not in ("-", "nopath")]
    print(f"failures: {len(bad)}")
    for r in bad:
        print(f"  {r[0]} [{r[6]}, exit {r[3]}, {r[4]} s, flags {r[7]}]: {r[8]}")
    nopath = [r[0] for r in rows if "nopath" in r[7]]
    if nopath:
        print(f"errors not naming the damaged file (not counted as failures): {len(nopath)}: "
              + " ".join(nopath))
    sys.exit(1 if bad else 0)
PY
}

# run_features DIR FRAME: features of DIR/scene.json into DIR/out, killed after LIMIT_S seconds;
# leaves DIR/stdout, DIR/stderr, DIR/rc and DIR/time ("seconds peak-KB"). Exit 126/127 means the
# binary could not be started (e.g. it is being relinked): retried after a pause, 5 tries.
run_features() {
  local dir="$1" frame="$2" rc try
  for try in 1 2 3 4 5; do
    rc=0
    rm -rf "$dir/out"
    # shellcheck disable=SC2086  # FEATURE_OPTS is split into its words on purpose
    (cd "$dir" && /usr/bin/time -o time -f '%e %M' timeout --foreground -s KILL "$LIMIT_S" \
       "$CLI" --memory-limit 2G -q --threads "$THREADS" features scene.json \
       --frames "$frame:$frame" --out out $FEATURE_OPTS >stdout 2>stderr) || rc=$?
    [[ $rc == 126 || $rc == 127 ]] || break
    sleep $((try * 5))
  done
  echo "$rc" >"$dir/rc"
}

# run_reference "SCENE FRAME SOURCE": the undamaged run of one scene and frame; it must succeed.
run_reference() {
  local scene frame source dir
  read -r scene frame source <<<"$1"
  dir="$OUT/ref/${scene}_$frame"
  mkdir -p "$dir"
  "$PY" "$OUT/helper.py" scene "$OUT/import/$scene.json" "$source" "$dir/scene.json" "$source"
  run_features "$dir" "$frame"
  if [[ "$(cat "$dir/rc")" != 0 ]]; then
    echo "corrupt-run.sh: the undamaged reference $scene frame $frame failed:" >&2
    cat "$dir/stderr" >&2
    exit 255  # stops xargs
  fi
}

# run_case "TSV LINE": one damaged file, classified into one row of OUT/rows/NAME.tsv.
run_case() {
  local name scene frame region kind file source valid dir rc secs kb class warned flags msg
  IFS=$'\t' read -r name scene frame region kind file source valid <<<"$1"
  dir="$OUT/cases/$name"
  mkdir -p "$dir"
  "$PY" "$OUT/helper.py" scene "$OUT/import/$scene.json" "$CORPUS/$file" "$dir/scene.json" \
    "$source"
  run_features "$dir" "$frame"
  rc=$(cat "$dir/rc")
  read -r secs kb < <(tail -n 1 "$dir/time")
  local ref="$OUT/ref/${scene}_$frame"
  IFS=$'\t' read -r warned flags msg < <("$PY" "$OUT/helper.py" message "$ref/stderr" "$source" \
                                         "$dir/stderr" "$(realpath "$CORPUS/$file")")
  if [[ $rc == 137 ]] && awk -v s="$secs" -v l="$LIMIT_S" 'BEGIN { exit !(s >= l - 0.5) }'; then
    class=timeout
  elif [[ $rc == 0 ]]; then
    if "$PY" "$OUT/helper.py" same "$ref/out" "$dir/out"; then class=exit0-identical
    elif [[ $warned == warned ]]; then class=exit0-warned
    elif [[ $valid == True ]]; then class=exit0-valid
    elif [[ $region == data && $kind == flip ]]; then class=exit0-leafvalues
    else class=exit0-silent; fi
  elif [[ $rc == 3 ]]; then
    if [[ $msg != - ]]; then class=exit3; else class=exit3-nomsg; fi
  elif [[ $rc == 4 ]]; then class=exit4
  elif (( rc >= 128 )); then class=crash
  elif [[ $rc == 126 || $rc == 127 ]]; then class=not-run
  else class=other-exit; fi
  printf '%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\n' "$name" "$region" "$kind" "$rc" "$secs" \
    "$((kb / 1024))" "$class" "$flags" "$msg" >"$OUT/rows/$name.tsv"
  rm -rf "$dir/out"  # keep the logs, not the images
}

# in_parallel FUNCTION: runs FUNCTION once per line of stdin, JOBS at a time.
in_parallel() {
  # shellcheck disable=SC2016  # "$1" is expanded by the bash that xargs starts
  xargs -d '\n' -P "$JOBS" -n 1 bash -c "set -euo pipefail; $1"' "$1"' _
}

main() {
  local t0=$SECONDS stamp
  stamp="$(stat -c '%Y %s' "$CLI")"
  rm -rf "$OUT"
  mkdir -p "$OUT/import" "$OUT/rows"
  write_helper
  if [[ -z "$CORPUS" ]]; then
    CORPUS="${TMPDIR:-/tmp}/plume-corrupt"
    rm -rf "$CORPUS"
    "$PY" scripts/corrupt_corpus.py --out "$CORPUS"
  fi
  CORPUS="$(realpath "$CORPUS")"
  export CLI CORPUS OUT LIMIT_S PY THREADS FEATURE_OPTS
  export -f run_features run_reference run_case

  "$PY" "$OUT/helper.py" cases "$CORPUS/manifest.json" >"$OUT/cases.tsv"
  # One import per shared scene (the scene folder is the source VDB's grandparent).
  cut -f2,7 "$OUT/cases.tsv" | sort -u -t$'\t' -k1,1 | while IFS=$'\t' read -r scene source; do
    "$CLI" -q import "$(dirname "$(dirname "$source")")" "$OUT/import/$scene.json" >/dev/null
  done
  echo "references: $(cut -f2,3,7 "$OUT/cases.tsv" | sort -u | wc -l); cases: $(wc -l <"$OUT/cases.tsv")"
  cut -f2,3,7 "$OUT/cases.tsv" | sort -u | tr '\t' ' ' | in_parallel run_reference
  in_parallel run_case <"$OUT/cases.tsv"

  { printf 'case\tregion\tkind\texit\tseconds\tpeak_mb\tclass\tflags\tmessage\n'
    cat "$OUT/rows/"*.tsv; } >"$OUT/results.tsv"
  local status=0
  "$PY" "$OUT/helper.py" summary "$OUT/results.tsv" || status=$?
  if [[ "$(stat -c '%Y %s' "$CLI")" != "$stamp" ]]; then
    echo "WARNING: $CLI changed during the run; the results mix two builds"
    status=1
  fi
  echo "results: $OUT/results.tsv; wall time $((SECONDS - t0)) s with $JOBS job(s)"
  return "$status"
}

main
