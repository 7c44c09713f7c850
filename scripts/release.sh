#!/usr/bin/env bash
# Release artifacts: dist/ with every FMU and SSP, VERSION, VARIABLES.md and SHA256SUMS.
# Rebuilding from the same source gives byte-identical files.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/python-env.sh

rm -rf dist
cargo run --release -p packaging
"$COSIM" --dist dist ssp >/dev/null
sed -n 's/^version = "\(.*\)"/\1/p' Cargo.toml | head -1 > dist/VERSION
(cd dist && sha256sum -- *.fmu *.ssp VERSION VARIABLES.md > SHA256SUMS)
echo "dist/: $(ls dist/*.fmu | wc -l) FMUs, $(ls dist/*.ssp | wc -l) SSPs, version $(cat dist/VERSION)"
