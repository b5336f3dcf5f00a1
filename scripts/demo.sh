#!/usr/bin/env bash
# The README's main job: installs what is missing, builds modnav and runs the demo on its
# embedded default (for now: generate a two-floor synthetic apartment and describe it).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup-deps.sh
source scripts/env.sh
cargo build --release --quiet -p modnav_cli
OUT="${1:-out/demo}"
./target/release/modnav scene gen --seed 7 --rooms 4 --floors 2 --out "$OUT/dataset"
./target/release/modnav scene info "$OUT/dataset/scenes/synth_7.scene_instance.json"
