#!/usr/bin/env bash
# The README's main job: installs what is missing, builds modnav and runs the demo on its
# embedded default (for now: generate a two-floor synthetic apartment, describe it, build its
# navmesh and draw it top-down to out/demo/navmesh.png).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup-deps.sh
source scripts/env.sh
cargo build --release --quiet -p modnav_cli
OUT="${1:-out/demo}"
./target/release/modnav scene gen --seed 7 --rooms 4 --floors 2 --out "$OUT/dataset"
./target/release/modnav scene info "$OUT/dataset/scenes/synth_7.scene_instance.json"
./target/release/modnav nav build "$OUT/dataset/scenes/synth_7.scene_instance.json" --agent-radius 0.18 --agent-height 0.88 --cache "$OUT/cache"
./target/release/modnav nav show "$OUT/dataset/scenes/synth_7.scene_instance.json" --agent-radius 0.18 --agent-height 0.88 --cache "$OUT/cache" --png "$OUT/navmesh.png"
