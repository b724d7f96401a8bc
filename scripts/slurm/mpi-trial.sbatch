#!/usr/bin/env bash
# A run in MPI's data-parallel mode: every trial of SPEC on all the job's tasks together, each
# task (rank) its block of the workers' episodes and gradient chunks; rank 0 writes OUT. The
# datasets equal a single-process run's (docs/scale.md).
#   sbatch --ntasks=19 scripts/slurm/mpi-trial.sbatch SPEC OUT [im3hrl run options]
# For a sweep of many trials, --mpi trials (one rank per trial) or sweep-array.sbatch is cheaper:
# data mode exchanges every chunk's gradients at every update.
# Pre-emption: on USR1 (from --signal below, or `scancel --batch --signal=USR1`) or TERM the run
# is stopped (mpirun passes the signal on; the ranks stop together at the next rollout call, the
# .part kept and marked failed) and the job requeued; the requeued job resumes from the trials'
# checkpoints (rank 0 writes them: long specs every 10 epochs by default, or
# IM3HRL_CHECKPOINT_EVERY=K) when there are any, else runs them again from the start.
# Environment: IM3HRL (the engine; default build/im3hrl), MPIRUN (default mpirun),
# IM3HRL_CHECKPOINT_EVERY (epochs between checkpoints; unset: the run's default).
#SBATCH --job-name=im3hrl-mpi
#SBATCH --requeue
#SBATCH --open-mode=append
#SBATCH --signal=B:USR1@300
#SBATCH --cpus-per-task=1
#SBATCH --output=im3hrl-mpi-%j.log
set -uo pipefail
if [ $# -lt 2 ]; then
  echo "usage: sbatch --ntasks=K scripts/slurm/mpi-trial.sbatch SPEC OUT [run options]" >&2
  exit 2
fi
spec=$1
out=$2
shift 2
im3hrl=${IM3HRL:-build/im3hrl}
mpirun=${MPIRUN:-mpirun}
ranks=${SLURM_NTASKS:-1}
echo "$spec on $ranks ranks -> $out (attempt $((${SLURM_RESTART_COUNT:-0} + 1)), $(date -u +%FT%TZ))"
extra=()
[ "$(id -u)" = 0 ] && extra=(--allow-run-as-root)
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
  echo "signal received: stopping the run and requeueing $SLURM_JOB_ID"
  [ -n "$run_pid" ] && kill -TERM "$run_pid" 2>/dev/null && wait "$run_pid"
  scontrol requeue "$SLURM_JOB_ID"
  exit 0
}
trap preempted USR1 TERM

"$mpirun" "${extra[@]}" -np "$ranks" "$im3hrl" run "$spec" --mpi data --out "$out" \
  --quiet "${checkpoints[@]}" "$@" &
run_pid=$!
wait "$run_pid"
status=$?
echo "run exited with $status"
exit "$status"
