#!/usr/bin/env bash
# thinvol setup: installs the Debian packages the project needs and builds the
# Monado OpenXR runtime (Debian trixie source package) into .deps/ when no
# system runtime exists. Idempotent: a second run only checks.
#
#   scripts/setup.sh            install packages + Monado, write .deps/env.sh
#   THINVOL_SKIP_MONADO=1 ...   skip the Monado build
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
deps="$here/.deps"
mkdir -p "$deps"
log() { echo "setup: $*" >&2; }

packages=(
  build-essential cmake ninja-build pkg-config git
  libinsighttoolkit5-dev libopenmesh-dev libeigen3-dev libglm-dev
  libvulkan-dev mesa-vulkan-drivers vulkan-tools glslang-tools spirv-tools
  libopenxr-dev libopenxr-loader1 openxr-layer-corevalidation
  vulkan-validationlayers libglfw3-dev libimgui-dev libgtest-dev libgmock-dev
  libcli11-dev libnanoflann-dev nlohmann-json3-dev libtomlplusplus-dev libstb-dev
  # chunked volumes: codecs, HTTP, lazy TIFF; python3-zarr writes the Zarr v2 test fixtures
  libblosc-dev libzstd-dev libcurl4-openssl-dev libtiff-dev python3-zarr python3-numcodecs python3-tifffile
  xvfb xauth xdotool python3 python3-matplotlib python3-numpy
  # the sanitizer stage and fuzzing (scripts/sanitize.sh, fuzz.sh): clang, its runtimes, llvm-symbolizer
  clang libclang-rt-14-dev llvm
  # GNU time: the resource-bound tests measure a command's peak RSS as a user would
  time
  # a real MRI (Colin27, /usr/share/mricron/templates/ch2better.nii.gz) for the real-data tests
  mricron-data
  # Monado build dependencies (see shared/docs/monado-on-bookworm.md)
  libx11-dev libx11-xcb-dev libxrandr-dev libxcb-randr0-dev libcjson-dev
  libudev-dev libusb-1.0-0-dev libbsd-dev xz-utils
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
sudo=""
[ "$(id -u)" -eq 0 ] || sudo="sudo"
if [ ${#missing[@]} -gt 0 ]; then
  log "installing ${#missing[@]} Debian packages: ${missing[*]}"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
else
  log "Debian packages present"
fi

# --- zarrita (npm) -----------------------------------------------------------
# The independent Zarr v3 implementation (with sharding) the tests compare our
# reader and writer with, run under Debian's nodejs.
if ! command -v node >/dev/null || ! command -v npm >/dev/null; then
  log "installing nodejs and npm"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends nodejs npm >/dev/null
fi
if [ ! -f "$deps/npm/node_modules/zarrita/package.json" ]; then
  log "installing zarrita into .deps/npm"
  mkdir -p "$deps/npm"
  npm install --prefix "$deps/npm" --no-audit --no-fund --loglevel=error zarrita@0.7.7 @zarrita/storage@0.2.1 >/dev/null
fi

# --- Monado -----------------------------------------------------------------
runtime_json=""
for f in /usr/share/openxr/1/openxr_monado.json /usr/local/share/openxr/1/openxr_monado.json; do
  [ -f "$f" ] && runtime_json="$f"
done
monado_src="$deps/monado-v25.0.0"
monado_json="$monado_src/build/openxr_monado-dev.json"
if [ -n "$runtime_json" ]; then
  log "system Monado runtime: $runtime_json"
elif [ "${THINVOL_SKIP_MONADO:-0}" = 1 ]; then
  log "THINVOL_SKIP_MONADO=1: not building Monado"
elif [ -f "$monado_json" ] && [ -f "$monado_src/build/src/xrt/targets/openxr/libopenxr_monado.so" ]; then
  runtime_json="$monado_json"
  log "Monado already built: $runtime_json"
else
  tarball=$(ls "$deps"/monado_25.0.0*.orig.tar.xz 2>/dev/null | head -1 || true)
  if [ -z "$tarball" ]; then
    log "fetching Monado 25 source (Debian trixie)"
    apt_dir="$deps/apt"
    mkdir -p "$apt_dir/lists/partial" "$apt_dir/cache/archives/partial"
    mirror=$(awk '/^URIs:/ {print $2; exit}' /etc/apt/sources.list.d/debian.sources 2>/dev/null || true)
    [ -n "$mirror" ] || mirror=http://deb.debian.org/debian
    echo "deb-src [trusted=yes] $mirror trixie main" >"$apt_dir/sources.list"
    opts=(-o Dir::Etc::SourceList="$apt_dir/sources.list" -o Dir::Etc::SourceParts=/dev/null
          -o Dir::State::Lists="$apt_dir/lists" -o Dir::Cache="$apt_dir/cache"
          -o APT::Sandbox::User=root)
    apt-get "${opts[@]}" update -qq || true
    # The .dsc may answer 404 while the tarball downloads: trust the file, not the exit code.
    (cd "$deps" && apt-get "${opts[@]}" source --download-only monado >/dev/null 2>&1) || true
    tarball=$(ls "$deps"/monado_25.0.0*.orig.tar.xz 2>/dev/null | head -1 || true)
    [ -n "$tarball" ] || { log "error: could not download Monado source"; exit 1; }
  fi
  if [ ! -d "$monado_src" ]; then
    tar -C "$deps" -xf "$tarball"
  fi
  log "building Monado (a few minutes)"
  cmake -S "$monado_src" -B "$monado_src/build" -G Ninja -DCMAKE_BUILD_TYPE=Release \
    -DBUILD_TESTING=OFF -DXRT_FEATURE_SERVICE=OFF -DXRT_MODULE_MONADO_GUI=OFF \
    -DXRT_MODULE_MONADO_CLI=OFF -DXRT_FEATURE_STEAMVR_PLUGIN=OFF >"$deps/monado-configure.log" 2>&1 \
    || { log "error: Monado configure failed, see $deps/monado-configure.log"; exit 1; }
  cmake --build "$monado_src/build" >"$deps/monado-build.log" 2>&1 \
    || { log "error: Monado build failed, see $deps/monado-build.log"; exit 1; }
  runtime_json="$monado_json"
fi

# --- environment for tests and the main job ---------------------------------
{
  echo "# written by scripts/setup.sh"
  [ -n "$runtime_json" ] && echo "export XR_RUNTIME_JSON=\"$runtime_json\""
  echo "export XRT_COMPOSITOR_NULL=1"
  echo "export SIMULATED_ENABLE=1"
  echo "export XRT_LOG=\${XRT_LOG:-warn}"
} >"$deps/env.sh"
log "wrote $deps/env.sh"
