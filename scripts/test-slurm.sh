#!/usr/bin/env bash
# Slurm end to end on a single-node Slurm started here (scripts/slurm/local-cluster.sh; root):
# a 2-task array of a tiny CURIOUS spec with checkpoints every epoch
# (scripts/slurm/sweep-array.sbatch), one task pre-empted with `scancel --batch --signal=USR1`
# while it runs, requeued and resumed from its checkpoint, then the two shards merged and
# compared with a single-process run of the same spec: every /trials dataset must be equal.
# Then (with MPI) a 2-task job of scripts/slurm/mpi-trial.sbatch (one trial in MPI's data mode,
# checkpoints every epoch), pre-empted likewise, requeued, resumed and compared the same way; and
# a 2-task IM3HRL job of scripts/slurm/im3hrl-paper.sbatch (worker chunks, FGRS, the ensemble
# and the proposer active) likewise.
# Not part of CI (starting Slurm takes a while); docs/scale.md. Prints PASS or FAIL lines; exit 0
# only if everything passed. Environment: IM3HRL (default build/im3hrl), SLURM_DIR (default
# /tmp/im3hrl-slurm).
set -euo pipefail
cd "$(dirname "$0")/.."
im3hrl=${IM3HRL:-build/im3hrl}
slurm_dir=${SLURM_DIR:-/tmp/im3hrl-slurm}
scripts/slurm/local-cluster.sh start "$slurm_dir"
export SLURM_CONF=$slurm_dir/slurm.conf
work=$(mktemp -d /tmp/im3hrl-slurm-test.XXXXXX)
spec=tests/experiments/checkpoint.toml
budget=(--set schedule.epochs=800)  # ~10 s per shard: long enough to be pre-empted mid-run
failed=0
same_datasets() {  # same_datasets A.h5 B.h5: every /trials dataset and the spec equal
  /usr/bin/python3 - "$1" "$2" <<'PY'
import sys
import h5py
import numpy as np
a, b = h5py.File(sys.argv[1], "r"), h5py.File(sys.argv[2], "r")
names = []
a.visititems(lambda n, o: names.append(n) if isinstance(o, h5py.Dataset) else None)
names = [n for n in names if n.startswith("trials/")]
differ = [n for n in names if n not in b or not np.array_equal(a[n][()], b[n][()], equal_nan=a[n].dtype.kind == "f")]
print(f"{len(names)} datasets compared, {len(differ)} differ {differ[:5]}; spec equal: {a.attrs['spec'] == b.attrs['spec']}")
sys.exit(0 if names and not differ and a.attrs["spec"] == b.attrs["spec"] else 1)
PY
}
check() {  # check NAME COMMAND...
  if "${@:2}"; then echo "PASS $1"; else echo "FAIL $1"; failed=1; fi
}
# preempt_and_wait JOB TARGET FILE: once FILE exists (a run under way), pre-empts TARGET (the job
# or one of its array tasks) as Slurm does before a time limit, then waits until JOB has left the
# queue (requeued, run again and finished; Slurm holds a requeued job two to three minutes).
preempt_and_wait() {
  local job=$1 target=$2 file=$3
  for _ in $(seq 240); do [ -e "$file" ] && break; sleep 0.5; done
  sleep 2  # well inside the run
  scancel --batch --signal=USR1 "$target"
  echo "pre-empted $target"
  for _ in $(seq 600); do
    squeue -h -j "$job" 2>/dev/null | grep -q . || break
    sleep 1
  done
}
# An MPI job (NAME, JOB id, LOG), pre-empted once its first CHECKPOINT exists: requeued, resumed
# from the checkpoints and equal to the SINGLE-process run in its result OUT.
preempt_requeue_compare() {
  local name=$1 job=$2 log=$3 checkpoint=$4 single=$5 out=$6
  preempt_and_wait "$job" "$job" "$checkpoint"
  check "the pre-empted $name was requeued and ran again" grep -q "attempt 2" "$log"
  check "its second attempt resumed from the checkpoints" grep -q "resuming from the checkpoints" \
    "$log"
  check "the $name's result equals the single-process run" same_datasets "$single" "$out"
  echo "$name log: $log"
}

"$im3hrl" run "$spec" --quiet --threads 2 "${budget[@]}" --out "$work/single.h5"
job=$(sbatch --parsable --array=0-1 --chdir="$PWD" --output="$work/task-%a.log" \
  --export=ALL,IM3HRL="$im3hrl",IM3HRL_CHECKPOINT_EVERY=1 scripts/slurm/sweep-array.sbatch "$spec" "$work/shards" \
  "${budget[@]}")
echo "submitted array job $job; work in $work"
part=$work/shards/checkpoint.shard-1-of-2.h5.part
preempt_and_wait "$job" "${job}_1" "$part"

check "the pre-empted task was requeued and ran again" grep -q "attempt 2" "$work/task-1.log"
check "its interrupted attempt was kept aside" test -e "$part.1"
check "the second attempt resumed from a checkpoint" grep -q "resuming from the checkpoints" \
  "$work/task-1.log"
check "task 0 ran once" test "$(grep -c "^shard 0/2" "$work/task-0.log")" = 1
check "both shards are complete" test -e "$work/shards/checkpoint.shard-0-of-2.h5" -a \
  -e "$work/shards/checkpoint.shard-1-of-2.h5"
check "merge" "$im3hrl" merge "$work/shards/checkpoint.shard-0-of-2.h5" \
  "$work/shards/checkpoint.shard-1-of-2.h5" --out "$work/merged.h5"
check "the merged file equals the single-process run" same_datasets "$work/single.h5" "$work/merged.h5"
echo "task logs: $work/task-0.log $work/task-1.log"

if command -v mpirun > /dev/null; then
  one_trial=(--set experiment.seeds=[0])
  "$im3hrl" run "$spec" --quiet --threads 1 "${budget[@]}" "${one_trial[@]}" --out "$work/mpi-single.h5"
  mpi_job=$(sbatch --parsable --ntasks=2 --chdir="$PWD" --output="$work/mpi.log" \
    --export=ALL,IM3HRL="$im3hrl",IM3HRL_CHECKPOINT_EVERY=1 scripts/slurm/mpi-trial.sbatch \
    "$spec" "$work/mpi.h5" "${budget[@]}" "${one_trial[@]}")
  echo "submitted MPI job $mpi_job"
  preempt_requeue_compare "MPI job" "$mpi_job" "$work/mpi.log" "$work/mpi.h5.ckpt/trial_0.h5" \
    "$work/mpi-single.h5" "$work/mpi.h5"

  # IM3HRL with worker chunks through scripts/slurm/im3hrl-paper.sbatch at test scale: FGRS, the
  # ensemble and the proposer active, 2 ranks, pre-empted, requeued, resumed.
  im3hrl_spec=tests/experiments/im3hrl_fetch.toml
  im3hrl_set=(--set schedule.epochs=150 --set method.IM3HRL.worker_chunks=true)
  "$im3hrl" run "$im3hrl_spec" --quiet --threads 1 --seed 0 "${im3hrl_set[@]}" \
    --out "$work/im3hrl-single.h5"
  im3hrl_job=$(sbatch --parsable --ntasks=2 --cpus-per-task=1 --time=10 --chdir="$PWD" \
    --output="$work/im3hrl.log" \
    --export=ALL,IM3HRL="$im3hrl",IM3HRL_SPEC="$im3hrl_spec" scripts/slurm/im3hrl-paper.sbatch \
    0 "$work/im3hrl" "${im3hrl_set[@]}")
  echo "submitted IM3HRL job $im3hrl_job"
  im3hrl_out=$work/im3hrl/im3hrl_fetch_im3hrl_s0.h5
  preempt_requeue_compare "IM3HRL job" "$im3hrl_job" "$work/im3hrl.log" \
    "$im3hrl_out.ckpt/trial_0.h5" "$work/im3hrl-single.h5" "$im3hrl_out"
fi
exit $failed
