#!/usr/bin/env bash
# Runs a study — every spec in experiments/NAME/ in name order — and draws its figures and report.
#   scripts/run-study.sh paper_small                      every figure's spec at the 2-core scale
#   scripts/run-study.sh paper_small --only fig10 --only fig11     some of them
#   scripts/run-study.sh paper --threads 16               anything after NAME goes to `im3hrl run`
#   scripts/run-study.sh paper_small --keep-complete      keep complete files of any build
# Result files: results/NAME/<spec>.h5; figures, report.md and CSV tables: results/NAME/figures/.
# A spec whose complete result file was written by this build from the same effective spec is
# skipped (`im3hrl run --reuse`), so an interrupted study carries on where it stopped when the
# same command is run again; the spec that was interrupted resumes from its checkpoints (`im3hrl
# run --resume`: specs of >= 100 epochs write one every 10 epochs by default; bit-identical to an
# uninterrupted run), or starts over without them (its .part is kept aside).
# A complete file from another build or spec is not overwritten: `im3hrl run` stops with exit 2
# (pass --force to rerun it). --keep-complete keeps a complete file of the same effective spec
# whichever build wrote it (`im3hrl run --reuse-any-build`): a study carried over several
# sittings and commits; each file records its build and the report names each file's commit. Environment: IM3HRL (the engine, default build/im3hrl),
# IM3HRL_STUDIES (default experiments), IM3HRL_RESULTS (default results).
set -euo pipefail
cd "$(dirname "$0")/.."
usage() {
  echo "usage: scripts/run-study.sh NAME [--only PREFIX]... [--keep-complete] [im3hrl run options]" >&2
}
if [ $# -lt 1 ] || [ "${1#-}" != "$1" ]; then
  usage
  exit 2
fi
name=$1
shift
studies=${IM3HRL_STUDIES:-experiments}
if [ ! -d "$studies/$name" ]; then
  echo "run-study.sh: no study $studies/$name; studies:" \
    "$(cd "$studies" && for d in */; do [ -n "$(ls "$d"*.toml 2>/dev/null)" ] && printf '%s ' "${d%/}"; done)" >&2
  exit 2
fi
only=()
pass=()
reuse=--reuse
while [ $# -gt 0 ]; do
  case $1 in
    --only)
      [ $# -ge 2 ] || { usage; exit 2; }
      only+=("$2")
      shift 2
      ;;
    --keep-complete)
      reuse=--reuse-any-build
      shift
      ;;
    *)
      pass+=("$1")
      shift
      ;;
  esac
done
specs=()
for spec in "$studies/$name"/*.toml; do
  base=$(basename "$spec" .toml)
  if [ ${#only[@]} -gt 0 ]; then
    keep=0
    for prefix in "${only[@]}"; do
      if [ "${base#"$prefix"}" != "$base" ]; then keep=1; fi
    done
    [ $keep = 1 ] || continue
  fi
  specs+=("$spec")
done
if [ ${#specs[@]} -eq 0 ]; then
  echo "run-study.sh: no spec of $studies/$name matches ${only[*]}" >&2
  exit 2
fi
# An interrupted spec carries on from its checkpoints (trials without one start over).
resume=--resume
for arg in ${pass[@]+"${pass[@]}"}; do
  if [ "$arg" = --resume ]; then resume=; fi
done
engine=${IM3HRL:-build/im3hrl}
if [ ! -x "$engine" ]; then
  echo "run-study.sh: $engine not found: build first (scripts/build.sh) or set IM3HRL" >&2
  exit 2
fi
# Every spec is validated before the first one runs: a typo in the last spec of a long study
# must not wait hours to be found.
for spec in "${specs[@]}"; do "$engine" validate "$spec" > /dev/null; done
out=${IM3HRL_RESULTS:-results}/$name
mkdir -p "$out"
for spec in "${specs[@]}"; do
  echo "== $spec"
  "$engine" run "$spec" "$reuse" $resume --out "$out/$(basename "$spec" .toml).h5" \
    ${pass[@]+"${pass[@]}"}
done
/usr/bin/python3 analysis/figures.py "$out" --out "$out/figures"
