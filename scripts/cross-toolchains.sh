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
# aarch64-linux: Debian's compiled arm64 std of the same Rust as rustc-web, unpacked into
# target/debian-std (packaging then skips -Zbuild-std there, ~150 s). Downloaded and unpacked,
# not installed by multiarch: that puts arm64 libc6 in /lib/aarch64-linux-gnu, where
# qemu-user's guest loader finds it through the host's ld.so.cache and the tests hung.
debian_arm64_std() {
  local version dir=target/debian-std tmp
  version=$(dpkg-query -W -f='${Version}' rustc-web 2>/dev/null) || return 0
  [ -f "$dir/VERSION" ] && [ "$(cat "$dir/VERSION")" = "$version" ] && return 0
  [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null || {
    echo "no arm64 std unpacked (needs root and apt-get): packaging builds it with -Zbuild-std"
    return 0
  }
  local started=$(date +%s)
  # arm64 package lists beside amd64's for these two commands only (dpkg stays amd64-only)
  local arch=(-o APT::Architectures::=amd64 -o APT::Architectures::=arm64)
  tmp=$(mktemp -d)
  apt-get -q "${arch[@]}" update >/dev/null
  (cd "$tmp" && apt-get -q "${arch[@]}" download "libstd-rust-web-dev:arm64=$version" 2>&1 \
      | grep -v 'unsandboxed' || true)
  dpkg-deb -x "$tmp"/libstd-rust-web-dev_*_arm64.deb "$tmp/x"
  rm -rf "$dir" && mkdir -p "$dir/lib"
  mv "$tmp/x/usr/lib/rustlib" "$dir/lib/rustlib"
  echo "$version" > "$dir/VERSION"
  rm -rf "$tmp"
  echo "Debian's arm64 std $version unpacked into $dir in $(( $(date +%s) - started )) s"
}
debian_arm64_std
bash scripts/darwin-sdk.sh || echo "no macOS SDK stub: packaging skips darwin64"
# FMPy's remoting starts its Windows server with `wine64`, which Debian keeps off PATH.
if [ -x /usr/lib/wine/wine64 ]; then
  mkdir -p target/cross/bin
  ln -sf /usr/lib/wine/wine64 target/cross/bin/wine64
fi
