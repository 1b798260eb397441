#!/usr/bin/env bash
# The sanitizer stage of the test command (scripts/test.sh, CI): scene,
# interaction, the fuzz targets, the scene tests and the interaction tests
# that run no binary, built with Debian's clang, ASan + UBSan (build/sanitize,
# -O1, line tables); then those tests under them, LeakSanitizer on (tests/lsan.supp holds the
# third-party leaks it may ignore), and a short deterministic smoke run of
# every fuzz target on its seeds (scripts/fuzz.sh; a fixed seed and a
# fixed number of inputs, so a clean clone repeats this run exactly).
#
#   scripts/sanitize.sh            build, tests, smoke runs
#   scripts/sanitize.sh tests      build, tests only
#   scripts/sanitize.sh smoke      build, smoke runs only
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=$root/build/sanitize
what=${1:-all}
export THINVOL_FUZZ_BUILD=$build THINVOL_FUZZ_TESTS=ON

# Configures the folder (fuzz.sh does it the same way), then builds it all.
"$root/scripts/fuzz.sh" list >/dev/null
if [ ! -f "$build/build.ninja" ]; then
  CC=clang CXX=clang++ cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O1 -gline-tables-only" \
    -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -gline-tables-only" \
    -DTHINVOL_FUZZ=ON -DTHINVOL_BUILD_TESTS=ON -DTHINVOL_WERROR=OFF >/dev/null
fi
cmake --build "$build"

if [ "$what" != smoke ]; then
  # The reports name their source lines (llvm-symbolizer); a leak that only
  # a third-party library's own state holds is in the suppressions.
  # These options are the tests' alone: the smoke runs below take fuzz.sh's
  # (no leak checks: NrrdIO leaks on a damaged gzip stream, libtiff and ITK
  # keep process-wide state).
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:strict_string_checks=1 \
    LSAN_OPTIONS=suppressions=$root/tests/lsan.supp:print_suppressions=0 \
    UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    ctest --test-dir "$build" -j2 --timeout 900 --output-on-failure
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
