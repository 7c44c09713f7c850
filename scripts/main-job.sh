#!/usr/bin/env bash
# The main job: build every FMU into dist/, then run the reference systems with FMPy as the
# master and print their results beside the publications' numbers, then the comfort / road-holding
# trade-off studies (HTML reports in out/). Runs go to a Dask LocalCluster, one worker per core.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/python-env.sh

cargo run --release -p packaging
"$COSIM" --dist dist ssp >/dev/null  # the SSPs the study files name
"$COSIM" reference --out out "$@"
for study in cosim/studies/*_tradeoff.toml; do
  name=$(basename "$study" .toml)
  "$COSIM" sweep "$study" --out "out/studies/$name.parquet" --report out
done
