#!/usr/bin/env bash
# Installs crawlsim's build/test dependencies (Debian bookworm, as root) and builds it.
#
#   tools/setup.sh              install what is missing, then configure + build ./build (Release)
#   tools/setup.sh --sanitize   the same, and also ./build-asan (ASan+UBSan, RelWithDebInfo)
#   CRAWLSIM_SYSTEM_SIMBODY=1 tools/setup.sh   skip the Release Simbody, use libsimbody-dev
#
# apt is skipped entirely when every package is already installed, so re-runs are fast.
# The Release build of Simbody (tools/build_simbody.sh, ~6 min once, cached outside the
# checkout) makes the dynamics ~2x faster; if it cannot be built, the system one is used.
set -euo pipefail

usage() {
  sed -n '2,10p' "$0" | sed 's/^# \{0,1\}//'
}

sanitize=0
for arg in "$@"; do
  case "$arg" in
    --sanitize) sanitize=1 ;;
    -h|--help) usage; exit 0 ;;
    *) echo "setup.sh: unknown option '$arg'" >&2; usage >&2; exit 2 ;;
  esac
done

# Work from the repository root whatever the caller's cwd.
repo_root="$(cd -- "$(dirname -- "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$repo_root"

packages=(
  # toolchain
  build-essential cmake ninja-build pkg-config
  # libraries (CMakeLists.txt find_package / pkg-config; README lists why each is there)
  libsimbody-dev libeigen3-dev liblua5.4-dev
  libgtest-dev libcli11-dev nlohmann-json3-dev libfmt-dev
  libedit-dev
  # the URDF reader (src/model/UrdfReader.cpp): XML with every element's line number
  libtinyxml2-dev
  # tools/plot_trajectory.py, tools/plot_sweep.py
  python3 python3-matplotlib python3-numpy
  # crawlsim snapshot (headless X server, window grab, PNG conversion)
  xvfb xauth x11-apps imagemagick
  # tests/test_repl_terminal.cpp drives the terminal REPL in a real terminal
  tmux
  # tests/slurm_sweep.sh: a single-node Slurm on localhost runs a sharded sweep as an array job
  slurm-wlm munge
  # crawlsim snapshot --size: sets the viewer's window to the size asked (it opens at 800x600)
  xdotool
  # bench/compare_mujoco.sh: the MuJoCo 2.2.2 anchor crawler (bin/mj_crawl, built by its build.sh)
  libmujoco-dev
)

missing=()
for p in "${packages[@]}"; do
  status="$(dpkg-query -W -f='${db:Status-Abbrev}' "$p" 2>/dev/null || true)"
  # "ii " = desired install, currently installed; anything else (absent, half-installed,
  # config-files only, ...) gets (re)installed.
  if [[ "$status" != ii* ]]; then
    missing+=("$p")
  fi
done

if ((${#missing[@]} == 0)); then
  echo "setup.sh: all ${#packages[@]} packages already installed; skipping apt"
else
  echo "setup.sh: installing ${#missing[@]} package(s): ${missing[*]}"
  sudo=()
  if [[ "$(id -u)" -ne 0 ]]; then
    if command -v sudo >/dev/null 2>&1; then
      sudo=(sudo)
    else
      echo "setup.sh: need root (or sudo) to install: ${missing[*]}" >&2
      exit 1
    fi
  fi
  export DEBIAN_FRONTEND=noninteractive
  "${sudo[@]}" apt-get update
  "${sudo[@]}" apt-get install -y --no-install-recommends "${missing[@]}"
fi

# configure_and_build DIR BUILD_TYPE [extra cmake args...]
configure_and_build() {
  local dir="$1" type="$2"
  shift 2
  # A build dir made earlier by another generator cannot be reconfigured with Ninja:
  # drop its cache (the sources are untouched; objects are rebuilt).
  if [[ -f "$dir/CMakeCache.txt" ]] &&
     ! grep -q '^CMAKE_GENERATOR:INTERNAL=Ninja$' "$dir/CMakeCache.txt"; then
    echo "setup.sh: $dir was configured with another generator; clearing its CMake cache"
    rm -rf -- "$dir/CMakeCache.txt" "$dir/CMakeFiles"
  fi
  local configure=(cmake -S . -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE="$type" "$@")
  local build=(cmake --build "$dir" -j"$(nproc)")
  echo "+ ${configure[*]}"
  "${configure[@]}"
  echo "+ ${build[*]}"
  "${build[@]}"
}

simbody=(-DCRAWLSIM_SIMBODY_PREFIX=)
if [[ "${CRAWLSIM_SYSTEM_SIMBODY:-0}" != 1 ]]; then
  if tools/build_simbody.sh; then
    simbody=(-DCRAWLSIM_SIMBODY_PREFIX="$(tools/build_simbody.sh --prefix)")
  else
    echo "setup.sh: WARNING: the Release Simbody could not be built; using the system libsimbody-dev (about 2x slower dynamics)" >&2
  fi
fi

configure_and_build build Release "${simbody[@]}"
if ((sanitize)); then
  configure_and_build build-asan RelWithDebInfo -DCRAWLSIM_SANITIZE=ON "${simbody[@]}"
fi

echo "setup.sh: done"
