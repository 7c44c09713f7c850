#!/usr/bin/env bash
# Release artifacts: dist/ with every FMU (linux64, win64 and darwin64 binaries) and SSP,
# VERSION, VARIABLES.md and SHA256SUMS. Rebuilding from the same source gives byte-identical
# files; a platform whose toolchain is missing fails the release instead of being skipped.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/python-env.sh
bash scripts/cross-toolchains.sh

rm -rf dist
cargo run --release -p packaging -- --all-platforms
"$COSIM" --dist dist ssp >/dev/null
sed -n 's/^version = "\(.*\)"/\1/p' Cargo.toml | head -1 > dist/VERSION
(cd dist && sha256sum -- *.fmu *.ssp VERSION VARIABLES.md > SHA256SUMS)
echo "dist/: $(ls dist/*.fmu | wc -l) FMUs, $(ls dist/*.ssp | wc -l) SSPs, version $(cat dist/VERSION)"
