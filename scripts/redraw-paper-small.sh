#!/usr/bin/env bash
# Redraws every committed figure, report and table of docs/results/paper_small/ from the result
# files committed beside them (the recipes of docs/studies.md, in one command). Deterministic:
# a second run rewrites the same bytes. Needs build/im3hrl (for merge) and Debian's python3.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
im3hrl=${IM3HRL:-$root/build/im3hrl}
py=/usr/bin/python3
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cd docs/results/paper_small

# The main figures and figures/report.md: each study's files joined into one file first.
mkdir -p "$tmp/paper_small"
"$im3hrl" merge fig10_5k.h5 fig10_5k_s23.h5 --any-build --out "$tmp/paper_small/fig10_5k.h5" > /dev/null
"$im3hrl" merge fig10_8k.h5 fig10_8k_her.h5 fig10_8k_s23.h5 fig10_8k_s23_her.h5 --any-build \
  --out "$tmp/paper_small/fig10_8k.h5" > /dev/null
"$im3hrl" merge fig09_15k_s0.h5 fig09_15k_s1.h5 --out "$tmp/paper_small/fig09_15k.h5" > /dev/null
cp fig06_5k.h5 fig11_5k.h5 "$tmp/paper_small/"
"$py" "$root/analysis/figures.py" "$tmp/paper_small" --out figures

# The proposer ablation: its report and three figures (the merged file named as the report names it).
"$im3hrl" merge fig10_8k.h5 fig10_8k_proposer.h5 --any-build --out /tmp/prop.h5 --force > /dev/null
"$py" "$root/analysis/figures.py" /tmp/prop.h5 --out "$tmp/prop"
cp "$tmp/prop/report.md" figures_proposer/
for f in success.png proposals_IM3HRL.png proposals_IM3HRL-no_action_l2.png; do
  cp "$(find "$tmp/prop" -name "$f" | head -1)" figures_proposer/
done
rm -f /tmp/prop.h5

# Figs. 12 and 13: the sweeps and, joined, the per-module figures and reports.
common=(--threshold 0.3 --window 5 --train-metric critic_loss --train-metric high_q_mean
  --train-metric fgrs_positive --train-metric proposal_spread_push)
"$py" "$root/analysis/compare_methods.py" fig10_8k.h5 fig10_8k_s23.h5 fig12_8k_eps0_2.h5 \
  fig12_8k_eps0_2_s23.h5 fig12_8k_eps0_3.h5 fig12_8k_eps0_5.h5 --method IM3HRL-eps0_2 \
  --method IM3HRL-eps0_3 --method IM3HRL --method IM3HRL-eps0_5 "${common[@]}" --out fig12_8k
"$py" "$root/analysis/figures.py" fig10_8k.h5 fig10_8k_s23.h5 fig12_8k_eps0_2.h5 \
  fig12_8k_eps0_2_s23.h5 fig12_8k_eps0_3.h5 fig12_8k_eps0_5.h5 --join paper_small_fig12_8k \
  --method IM3HRL --method IM3HRL-eps0_2 --method IM3HRL-eps0_3 --method IM3HRL-eps0_5 \
  --out figures_fig12_8k
"$py" "$root/analysis/compare_methods.py" fig10_8k.h5 fig10_8k_s23.h5 fig13_8k_x0_6.h5 \
  fig13_8k_x0_7.h5 fig13_8k_x0_9.h5 --method IM3HRL-x0_6 --method IM3HRL-x0_7 --method IM3HRL \
  --method IM3HRL-x0_9 "${common[@]}" --out fig13_8k
"$py" "$root/analysis/figures.py" fig10_8k.h5 fig10_8k_s23.h5 fig13_8k_x0_6.h5 \
  fig13_8k_x0_7.h5 fig13_8k_x0_9.h5 --join paper_small_fig13_8k --method IM3HRL \
  --method IM3HRL-x0_6 --method IM3HRL-x0_7 --method IM3HRL-x0_9 --out figures_fig13_8k
# The FGRS controls' seeds 0-3 beside IM3HRL's, IM3HRL-HER's and CURIOUS's.
"$py" "$root/analysis/compare_methods.py" fig10_8k.h5 fig10_8k_her.h5 fig10_8k_s23.h5 \
  fig10_8k_s23_her.h5 fig10_controls_untrained_s*.h5 fig10_controls_her_k24_s[0-3].h5 \
  fig10_controls_noise_s[0-3].h5 fig10_controls_h1_s[0-3].h5 fig10_controls_h5_s[0-3].h5 \
  --method IM3HRL --method IM3HRL-HER --method CURIOUS --method IM3HRL-untrained \
  --method IM3HRL-HER-k24 --method IM3HRL-noise --method IM3HRL-h1 --method IM3HRL-h5 \
  --threshold 0.3 --window 5 \
  --train-metric fgrs_positive --train-metric fgrs_goal_shift --train-metric her_positive \
  --train-metric original_goal_rows --out fig10_controls
rm -f fig10_controls/*.pdf
# The pre-registered test as the study stands (docs/studies.md, "Pre-registered"; it names the
# runs still missing and says "interim" until there are none).
preregistered=(fig10_8k.h5 fig10_8k_her.h5 fig10_8k_s23*.h5 fig10_8k_*_s[4-7].h5 fig10_controls_*.h5)
"$py" "$root/analysis/preregistered.py" "${preregistered[@]}" --out preregistered
# Its figures: every Fig. 10 run of seeds 0-7 and the controls joined (--any-spec: the later
# files' method tables carry the control keys at their defaults); the final comparison's success
# curves, summary and performance profile, with the report.
"$py" "$root/analysis/figures.py" "${preregistered[@]}" \
  --join paper_small_fig10_preregistered --any-spec \
  --method IM3HRL --method IM3HRL-HER --method CURIOUS --method IM3HRL-untrained \
  --method IM3HRL-HER-k24 --method IM3HRL-noise --method IM3HRL-h1 --method IM3HRL-h5 \
  --out "$tmp/pre" > /dev/null
mkdir -p preregistered
cp "$tmp/pre/report.md" preregistered/figures_report.md
for f in success summary performance_profile; do
  cp "$tmp/pre/paper_small_fig10_preregistered/$f.png" preregistered/
done
# The goal-slot A/B (docs/algorithms.md, "Frozen goal slots"), both arms from one binary.
"$py" "$root/analysis/compare_methods.py" goal_mask_curious_s[0-3].h5 \
  goal_mask_curious_mask_s[0-3].h5 --method CURIOUS --method CURIOUS-mask --threshold 0.3 \
  --window 5 --train-metric critic_loss --train-metric q_mean --out goal_mask > /dev/null
echo "redrawn: docs/results/paper_small/{figures,figures_proposer,fig12_8k,figures_fig12_8k,fig13_8k,figures_fig13_8k,fig10_controls,preregistered,goal_mask}"
