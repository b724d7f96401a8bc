#!/usr/bin/env bash
# One shard of a sweep per array task: `im3hrl run SPEC --shard i/n`, where n is the array's size.
#   sbatch --array=0-7 scripts/slurm/sweep-array.sbatch SPEC OUTDIR [im3hrl run options]
#   then, when every task is done (e.g. sbatch --dependency=afterok:JOBID --wrap "..."):
#   build/im3hrl merge OUTDIR/NAME.shard-*-of-8.h5 --out OUTDIR/NAME.h5
# Pre-emption: Slurm signals the batch shell (USR1 from --signal below or `scancel --signal=USR1
# --batch`, TERM at a pre-emption): the run is stopped cleanly (its .part kept, marked failed) and
# the task requeued; the requeued task skips a shard already complete (--reuse-any-build) and
# otherwise runs it again, its earlier .part moved aside: from its trials' last checkpoints when
# there are any (`run --resume`; long specs checkpoint every 10 epochs by default, or every K
# with IM3HRL_CHECKPOINT_EVERY=K; checkpointable algorithms only, docs/scale.md), else from the
# start. Either way the shard's numbers do not depend on how often it was interrupted.
# Environment: IM3HRL (the engine; default build/im3hrl under the submit directory),
# IM3HRL_CHECKPOINT_EVERY (epochs between checkpoints; unset: the run's default).
#SBATCH --job-name=im3hrl-shard
#SBATCH --requeue
#SBATCH --open-mode=append
#SBATCH --signal=B:USR1@300
#SBATCH --cpus-per-task=1
#SBATCH --output=im3hrl-shard-%A_%a.log
set -uo pipefail
if [ $# -lt 2 ] || [ -z "${SLURM_ARRAY_TASK_ID:-}" ]; then
  echo "usage: sbatch --array=0-(N-1) scripts/slurm/sweep-array.sbatch SPEC OUTDIR [run options]" >&2
  exit 2
fi
spec=$1
outdir=$2
shift 2
im3hrl=${IM3HRL:-build/im3hrl}
index=$((SLURM_ARRAY_TASK_ID - ${SLURM_ARRAY_TASK_MIN:-0}))
count=${SLURM_ARRAY_TASK_COUNT:?}
name=$(basename "$spec" .toml)
out=$outdir/$name.shard-$index-of-$count.h5
mkdir -p "$outdir"
echo "shard $index/$count of $spec -> $out (attempt $((${SLURM_RESTART_COUNT:-0} + 1)), $(date -u +%FT%TZ))"
checkpoints=()
if [ -n "${IM3HRL_CHECKPOINT_EVERY:-}" ]; then
  checkpoints=(--checkpoint-every "$IM3HRL_CHECKPOINT_EVERY")
fi
if [ -d "$out.ckpt" ]; then
  echo "resuming from the checkpoints in $out.ckpt"
  checkpoints+=(--resume)
fi

run_pid=
preempted() {
  echo "signal received: stopping the run and requeueing ${SLURM_ARRAY_JOB_ID}_${SLURM_ARRAY_TASK_ID}"
  [ -n "$run_pid" ] && kill -INT "$run_pid" 2>/dev/null && wait "$run_pid"
  scontrol requeue "${SLURM_ARRAY_JOB_ID}_${SLURM_ARRAY_TASK_ID}"
  exit 0
}
trap preempted USR1 TERM

"$im3hrl" run "$spec" --shard "$index/$count" --out "$out" --reuse-any-build --threads 1 \
  --quiet "${checkpoints[@]}" "$@" &
run_pid=$!
wait "$run_pid"
status=$?
# A trapped signal interrupts `wait` (status > 128) and the trap requeues; otherwise the run's own.
echo "run exited with $status"
exit "$status"
