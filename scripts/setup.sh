#!/usr/bin/env bash
# Installs mib's Debian packages, unpacks the motion-capture data root, and builds mib (Release).
# Idempotent: packages already installed, archives already unpacked and an existing build are kept.
#
# Usage: scripts/setup.sh [--no-build]
# Environment: MIB_DATA (data root, default .data/ in the checkout), MIB_ARCHIVES (folder with the
# *.tar.xz archives, default ../shared/data beside the checkout), MIB_BUILD_DIR (default build/).
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$root"

packages=(
  build-essential cmake pkg-config xz-utils
  clang-14 libclang-rt-14-dev            # libFuzzer target
  libgtest-dev libgmock-dev libbenchmark-dev
  libeigen3-dev libcli11-dev nlohmann-json3-dev libfmt-dev
  libtinygltf-dev libassimp-dev
  libcpp-httplib-dev                     # mib serve (the authoring tool's web server)
  libtorch-dev libopenblas0-openmp libtcmalloc-minimal4  # training (mib_train)
  python3-torch                          # mib bench-train: the PyTorch side of the comparison
  nodejs chromium                        # browser test of the HTML player (tests/browser)
)
# npm from Debian, unless node came with its own (NodeSource's nodejs bundles it and conflicts).
if ! command -v npm >/dev/null; then packages+=(npm); fi

sudo_cmd=()
if [[ $(id -u) -ne 0 ]]; then sudo_cmd=(sudo); fi
missing=()
for package in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$package" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$package")
  fi
done
if ((${#missing[@]} > 0)); then
  echo "setup: installing ${missing[*]}"
  "${sudo_cmd[@]}" apt-get update -qq
  DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends \
    "${missing[@]}"
fi

# LibTorch calls whatever libblas.so.3 / liblapack.so.3 the alternatives select. The netlib
# reference BLAS is ~40x slower, and the pthread OpenBLAS (which alternatives would prefer) fights
# OpenMP's threads, so point both at the OpenMP build of OpenBLAS, unless they already are.
for library in libblas.so.3 liblapack.so.3; do
  name=$library-x86_64-linux-gnu
  target=/usr/lib/x86_64-linux-gnu/openblas-openmp/$library
  [[ -e $target ]] || continue
  current=$(update-alternatives --query "$name" 2>/dev/null | sed -n 's/^Value: //p' || true)
  if [[ $current != "$target" ]]; then
    echo "setup: selecting $target for $name"
    "${sudo_cmd[@]}" update-alternatives --set "$name" "$target"
  fi
done

# Data root: unpack each archive once. A marker file records a complete unpack, so an interrupted
# unpack is redone rather than trusted.
data_root=${MIB_DATA:-$root/.data}
archives=${MIB_ARCHIVES:-$root/../shared/data}
mkdir -p "$data_root"
if [[ -d $archives ]]; then
  for archive in "$archives"/*.tar.xz; do
    [[ -e $archive ]] || continue
    name=$(basename "$archive" .tar.xz)
    if [[ -f $data_root/.$name.unpacked ]]; then continue; fi
    echo "setup: unpacking $name into $data_root"
    rm -rf "${data_root:?}/$name"
    tar -xJf "$archive" -C "$data_root"
    touch "$data_root/.$name.unpacked"
  done
else
  echo "setup: no data archives at $archives; tests that need motion-capture data will be skipped"
fi

if [[ ${1:-} == --no-build ]]; then exit 0; fi

build_dir=${MIB_BUILD_DIR:-$root/build}
cmake -S "$root" -B "$build_dir" -DCMAKE_BUILD_TYPE=Release
cmake --build "$build_dir" --parallel "$(nproc)"
echo "setup: built $build_dir/tools/mib"
