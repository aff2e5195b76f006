#!/bin/bash
# Issue 18 item 5: do a plateaued run's labels hold it back because they never showed standing? QPA s5 (624,
# crouched; its labels stood in 0.3 % of their steps) keeps its first rounds' labels, and its last rounds' are
# replaced by PPE s5's (946; same seed, so the same start) from rounds whose labels stood (round 9: 31 %, 8:
# 17 %, 7: 6 %, 6: 0.6 %, 5: 0) or, as the control with as many swapped labels, from rounds whose labels did not
# (4, 5, 6: 0, 0, 0.6 %). QPA s5's first 5 and first 7 rounds alone. And PPE s5's own labels, all, its first 7
# rounds', its last 3, and its first 7 with QPA s5's last 3. Every model is trained with QPA's settings as QPA s5 trained (train_offline --method qpa, the
# first source's configuration) on 100 labels, with three training seeds, and scored like the campaign's final
# models: 5000 pairs of 50 steps, one segment from QPA s5's last episodes, one from PPE s5's (surf_score_reward
# --versus; "prefers versus" = how often the model prefers the walking run's segment).
# Usage: run.sh [CAMPAIGN] [OUT]   (defaults: docs/results/e2e-walker-beyond, this folder). Needs both runs'
# checkpoints (not committed: this machine's).
set -euo pipefail
main() {
  local root
  root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../../.." && pwd)
  cd "$root"  # relative paths in the outputs
  local campaign="${1:-docs/results/e2e-walker-beyond}" out="${2:-docs/results/walker-label-swap}"
  local train=devel/lib/surf_reward/train_offline score=devel/lib/surf_core/surf_score_reward
  local plateau="$campaign/qpa-s5" walking="$campaign/ppe-s5"
  mkdir -p "$out/models"
  # name | --checkpoint sources (QPA s5 first: its configuration and episodes)
  local variants=(
    "own|$plateau"
    "last1_standing|$plateau@0-8 $walking@9"
    "last1_control|$plateau@0-8 $walking@6"
    "last3_standing|$plateau@0-6 $walking@7-9"
    "last3_control|$plateau@0-6 $walking@4-6"
    "last5_standing|$plateau@0-4 $walking@5-9"
    "own_first5|$plateau@0-4"
    "own_first7|$plateau@0-6"
    "walking_own|$walking"
    "walking_first7|$walking@0-6"
    "walking_last3|$walking@7-9"
    "walking_first7_plateau_last3|$walking@0-6 $plateau@7-9")
  local models=() v name sources seed args
  : > "$out/variants.txt.tmp"
  for v in "${variants[@]}"; do
    name="${v%%|*}" sources="${v#*|}"
    args=()
    for s in $sources; do args+=(--checkpoint "$s"); done
    for seed in 1 2 3; do
      if [ ! -f "$out/models/$name-t$seed/checkpoint/reward.ckpt" ]; then
        rm -rf "$out/models/$name-t$seed"
        "$train" "${args[@]}" --method qpa --seed "$seed" --folds 0 --out "$out/models/$name-t$seed" --quiet \
          > "$out/models/$name-t$seed.log" 2>&1
      fi
      models+=(--model "$out/models/$name-t$seed")
      echo "$name-t$seed: ${sources//$campaign\//}" >> "$out/variants.txt.tmp"
    done
  done
  mv "$out/variants.txt.tmp" "$out/variants.txt"
  "$score" "${models[@]}" --episodes "$plateau/checkpoint/episodes.ckpt" --versus "$walking/checkpoint/episodes.ckpt" \
    --json "$out/scores.json" > "$out/scores.txt"
  paste -d' ' <(sed 's/:.*//' "$out/variants.txt") <(tail -n +3 "$out/scores.txt" | head -n "$(( ${#models[@]} / 2 ))" | awk '{print $3, $4, $5}') \
    | column -t > "$out/summary.txt"
  cat "$out/variants.txt" "$out/scores.txt" "$out/summary.txt"
}
main "$@"; exit $?
