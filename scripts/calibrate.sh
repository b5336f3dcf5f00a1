#!/usr/bin/env bash
# Measures IMPRINT's navigate thresholds on a calibration split whose scenes are disjoint from the
# demo's (generated apartments seeds 101 and 102, not the demo's 1 and 2), for every encoder and
# query mode, and writes them with their source (`modnav calibrate --write`):
# assets/calibration/{appearance,efficientnet-lite0,conse}.toml (appearance: compiled in; the others:
# applied to the installed model.toml by scripts/setup-deps.sh). ~5 minutes on 2 cores.
# `--force`: a threshold is written even where goal and non-goal frames are not separable (the
# AUC's 95 % interval reaches 0.5; `modnav calibrate` says so loudly and refuses without it), so
# that every policy has one; its recorded source then says "NOT separable", and so does every
# summary that uses it.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup-deps.sh
source scripts/env.sh
cargo build --release --quiet -p modnav_cli
out=out/calibration
m=./target/release/modnav
for seed in 101 102; do
  [ -f "$out/synth/scenes/synth_$seed.scene_instance.json" ] || $m scene gen --seed "$seed" --rooms 4 --out "$out/synth" >/dev/null
done
[ -f "$out/dataset/val.json.gz" ] || $m dataset build --rare --los raycast --seed 0 --scenes "$out/synth" --out "$out/dataset" --cache "$out/cache" >/dev/null
for run in appearance:image efficientnet:image conse:image conse:text conse:both; do
  enc=${run%%:*}; mode=${run##*:}
  echo "[calibrate] $enc $mode" >&2
  $m calibrate --dataset "$out/dataset/val.json.gz" --scenes "$out/synth" --cache "$out/cache" \
    --encoder "$enc" --query-mode "$mode" --episodes 48 --write --force | tail -1
done
# The installed manifests get the new values (the set-up step applies the records).
bash scripts/setup-deps.sh
