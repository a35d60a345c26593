#!/usr/bin/env bash
# Runs every cargo-fuzz target of fuzz/ for SECONDS each (default 60),
# starting from the committed seed corpus in fuzz/corpus/<target>/.
# Needs a nightly toolchain; installs cargo-fuzz if it is missing. Without a
# nightly toolchain it prints why and exits 0 (CI must not fail for lack of
# a toolchain). A crash fails the script and leaves the input in
# fuzz/artifacts/<target>/.
#
#   scripts/fuzz.sh          # 60 s per target
#   scripts/fuzz.sh 600      # 10 minutes per target
#   FUZZ_SEED=$RANDOM scripts/fuzz.sh   # another random stream (default seed 1, so CI is repeatable)
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-60}"

if ! rustup toolchain list 2>/dev/null | grep -q '^nightly'; then
  echo "== fuzz: skipped (no nightly toolchain; install one with 'rustup toolchain install nightly')"
  exit 0
fi
if ! cargo +nightly fuzz --version >/dev/null 2>&1; then
  echo "== fuzz: installing cargo-fuzz"
  cargo install cargo-fuzz --locked
fi

# The grown corpus goes to a scratch directory: the committed corpus stays
# the small seed set. Valid inputs may be expensive by design (an ISO 8608
# road of 45 km takes ~10 s under the sanitizer and up to 2^26 samples are
# allowed), so the per-input timeout and memory limit are generous: only a
# hang or a runaway allocation counts as a crash.
work="${CARGO_TARGET_DIR:-target}/fuzz-corpus"
for target in $(cargo +nightly fuzz list --fuzz-dir fuzz); do
  echo "== fuzz: $target for ${seconds} s"
  mkdir -p "$work/$target"
  cargo +nightly fuzz run --fuzz-dir fuzz "$target" "$work/$target" "fuzz/corpus/$target" -- \
    -seed="${FUZZ_SEED:-1}" -max_total_time="$seconds" -max_len=4096 -rss_limit_mb=6144 -timeout=120 -print_final_stats=1 2>&1 | tail -n 20
done
echo "== fuzz: no crash"
