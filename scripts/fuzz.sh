#!/usr/bin/env bash
# Builds the libFuzzer targets of tests/fuzz with Debian's clang (ASan + UBSan,
# in build/fuzz, configured with THINVOL_FUZZ=ON: scene, interaction and the
# targets only)
# and runs one of them for SECONDS on its seed corpus. THINVOL_FUZZ_BUILD
# names another build folder (scripts/sanitize.sh: build/sanitize).
#
#   scripts/fuzz.sh TARGET SECONDS [libFuzzer flags...]
#   scripts/fuzz.sh list
#
# TARGET: fuzz_zarr_metadata, fuzz_zarr_chunk, fuzz_zarr_store,
# fuzz_mapped_raw, fuzz_tiff_stack, fuzz_volume_file, fuzz_mesh_file,
# fuzz_session, fuzz_toml, fuzz_dicom_folder. The seeds in tests/fuzz/corpus/TARGET
# are read, never written: the inputs the run adds go to
# build/fuzz/corpus/TARGET (kept between runs), crashes, hangs (10 s) and
# inputs over 2 GiB of memory to build/fuzz/artifacts/ (reproduce one with
# build/fuzz/tests/fuzz/TARGET FILE).
set -euo pipefail

root=$(cd "$(dirname "$0")/.." && pwd)
build=${THINVOL_FUZZ_BUILD:-$root/build/fuzz}
targets="fuzz_zarr_metadata fuzz_zarr_chunk fuzz_zarr_store fuzz_mapped_raw fuzz_tiff_stack"
targets="$targets fuzz_volume_file fuzz_mesh_file fuzz_session fuzz_toml fuzz_dicom_folder"

if [ "${1:-}" = list ]; then
  echo "$targets" | tr ' ' '\n'
  exit 0
fi
if [ $# -lt 2 ]; then
  echo "usage: scripts/fuzz.sh TARGET SECONDS [libFuzzer flags...] (targets: scripts/fuzz.sh list)" >&2
  exit 2
fi
target=$1
seconds=$2
shift 2
case " $targets " in
  *" $target "*) ;;
  *) echo "error: $target: not a fuzz target (scripts/fuzz.sh list)" >&2; exit 2 ;;
esac

case $target in
  fuzz_zarr_metadata) dict=zarr_json.dict ;;
  fuzz_zarr_chunk) dict=zarr_chunk.dict ;;
  fuzz_zarr_store) dict=zarr_store.dict ;;
  fuzz_mapped_raw) dict=mapped_raw.dict ;;
  fuzz_tiff_stack) dict=tiff.dict ;;
  fuzz_volume_file) dict=volume_file.dict ;;
  fuzz_mesh_file) dict=mesh_file.dict ;;
  fuzz_session) dict=session.dict ;;
  fuzz_toml) dict=toml.dict ;;
  fuzz_dicom_folder) dict=dicom.dict ;;
esac

if [ ! -f "$build/build.ninja" ]; then
  # The `asan` preset's compiler and flags (clang, -O1, line tables, as
  # OSS-Fuzz builds), without the app and the tests.
  (cd "$root" && cmake --preset asan -B "$build" -DTHINVOL_BUILD_TESTS=OFF >/dev/null)
fi
cmake --build "$build" --target "$target"

mkdir -p "$build/corpus/$target" "$build/artifacts"
# Leaks are not what these runs look for (libtiff and ITK keep process-wide state).
# The reports also go to files: while a library reads, the readers take
# descriptor 2 (scene/src/LibraryOutput.*), and a report written then would
# be lost with it.
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=0:abort_on_error=1:log_path=$build/artifacts/asan}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1:log_path=$build/artifacts/ubsan}
exec "$build/tests/fuzz/$target" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
  -max_len=65536 -dict="$root/tests/fuzz/$dict" -artifact_prefix="$build/artifacts/$target-" \
  -print_final_stats=1 "$@" "$build/corpus/$target" "$root/tests/fuzz/corpus/$target"
