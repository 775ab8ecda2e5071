#!/usr/bin/env bash
# Digests of every file the main commands write, on the simulated data and (when present) the
# Citation flights: run it before and after a refactoring and diff the two lists to show that the
# outputs are byte-identical.
#
#   scripts/output-digests.sh [AEROFDI_BINARY] > digests.txt
#
# The outputs name their input paths, so the work folder is fixed: /tmp/aerofdi-digests.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
bin="${1:-$root/target/release/aerofdi}"
work=/tmp/aerofdi-digests
rm -rf "$work"
run() { "$bin" "$@" > "$work/stdout.txt" 2>&1 || { cat "$work/stdout.txt" >&2; exit 1; }; }

mkdir -p "$work"/{sim-model,sim-faulty,cit-model}
run simulate --out "$work/sim" --seed 1 --flights 5 --train 3
sim=("$work/sim"/*.csv)
run fit --config "$work/sim/p92.toml" --train "${sim[0]}" "${sim[1]}" "${sim[2]}" \
  --validate "${sim[3]}" --out "$work/sim-model/model.json"
run evaluate --model "$work/sim-model/model.json" --flights "${sim[4]}" --out "$work/sim-eval" \
  --no-timing
run inject --input "${sim[4]}" --output "$work/sim-faulty/faulty.csv" --sensor alpha \
  --amplitude 2 --at 300
"$bin" monitor --model "$work/sim-model/model.json" --input "$work/sim-faulty/faulty.csv" \
  > "$work/sim-faulty/monitor.jsonl"
"$bin" monitor --model "$work/sim-model/model.json" --input "$work/sim-faulty/faulty.csv" \
  --summary > "$work/sim-faulty/summary.txt"

citation="$root/../shared/data/citation"
if [ -d "$citation" ]; then
  run fit --config "$root/examples/citation.toml" --train "$citation/citation_2018-03-12.csv" \
    "$citation/citation_2019-03-12_am.csv" --validate "$citation/citation_2020-03-10.csv" \
    --out "$work/cit-model/model.json"
  run evaluate --model "$work/cit-model/model.json" --flights "$citation/citation_2020-03-10.csv" \
    --out "$work/cit-eval" --no-timing
  run crossval --config "$root/examples/citation-common.toml" --flights "$citation"/*.csv \
    --out "$work/cit-cv" --window-s 30 --no-timing
else
  echo "# $citation absent: Citation outputs not digested" >&2
fi
cd "$work" && find . -type f ! -name stdout.txt | LC_ALL=C sort | xargs sha256sum
