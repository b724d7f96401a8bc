#!/usr/bin/env bash
# One paper-scale IM3HRL trial (experiments/paper/fig10_fgrs_vs_her.toml: 19 workers × 256,
# 300 200 episodes, worker_chunks = true) in MPI's data mode: one rank per worker, each with
# --trial-threads = --cpus-per-task, FGRS, the proposer and DDPG shared out by worker chunk,
# checkpoints every epoch (950 episodes), requeued and resumed on pre-emption or at its time limit
# (scripts/slurm/mpi-trial.sbatch does the run, the signals and the requeue).
#   sbatch scripts/slurm/im3hrl-paper.sbatch SEED [OUTDIR] [im3hrl run options]
# from the repository's root (the job's working directory), writing OUTDIR/<spec name>_<method>
# _sSEED.h5 (OUTDIR default results; give it when passing run options). Override the #SBATCH
# lines on the command line (e.g. --nodes=2, --time). docs/scale.md projects ~5.5 h of updates on 19
# ranks from the measured serial fraction; the episodes come on top. One CPU per task: a rank
# that owns one worker's chunk finds little work for a second thread (docs/scale.md); with
# --cpus-per-task=2 pass --set defaults.fgrs_groups=2, so FGRS relabels each chunk in two groups
# that the two threads share (1.32x a one-thread trial in a short test, against 1.14x).
# Environment: IM3HRL_SPEC (default the paper's Fig. 10 spec), IM3HRL_METHOD (default IM3HRL),
# IM3HRL_CHECKPOINT_EVERY (default 1), and mpi-trial.sbatch's IM3HRL and MPIRUN.
#SBATCH --job-name=im3hrl-paper
#SBATCH --ntasks=19
#SBATCH --cpus-per-task=1
#SBATCH --time=24:00:00
#SBATCH --requeue
#SBATCH --open-mode=append
#SBATCH --signal=B:USR1@300
#SBATCH --output=im3hrl-paper-%j.log
set -uo pipefail
if [ $# -lt 1 ]; then
  echo "usage: sbatch scripts/slurm/im3hrl-paper.sbatch SEED [OUTDIR] [run options]" >&2
  exit 2
fi
seed=$1
outdir=${2:-results}
shift $(($# >= 2 ? 2 : 1))
spec=${IM3HRL_SPEC:-experiments/paper/fig10_fgrs_vs_her.toml}
method=${IM3HRL_METHOD:-IM3HRL}
export IM3HRL_CHECKPOINT_EVERY=${IM3HRL_CHECKPOINT_EVERY:-1}
mkdir -p "$outdir"
name=$(basename "$spec" .toml)
out=$outdir/${name}_$(echo "$method" | tr 'A-Z-' 'a-z_')_s$seed.h5
# exec: the batch shell's PID (the one --signal reaches) runs mpi-trial.sbatch's trap. Slurm runs
# a copy of this file from its spool, so the path is the working directory's.
exec bash scripts/slurm/mpi-trial.sbatch "$spec" "$out" --method "$method" --seed "$seed" \
  --trial-threads "${SLURM_CPUS_PER_TASK:-1}" "$@"
