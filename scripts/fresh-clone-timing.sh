#!/usr/bin/env bash
# Times what a new user does: a fresh `git clone` of this repository into a temporary folder (an
# empty target folder, the crates from cargo's cache or the registry), then the README's two
# commands, `cargo run --release -- demo` and `cargo test --workspace --locked`; with `--ci`, the
# whole `CI=true bash .ci/run` in another fresh clone instead. Prints each time, the machine
# (CPUs, model) and its load before and after, in the form docs/development.md's "Timings" quotes.
#
#     scripts/fresh-clone-timing.sh [--ci] [--keep] [BRANCH_OR_COMMIT]
#
# BRANCH_OR_COMMIT defaults to the checked-out HEAD (committed state only: uncommitted edits are
# not in the clone). --keep leaves the clone and the logs for inspection (the path is printed).
# The tests read the real flights from ../shared/data beside the repository: the clone gets a
# symlink to this checkout's ../shared, so those tests run rather than skip. Crates come from
# cargo's local cache when it has them (a first machine downloads them too).
set -euo pipefail
ci=false
keep=false
rev=HEAD
for arg in "$@"; do
  case "$arg" in
    --ci) ci=true ;;
    --keep) keep=true ;;
    -h | --help)
      sed -n '2,13p' "$0"
      exit 0
      ;;
    -*)
      echo "unknown option $arg (see --help)" >&2
      exit 2
      ;;
    *) rev="$arg" ;;
  esac
done
repo="$(cd "$(dirname "$0")/.." && pwd)"
commit="$(git -C "$repo" rev-parse --verify "$rev^{commit}")"
tmp="$(mktemp -d)"
if ! $keep; then
  trap 'rm -rf "$tmp"' EXIT
fi
# The tests look for the real flights in ../shared/data relative to the repository root.
if [ -d "$repo/../shared" ]; then
  ln -s "$(cd "$repo/../shared" && pwd)" "$tmp/shared"
fi
clone="$tmp/aerofdi"
git clone --quiet --no-hardlinks "$repo" "$clone"
git -C "$clone" checkout --quiet "$commit"
cd "$clone"
# Nothing from the environment that would reuse or redirect a build.
unset CARGO_TARGET_DIR CARGO_BUILD_TARGET_DIR RUSTC_WRAPPER CARGO_BUILD_RUSTC_WRAPPER

machine="$(nproc) CPUs, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ *//')"
load() { cut -d' ' -f1-3 /proc/loadavg; }
# `timed LABEL COMMAND...`: runs COMMAND, its output in $tmp/LABEL.log, and prints its wall time
# and CPU time (user + system of everything it ran): on a shared machine the wall time depends on
# the other jobs, the CPU time much less (wall >= CPU / cores).
timed() {
  local label="$1" status log
  shift
  log="$tmp/$(echo "$label" | tr -c 'A-Za-z0-9\n' '_').log"
  set +e
  { time "$@" >"$log" 2>&1; } 2>"$log.time"
  status=$?
  set -e
  read -r real user sys <"$log.time"
  local s=${real%.*} cpu
  cpu=$(awk -v u="$user" -v s="$sys" 'BEGIN {printf "%d", u + s}')
  printf '%-32s %3d min %02d s wall, %3d min %02d s CPU  (exit %d; load at the end %s)\n' \
    "$label" $((s / 60)) $((s % 60)) $((cpu / 60)) $((cpu % 60)) "$status" "$(load)"
  if ((status != 0)); then
    tail -n 30 "$log" >&2
  fi
  return "$status"
}
TIMEFORMAT='%R %U %S'

failed=0
echo "fresh clone of $commit in $clone"
echo "machine: $machine; load before: $(load); $(date -u '+%d %b %Y %H:%M UTC')"
echo "rustc: $(rustc --version)"
if $ci; then
  timed "CI=true bash .ci/run" env CI=true bash .ci/run || failed=1
  grep '^ci: ' "$tmp"/CI_true_bash__ci_run.log || true
else
  timed "cargo run --release -- demo" cargo run --release -- demo || failed=1
  timed "cargo test --workspace --locked" cargo test --workspace --locked || failed=1
  echo "tests run: $(grep -o '^test result: ok\. [0-9]*' "$tmp"/cargo_test___workspace___locked.log |
    awk '{n += $4} END {print n}')"
fi
if $keep; then
  echo "kept: $tmp (logs: $tmp/*.log)"
fi
exit "$failed"
