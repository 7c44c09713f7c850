#!/usr/bin/env bash
# The cross toolchains for the win64, darwin64 and aarch64-linux FMU binaries, and Wine and
# qemu-user to run the foreign ones here (Debian packages; see README "Platforms").
# Without root or apt-get it only says what is missing: packaging then skips those platforms.
set -euo pipefail
cd "$(dirname "$0")/.."
packages=(
  rustc-web cargo-web rust-web-src     # Debian's Rust 1.96 with std sources (-Zbuild-std)
  gcc-mingw-w64-x86-64 wine wine64     # win64: linker; Wine 8 runs the DLLs
  gcc-aarch64-linux-gnu libc6-dev-arm64-cross qemu-user   # aarch64-linux: linker; runner
  lld llvm                             # darwin64: ld64.lld, llvm-lipo
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null; then
    started=$(date +%s)
    apt-get update -q >/dev/null
    DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends "${missing[@]}" >/dev/null
    echo "cross toolchains installed in $(( $(date +%s) - started )) s: ${missing[*]}"
  else
    echo "not installed (needs root and apt-get): ${missing[*]}; packaging skips those platforms"
  fi
fi
bash scripts/darwin-sdk.sh || echo "no macOS SDK stub: packaging skips darwin64"
# FMPy's remoting starts its Windows server with `wine64`, which Debian keeps off PATH.
if [ -x /usr/lib/wine/wine64 ]; then
  mkdir -p target/cross/bin
  ln -sf /usr/lib/wine/wine64 target/cross/bin/wine64
fi
