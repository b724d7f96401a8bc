#!/usr/bin/env bash
# A single-node Slurm on this machine, for trying the scripts in scripts/slurm/ without a cluster:
# munge, slurmctld and slurmd (Debian's slurm-wlm and munge) with their config, state and logs
# under DIR (default /tmp/im3hrl-slurm). Needs root (the daemons run as root here).
#   scripts/slurm/local-cluster.sh start [DIR]   install the packages if missing, start, wait
#   scripts/slurm/local-cluster.sh stop [DIR]
# Then: export SLURM_CONF=DIR/slurm.conf (start prints it) for sbatch, squeue, scancel.
set -euo pipefail
action=${1:-}
dir=${2:-/tmp/im3hrl-slurm}
conf=$dir/slurm.conf
case "$action" in
  start)
    if ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
      DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends slurm-wlm munge
    fi
    mkdir -p "$dir/state" "$dir/spool" /run/munge
    chown munge:munge /run/munge
    if [ ! -s /etc/munge/munge.key ]; then
      dd if=/dev/urandom of=/etc/munge/munge.key bs=1024 count=1 status=none
      chown munge:munge /etc/munge/munge.key
      chmod 400 /etc/munge/munge.key
    fi
    pgrep -x munged >/dev/null || su -s /bin/sh munge -c /usr/sbin/munged
    host=$(hostname -s)
    cat > "$conf" <<CONF
ClusterName=im3hrl-local
SlurmctldHost=$host
SlurmUser=root
AuthType=auth/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/backfill
MpiDefault=none
ReturnToService=2
JobRequeue=1
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/slurmctld.log
SlurmdLogFile=$dir/slurmd.log
NodeName=$host CPUs=$(nproc) State=UNKNOWN
PartitionName=local Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
    export SLURM_CONF=$conf
    pgrep -x slurmctld >/dev/null || slurmctld -c -f "$conf"
    pgrep -x slurmd >/dev/null || slurmd -f "$conf"
    for _ in $(seq 60); do
      if sinfo -h -o %T 2>/dev/null | grep -qE '^(idle|mixed|allocated)'; then
        echo "local Slurm up: export SLURM_CONF=$conf"
        exit 0
      fi
      sleep 1
    done
    echo "local-cluster.sh: the node did not come up; logs in $dir" >&2
    exit 1
    ;;
  stop)
    pkill -x slurmd || true
    pkill -x slurmctld || true
    echo "local Slurm stopped"
    ;;
  *)
    echo "usage: scripts/slurm/local-cluster.sh start|stop [DIR]" >&2
    exit 2
    ;;
esac
