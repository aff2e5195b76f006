#!/usr/bin/env bash
# Takes the nine finished runs of the 2026-12-12…16 walker-walk campaign (SAC, PEBBLE and SURF, seeds 1–3; the
# same protocol: 100 oracle queries, 10 every 20k steps, 500k steps, preset fast, precision auto = bf16, on an
# AVX512-BF16 EPYC) into this campaign as <method>-s<seed>/ folders with an imported.md, which scripts/multiseed
# counts as done. Why that is sound: README.md here ("Runs taken over"). Run from the repository root; it
# refuses to overwrite a folder.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/../../.."
dest=docs/results/e2e-walker-beyond
take() {  # method seed source-folder
  local method="$1" seed="$2" src="docs/results/$3" to="$dest/$1-s$2" f
  [ ! -e "$to" ] || { echo "import: $to exists, not overwritten" >&2; exit 1; }
  mkdir -p "$to"
  for f in eval feedback train config; do
    local ext=csv; [ "$f" = config ] && ext=yaml
    [ -f "$src/$method-s$seed-$f.$ext" ] && cp "$src/$method-s$seed-$f.$ext" "$to/$f.$ext"
  done
  if [ ! -f "$to/config.yaml" ]; then  # not kept for the earliest runs: today's resolution of the same options
    { echo "# resolved configuration, regenerated for this imported run (its own was not kept) by"
      echo "# scripts/run --method $method --seed $seed --preset fast --budget 100 --per-round 10 --interval 20000 --steps 500000 --print-config"
      echo "# at commit $(git rev-parse --short HEAD); the run itself was made at commit $4"
      scripts/run --method "$method" --seed "$seed" --preset fast --budget 100 --per-round 10 --interval 20000 \
        --steps 500000 --print-config; } > "$to/config.yaml"
  fi
  cat > "$to/imported.md" <<MD
# $method seed $seed: imported from \`$src/\`

A finished run of the 2026-12-12…16 walker-walk campaign (same protocol as this one; see that folder's README.md),
copied here on $(date -u +%Y-%m-%d) by \`import_2026-12-16_runs.sh\`: $(cd "$to" && ls | grep -v imported.md | tr '\n' ' ')
It has no run.log, checkpoint or reward_scores.csv (not kept). Why it counts as this campaign's run: ../README.md,
"Runs taken over".
MD
  echo "import: $to <- $src"
}
take sac 1 e2e-v2-2026-12-12-session4 6e8d8a9
take pebble 1 e2e-v2-2026-12-12-session4 6e8d8a9
take surf 1 e2e-v2-2026-12-12-session3 -
take sac 2 e2e-v2-2026-12-16-session6 -
take surf 2 e2e-v2-2026-12-16-session6 -
take pebble 2 e2e-v2-2026-12-16-session5 -
take pebble 3 e2e-v2-2026-12-16-session5 -
take sac 3 e2e-v2-2026-12-16-session7 -
take surf 3 e2e-v2-2026-12-16-session7 -
