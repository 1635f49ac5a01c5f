#!/usr/bin/env bash
# Installs everything ballistic needs on Debian 12, as root (or through sudo).
# Idempotent: packages already present are left as they are.
set -euo pipefail

packages=(
  build-essential cmake pkgconf git ccache python3
  clang libclang-rt-14-dev
  libglm-dev libeigen3-dev libceres-dev
  libglfw3-dev libx11-dev libepoxy-dev libopenimageio-dev fonts-dejavu-core
  libcli11-dev libtomlplusplus-dev nlohmann-json3-dev zlib1g-dev
  libcpp-httplib-dev libsqlite3-dev libpq-dev postgresql-15
  emscripten chromium chromium-driver python3-selenium python3-pil
  libgtest-dev libgmock-dev libbenchmark-dev
  xvfb xauth xdotool
  python3-dev pybind11-dev python3-pybind11 python3-numpy python3-pytest python3-distributed
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#packages[@]} packages present"
  exit 0
fi

sudo_cmd=()
[ "$(id -u)" -eq 0 ] || sudo_cmd=(sudo)
echo "setup: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -q
"${sudo_cmd[@]}" apt-get install -y -q --no-install-recommends "${missing[@]}"
