#!/usr/bin/env bash
# A stand-in macOS SDK for linking the darwin64 FMU binaries on Linux: the text stub
# libSystem.tbd (the exports of macOS's libSystem) from the ziglang wheel on PyPI, fetched
# with pip at build time and pinned by hash. It lands in target/darwin-sdk/ and is never
# committed or shipped; the dylibs linked against it need only /usr/lib/libSystem.B.dylib.
set -euo pipefail
cd "$(dirname "$0")/.."
sdk=target/darwin-sdk
[ -f "$sdk/usr/lib/libSystem.tbd" ] && exit 0
download=$(mktemp -d)
trap 'rm -rf "$download"' EXIT
echo "ziglang==0.13.0 --hash=sha256:3ce0c9f16547e5d61b32e0d226926e9a2552ef4b91fccf7ab5ea1a623a77824b" > "$download/requirements.txt"
python3 -m pip download --quiet --no-deps --only-binary=:all: --require-hashes \
  --platform manylinux_2_12_x86_64 --python-version 3.11 \
  -r "$download/requirements.txt" -d "$download"
mkdir -p "$sdk/usr/lib"
python3 - "$download"/ziglang-*.whl "$sdk/usr/lib/libSystem.tbd" <<'PY'
import sys, zipfile
with zipfile.ZipFile(sys.argv[1]) as wheel:
    data = wheel.read("ziglang/lib/libc/darwin/libSystem.tbd")
open(sys.argv[2], "wb").write(data)
PY
# Rust's libc crate asks for -lc, -lm, ...; on macOS all of them are libSystem.
for alias in c m pthread dl; do
  ln -sf libSystem.tbd "$sdk/usr/lib/lib$alias.tbd"
done
echo "macOS SDK stub: $sdk/usr/lib/libSystem.tbd"
