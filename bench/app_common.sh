# What the app benchmarks share (sourced once BUILD and TMP are set): a copy of the bundled
# rising-smoke example with the features its folder caches, and `plume --replay` under Xvfb and
# llvmpipe at 1500×920 (its log in $TMP/err.txt, shown when it fails).
copy_example() {
  cp -r resources/examples/rising-smoke "$1"
  if [ -d resources/examples/rising-smoke/features ]; then cp -r resources/examples/rising-smoke/features "$1/"; fi
}

run_replay() {  # run_replay REPLAY_JSON REPORT_JSON
  XDG_CONFIG_HOME="$TMP/config" xvfb-run -a -s "-screen 0 1600x1000x24" "$BUILD/app/plume" --replay "$1" \
    --size 1500x920 --report "$2" >/dev/null 2>"$TMP/err.txt" || { tail -20 "$TMP/err.txt"; exit 1; }
}
