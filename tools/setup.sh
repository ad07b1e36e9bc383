#!/usr/bin/env bash
# Installs what Flotilla needs on Debian 12 (as root, with apt-get) and builds it into build/.
# Idempotent: packages already present are not fetched again; the build is incremental.
#   FLOTILLA_WERROR=ON   treat warnings as errors (set when CI=true)
#   FLOTILLA_BUILD_DIR   build folder (default: build)
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(
  build-essential cmake pkg-config
  libeigen3-dev libyaml-cpp-dev libspdlog-dev libgtest-dev libgmock-dev libbenchmark-dev libboost-dev
  libfastrtps-dev libfastcdr-dev fastddsgen fastdds-tools libzstd-dev libgeographiclib-dev nlohmann-json3-dev
  rt-tests nftables iproute2 procps openssl
  python3 python3-numpy python3-matplotlib python3-yaml
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "[setup] installing: ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

build_dir=${FLOTILLA_BUILD_DIR:-build}
werror=${FLOTILLA_WERROR:-$([ "${CI:-}" = "true" ] && echo ON || echo OFF)}
echo "[setup] configuring ${build_dir} (warnings as errors: ${werror})"
cmake -S . -B "${build_dir}" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DFLOTILLA_WERROR="${werror}" > "/tmp/flotilla-configure.log" 2>&1 \
  || { cat "/tmp/flotilla-configure.log"; exit 1; }
echo "[setup] building (-j2)"
cmake --build "${build_dir}" -j2
