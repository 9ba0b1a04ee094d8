#!/usr/bin/env bash
# kill -9 at 20 random instants of each of `solve`, `simulate` and `study` on problems/ladder.json, into a folder
# holding an earlier run's set; after each, the folder must hold the old set or the new one, whole, and the next run
# leaves nothing beside it (tests/kill_outputs.rs). Takes a few minutes.
set -euo pipefail
cd "$(dirname "$0")/.."
# POSTURE_OPT_RELEASE_TEST_FEATURES (set by .ci/run): the features of the release test build to share.
features=()
if [ -n "${POSTURE_OPT_RELEASE_TEST_FEATURES:-}" ]; then features=(--features "$POSTURE_OPT_RELEASE_TEST_FEATURES"); fi
cargo test --release --locked "${features[@]}" --test kill_outputs -- --ignored --nocapture
