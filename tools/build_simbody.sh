#!/usr/bin/env bash
# Builds Debian's own Simbody 3.7 source package in Release (-O2 -DNDEBUG) once, and caches it.
#
#   tools/build_simbody.sh            build into the cache unless it is already there
#   tools/build_simbody.sh --prefix   print the cache prefix and exit
#
# Why: Debian's libsimbody-dev is built with Simbody's internal asserts on, which makes the
# dynamics about 2x slower (measured: bench/RESULTS.md); same source, same results.
# The cache lives outside the checkout so every clone on the machine shares it:
#   $CRAWLSIM_SIMBODY_PREFIX, else /opt/crawlsim/simbody-3.7-release (root),
#   else ~/.cache/crawlsim/simbody-3.7-release.
# The source comes from Debian's archive (apt-get source, a deb-src entry is added if
# missing); nothing else is downloaded. On any failure this exits non-zero and setup.sh
# falls back to the system library.
set -euo pipefail

stamp_version="simbody 3.7+dfsg release 1"

if [[ -n "${CRAWLSIM_SIMBODY_PREFIX:-}" ]]; then
  prefix="$CRAWLSIM_SIMBODY_PREFIX"
elif [[ "$(id -u)" -eq 0 ]]; then
  prefix=/opt/crawlsim/simbody-3.7-release
else
  prefix="$HOME/.cache/crawlsim/simbody-3.7-release"
fi

if [[ "${1:-}" == "--prefix" ]]; then
  echo "$prefix"
  exit 0
fi

stamp="$prefix/.crawlsim-stamp"
if [[ -f "$stamp" && "$(cat "$stamp")" == "$stamp_version" ]]; then
  echo "build_simbody.sh: cached Release Simbody at $prefix"
  exit 0
fi

sudo=()
if [[ "$(id -u)" -ne 0 ]] && command -v sudo >/dev/null 2>&1; then
  sudo=(sudo)
fi

# The visualizer executable is not rebuilt: the Release library is pointed at Debian's
# (package libsimbody3.7, same source version, same wire protocol).
viz_exe="$(dpkg -L libsimbody3.7 2>/dev/null | grep '/simbody-visualizer$' | head -n1 || true)"
if [[ -z "$viz_exe" ]]; then
  echo "build_simbody.sh: libsimbody3.7 is not installed (run tools/setup.sh)" >&2
  exit 1
fi
viz_dir="$(dirname -- "$viz_exe")"

if ! apt-get source --print-uris simbody >/dev/null 2>&1; then
  echo "build_simbody.sh: adding a deb-src entry for bookworm main"
  src_list=/etc/apt/sources.list.d/crawlsim-debian-src.sources
  "${sudo[@]}" tee "$src_list" >/dev/null <<'EOF'
Types: deb-src
URIs: http://deb.debian.org/debian
Suites: bookworm
Components: main
Signed-By: /usr/share/keyrings/debian-archive-keyring.gpg
EOF
  # A mirror without sources would make every later `apt-get update` fail: take it back.
  if ! "${sudo[@]}" apt-get update || ! apt-get source --print-uris simbody >/dev/null 2>&1; then
    "${sudo[@]}" rm -f -- "$src_list"
    "${sudo[@]}" apt-get update >/dev/null 2>&1 || true
    echo "build_simbody.sh: Debian's simbody source package is not reachable" >&2
    exit 1
  fi
fi
# dpkg-dev unpacks the source package; Simbody's own build needs only cmake, a compiler
# and LAPACK/BLAS, which libsimbody-dev already pulled in.
if ! command -v dpkg-source >/dev/null 2>&1; then
  DEBIAN_FRONTEND=noninteractive "${sudo[@]}" apt-get install -y --no-install-recommends dpkg-dev
fi

work="$(mktemp -d)"
trap 'rm -rf -- "$work"' EXIT
(cd "$work" && apt-get source simbody)
src="$(find "$work" -maxdepth 1 -mindepth 1 -type d -name 'simbody-*' | head -n1)"
[[ -n "$src" ]] || { echo "build_simbody.sh: apt-get source gave no simbody directory" >&2; exit 1; }

generator=()
command -v ninja >/dev/null 2>&1 && generator=(-G Ninja)
cmake -S "$src" -B "$work/build" "${generator[@]}" \
  -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_INSTALL_PREFIX="$prefix" \
  -DBUILD_VISUALIZER=OFF -DBUILD_EXAMPLES=OFF -DBUILD_TESTING=OFF \
  -DSIMBODY_VISUALIZER_INSTALL_DIR="$viz_dir"
cmake --build "$work/build" -j"$(nproc)"
"${sudo[@]}" mkdir -p "$prefix"
"${sudo[@]}" cmake --install "$work/build"
echo "$stamp_version" | "${sudo[@]}" tee "$stamp" >/dev/null
echo "build_simbody.sh: installed Release Simbody at $prefix"
