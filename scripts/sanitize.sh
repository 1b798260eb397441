#!/usr/bin/env bash
# The sanitizer stage of the test command (scripts/test.sh, CI): the `asan`
# preset (build/sanitize: Debian's clang, ASan + UBSan, scene and
# interaction at -O1 with libFuzzer's coverage, the renderer, bench, app and
# the CLI tests' own code at -O0, line tables), then the scene, interaction and command-line tests
# under the sanitizers with LeakSanitizer on (`ctest --preset asan`: the
# spawned thinvol binaries are sanitized too; tests/lsan.supp holds the
# third-party leaks it may ignore), and a short deterministic smoke run of
# every fuzz target on its seeds (scripts/fuzz.sh; a fixed seed and a
# fixed number of inputs, so a clean clone repeats this run exactly).
#
#   scripts/sanitize.sh            build, tests, smoke runs
#   scripts/sanitize.sh build      build only
#   scripts/sanitize.sh tests      build, tests only
#   scripts/sanitize.sh smoke      build, smoke runs only
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=$root/build/sanitize
what=${1:-all}
export THINVOL_FUZZ_BUILD=$build

cd "$root"
[ -f "$build/build.ninja" ] || cmake --preset asan >/dev/null
cmake --build --preset asan
[ "$what" != build ] || exit 0

if [ "$what" != smoke ]; then
  # The reports name their source lines (llvm-symbolizer). The preset's
  # options are the tests' alone: the smoke runs below take fuzz.sh's (no
  # leak checks: NrrdIO leaks on a damaged gzip stream, libtiff and ITK keep
  # process-wide state).
  ctest --preset asan
fi

if [ "$what" != tests ]; then
  unset ASAN_OPTIONS LSAN_OPTIONS UBSAN_OPTIONS
  for target in $("$root/scripts/fuzz.sh" list); do
    case $target in
      # GDCM's scan of a hostile folder runs to the target's 5 s bound.
      fuzz_dicom_folder) runs=40 ;;
      fuzz_zarr_store | fuzz_tiff_stack | fuzz_mapped_raw) runs=100 ;;
      *) runs=2000 ;;
    esac
    log=$build/smoke-$target.log
    if ! "$root/scripts/fuzz.sh" "$target" 300 -runs="$runs" -seed=1 >"$log" 2>&1; then
      tail -n 40 "$log"
      echo "error: $target: the smoke run failed (the whole log: $log)" >&2
      exit 1
    fi
    echo "$target: $(grep -E '^stat::number_of_executed_units' "$log" | awk '{print $2}') inputs, clean"
  done
fi
