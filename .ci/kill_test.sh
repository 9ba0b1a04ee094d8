#!/usr/bin/env bash
# kill -9 at 20 random instants of `solve problems/ladder.json` into a folder holding an earlier run's set; after
# each, the folder must hold the old set or the new one, whole (tests/kill_solve.rs). Takes a few minutes.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo test --release --locked --test kill_solve -- --ignored --nocapture
