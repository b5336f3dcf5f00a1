#!/usr/bin/env bash
# The README's main job: installs what is missing, builds modnav and runs the end-to-end demo on
# its embedded default: two generated apartments with rare named objects, a long-tail episode
# dataset, the oracle, frontier (VLFM-style), random, IMPRINT and IMPRINT-static policies, and the
# thesis-shaped tables (out/demo/tables.md), per-episode pictures and a similarity map.
# Extra arguments go to `modnav demo` (e.g. --encoder efficientnet).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup-deps.sh
source scripts/env.sh
cargo build --release --quiet -p modnav_cli
./target/release/modnav demo --out out/demo "$@"
