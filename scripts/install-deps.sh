#!/usr/bin/env bash
# Installs every build, run and test dependency of robotd from Debian 12's archive.
# Idempotent: when everything is installed it only checks, in well under a second.
set -euo pipefail
packages=(
  build-essential cmake ninja-build pkg-config git
  libopencv-dev opencv-doc libvlfeat-dev libeigen3-dev
  libspdlog-dev libtomlplusplus-dev nlohmann-json3-dev libcli11-dev
  libserialport-dev libdc1394-dev libv4l-dev libsystemd-dev systemd zlib1g-dev
  libgtest-dev libgmock-dev libbenchmark-dev
)
# The browser dashboard (docs/dashboard.md): its HTTP server, and the browser test's browser and
# node (tests/browser installs playwright-core with `npm ci` itself).
packages+=(libcpp-httplib-dev chromium)
# Debian's node and npm, unless a node with npm is installed already (NodeSource's nodejs package
# brings its own npm and conflicts with Debian's).
if ! command -v npm >/dev/null 2>&1; then packages+=(nodejs npm); fi
# The fuzz preset (scripts/fuzz.sh): clang 14 and its libFuzzer / sanitizer runtimes.
packages+=(clang-14 libclang-rt-14-dev)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]} == 0)); then
  exit 0
fi
echo "install-deps: installing ${missing[*]}" >&2
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -q
$SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
