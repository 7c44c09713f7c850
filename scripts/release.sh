#!/usr/bin/env bash
# Release artifacts: dist/ with every FMU (FMI 2.0 in dist/ with linux64, win64 and darwin64
# binaries; FMI 3.0 in dist/3.0/ with x86_64-linux, x86_64-windows, x86_64-darwin,
# aarch64-darwin and aarch64-linux) and SSP, VERSION, VARIABLES.md and SHA256SUMS.
# Rebuilding from the same source gives byte-identical files; a platform whose toolchain is
# missing fails the release instead of being skipped.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/python-env.sh
bash scripts/cross-toolchains.sh

rm -rf dist
cargo run --release -p packaging -- --all-platforms
"$COSIM" --dist dist ssp >/dev/null
sed -n 's/^version = "\(.*\)"/\1/p' Cargo.toml | head -1 > dist/VERSION
(cd dist && sha256sum -- *.fmu 3.0/*.fmu *.ssp VERSION VARIABLES.md > SHA256SUMS)
echo "dist/: $(ls dist/*.fmu | wc -l) FMI 2.0 FMUs, $(ls dist/3.0/*.fmu | wc -l) FMI 3.0 FMUs (dist/3.0/)," \
    "$(ls dist/*.ssp | wc -l) SSPs, version $(cat dist/VERSION)"
