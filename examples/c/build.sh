#!/usr/bin/env bash
# examples/c/build.sh MODEL.json OUT: exports the model as C (`aerofdi export`), builds the
# static library of crates/aerofdi-ffi (release profile) and compiles examples/c/monitor.c with
# them into the program OUT. The exported files are kept in OUT.model/.
#
# The `aerofdi` used for the export is $AEROFDI if set, else target/release/aerofdi (built by the
# README's set-up, `cargo run --release -- demo`; built here if missing). $CC is the C compiler
# (default cc).
set -euo pipefail
if [ $# -ne 2 ]; then
  echo "usage: $0 MODEL.json OUT" >&2
  exit 2
fi
model=$1
out=$2
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
target=${CARGO_TARGET_DIR:-$root/target}
aerofdi=${AEROFDI:-$target/release/aerofdi}
if [ -z "${AEROFDI:-}" ] && [ ! -x "$aerofdi" ]; then
  "${CARGO:-cargo}" build --release --locked --manifest-path "$root/Cargo.toml" -p aerofdi-cli
fi
"${CARGO:-cargo}" build --release --locked --manifest-path "$root/Cargo.toml" -p aerofdi-ffi
generated="$out.model"
"$aerofdi" export --model "$model" --c "$generated" >/dev/null
# -ffp-contract=off: no fused multiply-adds, so that the column conversions round as in Rust.
# The libraries after the archive are what the Rust standard library needs on Linux.
"${CC:-cc}" -std=c11 -O2 -Wall -Wextra -Werror -ffp-contract=off \
  -I "$root/crates/aerofdi-ffi/include" -I "$generated" \
  "$here/monitor.c" "$generated/aerofdi_model.c" "$target/release/libaerofdi_ffi.a" \
  -lm -lpthread -ldl -o "$out"
