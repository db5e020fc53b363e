#!/usr/bin/env bash
# Seeds each fuzz target's corpus (fuzz/corpus/TARGET/) from the bundled files and the files a small run
# writes: terrains, field files, configurations, --set values, policy.json, weights, state.bin, gen specs.
# Usage: fuzz/seed-corpora.sh [MARSNAV_BINARY]
set -euo pipefail
cd "$(dirname "$0")/.."
bin="${1:-${CARGO_TARGET_DIR:-target}/release/marsnav}"
c=fuzz/corpus
mkdir -p "$c"/{ascii_terrain,field_json,toml_config,set_value,policy_json,safetensors,state_bin,gen_spec}
cp terrains/*.txt "$c/ascii_terrain/"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
for spec in gusev:16x12:3 jezero:10x10:1 pathfinder:12x12:4 phoenix:20x10:2; do
  IFS=: read -r preset cells seed <<<"$spec"
  "$bin" terrain generate --preset "$preset" --cells "$cells" --seed "$seed" --out "$work/$preset.json" 2>/dev/null
  cp "$work/$preset.json" "$c/field_json/$preset.json"
done
cp configs/*.toml "$c/toml_config/"
# Small networks and buffers keep the states and weights small (tens of kB), so that the fuzzer runs fast.
small=(--no-record --set 'dqn.hidden=[16,8]' --set 'high.hidden=[16,8]' --set dqn.buffer_size=100
  --set high.buffer_size=50)
"$bin" train --algo gdh-dqn --episodes 40 "${small[@]}" --set eval_every=20 --out "$work/run" >/dev/null 2>&1
"$bin" train --algo dqn-her --obs local --terrain gen:gusev:10x10:0-2 --episodes 20 "${small[@]}" \
  --set eval_every=10 --out "$work/local" >/dev/null 2>&1
for run in run local; do
  cp "$work/$run/config.toml" "$c/toml_config/$run.toml"
  cp "$work/$run/policy/policy.json" "$c/policy_json/$run.json"
  cp "$work/$run/state.bin" "$c/state_bin/$run.bin"
  # The first byte picks the sizes the weights are read for (fuzz_targets/safetensors.rs).
done
# The first byte picks the sizes the weights are read for (fuzz_targets/safetensors.rs).
{ printf '\x00'; cat "$work/run/policy/model.safetensors"; } >"$c/safetensors/run-low"
{ printf '\x01'; cat "$work/run/policy/level-1.safetensors"; } >"$c/safetensors/run-high"
{ printf '\x02'; cat "$work/local/policy/model.safetensors"; } >"$c/safetensors/local-low"
i=0
for s in dqn.gamma=0.9 hier.levels=3 sensing.window=4 'pool.fields="gen:gusev:30x30:0-9"' \
  physics.drive.max_speed=1.5 her.strategy=final episodes=100 hier.window_radius=5 'dqn.hidden=[64,32]'; do
  printf '%s' "$s" >"$c/set_value/$i"; i=$((i + 1))
done
i=0
for s in gen:gusev:30x30:5 gen:jezero:12x8:0-3 gen:pathfinder:20x20:7 gen:insight gen:phoenix:9x9:2-2; do
  printf '%s' "$s" >"$c/gen_spec/$i"; i=$((i + 1))
done
echo "seeded $(find "$c" -type f | wc -l) files into $c"
