#!/usr/bin/env bash
# A fixed set of small runs — flat, shaped, hierarchical (two and three levels, with and without
# hindsight), a pool, local observations and the physics world — whose curves, evaluations and weights
# a refactoring must leave byte for byte as they were. Writes OUT/NAME/ and prints one SHA-256 line per
# compared file; run it before and after a change on the same machine and diff the two listings.
# Usage: .ci/same-runs.sh MARSNAV_BINARY OUT
set -euo pipefail
bin="$1"
out="$2"
mkdir -p "$out"
run() {
  local name="$1"
  shift
  "$bin" train "$@" --no-record --out "$out/$name" >/dev/null 2>&1
}
run flat        --algo dqn-her --episodes 600 --seed 1
run shape       --algo dqn-shape --episodes 400 --seed 2
run dqn         --algo dqn --episodes 300
run h-dqn       --algo h-dqn --levels 2 --episodes 400
run gdh-3       --algo gdh-dqn --levels 3 --terrain paper-20x20 --episodes 600
run pool        --algo gdh-dqn --levels 2 --terrain gen:gusev:20x20:0-7 --episodes 600 --set eval_every=200
run local-gdh   --algo gdh-dqn --obs local --terrain gen:gusev:20x20:0-9 --episodes 400 --set eval_every=200
run local-her   --algo dqn-her --obs local --terrain gen:gusev:20x20:0-9 --episodes 400 --set eval_every=200
run physics     --algo dqn-her --env physics --episodes 120 --set eval_every=60
cd "$out"
find . -type f \( -name curve.csv -o -name eval.csv -o -name '*.safetensors' \) | sort | xargs sha256sum
