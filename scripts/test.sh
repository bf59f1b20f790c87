#!/usr/bin/env bash
# Runs every test of deckvib: unit, validation, end-to-end. Installs what the tests need.
set -euo pipefail
cd "$(dirname "$0")/.."
export SQLX_OFFLINE=true
cargo test --workspace --all-targets
cargo test --workspace --doc
