#!/bin/bash
# Issue 18 item 5: is a plateaued run held back by its labels or by its reward learner? The run's final labelled
# pairs (its checkpoint) are trained on again with other reward settings (train_offline --checkpoint), and every
# model is scored like the campaign's final models: on 5000 pairs of 50 steps, one segment from the run's own last
# episodes, one from a walking run's (surf_score_reward --versus). Usage: run.sh RUN WALKING OUT
#   RUN      a finished campaign run folder with its checkpoint (e.g. docs/results/e2e-walker-beyond/qpa-s5)
#   WALKING  a run that walks, with its checkpoint (its last episodes are the versus segments)
#   OUT      the folder for the models, train_offline's output and scores.txt
# FOLDS (environment, default 5): train_offline --folds; 0 skips the held-out accuracy (SURF's rounds are long).
set -euo pipefail
main() {
  local run="$1" walking="$2" out="$3" root
  root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../../.." && pwd)
  local train="$root/devel/lib/surf_reward/train_offline" score="$root/devel/lib/surf_core/surf_score_reward"
  mkdir -p "$out"
  local method; method=$(sed -n 's/^method: //p' "$run/config.yaml")
  # variant name | train_offline arguments (the recorded run's settings unless --set says otherwise)
  local variants=()
  case "$method" in
    qpa|ppe|pebble_*) variants=(
      "recorded|--method qpa"
      "nostop|--method qpa --set qpa.stop_accuracy=0"
      "nostop_ensemble3|--method qpa --set qpa.stop_accuracy=0 --set reward.ensemble=3"
      "pebble_epochs|--method pebble --set reward.ensemble=3") ;;
    surf*) variants=(
      "recorded|--method surf"
      "supervised|--method supervised") ;;
    *) echo "run.sh: $run is a $method run: no variants for it" >&2; return 2 ;;
  esac
  local models=() v name args
  for v in "${variants[@]}"; do
    name="${v%%|*}" args="${v#*|}"
    if [ ! -f "$out/$name/checkpoint/reward.ckpt" ]; then
      rm -rf "$out/$name"
      # shellcheck disable=SC2086
      "$train" --checkpoint "$run" $args --folds "${FOLDS:-5}" --out "$out/$name" --quiet > "$out/$name.log" 2>&1
    fi
    models+=(--model "$out/$name")
    echo "$name: $args" >> "$out/variants.txt.tmp"
  done
  mv "$out/variants.txt.tmp" "$out/variants.txt"
  # The run's own final model first (index 0), then the variants in order.
  "$score" --model "$run" "${models[@]}" --episodes "$run/checkpoint/episodes.ckpt" \
    --versus "$walking/checkpoint/episodes.ckpt" --json "$out/scores.json" > "$out/scores.txt"
  cat "$out/variants.txt" "$out/scores.txt"
}
main "$@"; exit $?
