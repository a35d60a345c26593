#!/usr/bin/env bash
# The whole test suite. Installs what it needs itself (cargo fetches crates).
set -euo pipefail
cd "$(dirname "$0")/.."
cargo test --workspace --all-targets --locked 2>&1
cargo test --workspace --doc --locked 2>&1
