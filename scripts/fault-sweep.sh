#!/bin/bash
# scripts/fault-sweep.sh [BINARY] — the operator's fault sweep (docs/errors.md, "Faults"): about
# 40 faults a run can meet — a disk that fills at different moments (real small tmpfs mounts when
# run as root where mounting is allowed, else the ENOSPC preload of the test build), flipped
# bytes in checkpoints, kills at several moments, readers holding the file, odd folders and
# streams, memory limits — each on a small CURIOUS run (tests/experiments/checkpoint.toml, 60
# epochs). Prints one markdown row per case: exit code, first line of stderr, and whether data
# was lost (a run that ends 0 must equal the uninterrupted run; one that fails must leave no
# final file, files from before unchanged, and a .part that is readable or said not to be).
# Needs the build (build/im3hrl and build/tests/libim3hrl_enospc_preload.so) and h5py.
set -u
root="$(cd "$(dirname "$0")/.." && pwd)"
bin="${1:-$root/build/im3hrl}"
preload="$root/build/tests/libim3hrl_enospc_preload.so"
spec="$root/tests/experiments/checkpoint.toml"
py=/usr/bin/python3
work="$(mktemp -d /tmp/im3hrl_faults_XXXXXX)"
trap 'for m in "$work"/mnt_*; do umount "$m" 2>/dev/null; done; rm -rf "$work"' EXIT
cd "$work" || exit 1

run() {  # run OUT EXTRA... : the sweep's run, 60 epochs, one thread
  local out="$1"
  shift
  "$bin" run "$spec" --quiet --threads 1 --set schedule.epochs=60 "$@" --out "$out"
}
same() {  # same A B: every /trials dataset of A equals B's
  "$py" - "$1" "$2" <<'EOF'
import sys, h5py, numpy as np
def data(p):
    out = {}
    with h5py.File(p, "r") as f:
        f["trials"].visititems(lambda n, o: out.__setitem__(n, o[()]) if isinstance(o, h5py.Dataset) else None)
    return out
try:
    a, b = data(sys.argv[1]), data(sys.argv[2])
    sys.exit(0 if a.keys() == b.keys() and all(np.array_equal(a[k], b[k]) for k in a) else 1)
except Exception:
    sys.exit(1)
EOF
}
readable() { "$bin" inspect "$1" > /dev/null 2>&1; }
start() {  # start OUT EXTRA...: the sweep's run in the background (the program itself, not a
  # subshell, so that a signal reaches it); its pid in $pid
  local out="$1"
  shift
  "$bin" run "$spec" --quiet --threads 1 --set schedule.epochs=60 "$@" --out "$out" 2> /dev/null &
  pid=$!
}
interrupted() {  # interrupted DIR: a run killed after trial 0's third checkpoint
  mkdir -p "$1"
  start "$1/x.h5" --checkpoint-every 1
  local i=0
  while ! ls "$1/x.h5.ckpt/trial_0.store" 2> /dev/null | grep -q g3 && [ $i -lt 3000 ]; do
    sleep 0.01
    i=$((i + 1))
  done
  kill -9 $pid 2> /dev/null
  wait $pid 2> /dev/null
}
row() {  # row CASE EXIT ERRFILE LOST
  local first
  first="$(head -n 1 "$3" 2> /dev/null | sed "s#$work/##g; s#$root/##g; s/|/\\\\|/g" | cut -c1-150)"
  echo "| $1 | $2 | ${first:--} | $4 |"
}
# verdict OUT CODE ERRFILE [BEFORE_DIGEST_FILE]: "no" when nothing was lost, else what was
verdict() {
  local out="$1" code="$2" err="$3"
  if [ "$code" -ge 128 ] || [ "$code" -lt 0 ]; then echo "crash"; return; fi
  if [ "$code" = 0 ]; then
    if [ -f "$out" ] && same "$out" ref.h5; then echo "no"; else echo "YES: exit 0 without the result"; fi
    return
  fi
  if [ -f "$out" ]; then echo "YES: a failed run left $out"; return; fi
  if [ -f "$out.part" ] && ! readable "$out.part" && ! grep -q "cannot be read" "$err"; then
    echo "YES: unreadable .part, not said"; return
  fi
  if [ $# -ge 4 ] && ! (cd "$(dirname "$out")" && md5sum -c --quiet "$4" > /dev/null 2>&1); then
    echo "YES: earlier files changed"; return
  fi
  echo "no"
}

run ref.h5 || { echo "the reference run failed"; exit 1; }
interrupted saved
(cd saved && find x.h5.ckpt x.h5.part -type f -print0 | xargs -0 md5sum > ../saved.md5)
echo "| case | exit | first line of stderr | data lost |"
echo "|---|---|---|---|"

# Disk full: the preload's byte budget on the run's folder (result, checkpoints, copies).
for budget in 0 4000 20000 50000 150000 600000 2000000 5000000 20000000 100000000; do
  d="full_$budget"
  mkdir -p "$d"
  LD_PRELOAD="$preload" IM3HRL_FAULT_PREFIX="$work/$d" IM3HRL_FAULT_BYTES=$budget \
    run "$d/x.h5" --checkpoint-every 5 2> "$d.err"
  c=$?
  row "disk full after $budget bytes (preload), checkpoints every 5" $c "$d.err" "$(verdict "$d/x.h5" $c "$d.err")"
done
# Disk full: real tmpfs mounts of a few sizes, where this machine lets us mount.
for kb in 48 52 56 60 64 128; do
  m="$work/mnt_$kb"
  mkdir -p "$m"
  if mount -t tmpfs -o size=${kb}k tmpfs "$m" 2> /dev/null; then
    "$bin" run "$root/experiments/quick.toml" --quiet --set schedule.epochs=3 --out "$m/x.h5" 2> "tmpfs_$kb.err"
    c=$?
    lost="$(verdict "$m/x.h5" $c "tmpfs_$kb.err")"
    # quick.toml has no reference here: exit 0 needs a complete, readable file.
    [ $c = 0 ] && { readable "$m/x.h5" && lost="no" || lost="YES: exit 0, unreadable"; }
    row "disk full: quick.toml, 3 epochs, on a ${kb} KiB tmpfs" $c "tmpfs_$kb.err" "$lost"
  fi
done

# Flipped bytes in the checkpoint and in its block files, resumed.
size=$(stat -c %s saved/x.h5.ckpt/trial_0.h5)
for k in 0 1 2 3 4 5 6 7; do
  off=$((48 + (size - 64) * k / 7))
  rm -rf flip && cp -a saved flip
  printf '\x5a' | dd of=flip/x.h5.ckpt/trial_0.h5 bs=1 seek=$off conv=notrunc 2> /dev/null
  (cd flip && find x.h5.ckpt x.h5.part -type f -print0 | xargs -0 md5sum > ../flip.md5)
  run flip/x.h5 --checkpoint-every 1 --resume 2> flip.err
  c=$?
  row "checkpoint byte $off of $size changed, --resume" $c flip.err "$(verdict flip/x.h5 $c flip.err ../flip.md5)"
done
for frac in 2 5 9; do
  rm -rf flip && cp -a saved flip
  for f in flip/x.h5.ckpt/trial_0.store/*; do
    off=$(($(stat -c %s "$f") * frac / 10))
    printf '\x5a' | dd of="$f" bs=1 seek=$off conv=notrunc 2> /dev/null
  done
  run flip/x.h5 --checkpoint-every 1 --resume 2> flip.err
  c=$?
  row "episode-block files changed at ${frac}0 % of their size, --resume" $c flip.err "$(verdict flip/x.h5 $c flip.err)"
done
rm -rf flip && cp -a saved flip && rm -f flip/x.h5.ckpt/trial_0.store/*
run flip/x.h5 --checkpoint-every 1 --resume 2> flip.err
c=$?
row "episode-block files deleted, --resume" $c flip.err "$(verdict flip/x.h5 $c flip.err)"
rm -rf flip && cp -a saved flip && truncate -s 5000 flip/x.h5.ckpt/trial_0.h5
run flip/x.h5 --checkpoint-every 1 --resume 2> flip.err
c=$?
row "checkpoint truncated to 5000 bytes, --resume" $c flip.err "$(verdict flip/x.h5 $c flip.err)"

# Kills at several moments, each resumed to the end.
for ms in 30 150 400 700; do
  d="kill_$ms"
  mkdir -p "$d"
  start "$d/x.h5" --checkpoint-every 1
  sleep "0.$(printf %03d $ms)"
  kill -9 $pid 2> /dev/null
  wait $pid 2> /dev/null
  run "$d/x.h5" --checkpoint-every 1 --resume 2> "$d.err"
  c=$?
  row "SIGKILL $ms ms after the start, then --resume" $c "$d.err" "$(verdict "$d/x.h5" $c "$d.err")"
done
mkdir -p term
start term/x.h5 --checkpoint-every 1
sleep 0.3
kill -TERM $pid
wait $pid
c1=$?
run term/x.h5 --checkpoint-every 1 --resume 2> term.err
c=$?
row "SIGTERM mid-run (exit $c1), then --resume" $c term.err "$(verdict term/x.h5 $c term.err)"

# Readers and writers beside the run.
mkdir -p reader
"$bin" run "$spec" --quiet --threads 1 --set schedule.epochs=150 --out reader/x.h5 2> reader.err &
pid=$!
"$py" - "$work/reader/x.h5.part" <<'EOF' &
import sys, time, h5py
for _ in range(2000):
    try:
        f = h5py.File(sys.argv[1], "r", libver="latest", swmr=True)
        break
    except Exception:
        time.sleep(0.005)
time.sleep(3)
EOF
rpid=$!
wait $pid
c=$?
wait $rpid
lost="no"
[ $c = 0 ] && readable reader/x.h5 || lost="YES: not delivered"
row "h5py (SWMR) holds the .part until after the run ends" $c reader.err "$lost"
mkdir -p twice
"$bin" run "$spec" --quiet --threads 1 --set schedule.epochs=150 --out twice/x.h5 2> twice1.err &
pid=$!
sleep 0.3
run twice/x.h5 2> twice.err
c=$?
wait $pid
c1=$?
lost="no"
[ $c1 = 0 ] && readable twice/x.h5 || lost="YES: the first run's file"
row "a second run to the same --out while the first writes (first: exit $c1)" $c twice.err "$lost"

# Folders, streams and environments.
mkdir -p user/x.h5.ckpt && echo mine > user/x.h5.ckpt/notes.txt
run user/x.h5 --checkpoint-every 1 2> user.err
c=$?
lost="no"
[ "$(cat user/x.h5.ckpt/notes.txt 2> /dev/null)" = mine ] || lost="YES: the user's file"
row "a folder of the user's named OUT.ckpt" $c user.err "$lost"
mkdir -p userfile && echo mine > userfile/x.h5.ckpt
run userfile/x.h5 --checkpoint-every 1 2> userfile.err
c=$?
row "a file named OUT.ckpt" $c userfile.err "$([ "$(cat userfile/x.h5.ckpt)" = mine ] && echo no || echo YES)"
cp -a saved moved_from && mv moved_from moved_to
run moved_to/x.h5 --checkpoint-every 1 --resume 2> moved.err
c=$?
row "the run folder moved between kill and --resume" $c moved.err "$(verdict moved_to/x.h5 $c moved.err)"
cp -a saved otherspec
"$bin" run "$spec" --quiet --threads 1 --set schedule.epochs=61 --checkpoint-every 1 --resume \
  --out otherspec/x.h5 2> otherspec.err
c=$?
row "--resume with another spec (61 epochs)" $c otherspec.err "$(cd otherspec && md5sum -c --quiet ../saved.md5 > /dev/null 2>&1 && echo no || echo YES)"
mkdir -p nockpt
"$bin" run "$spec" --threads 1 --set schedule.epochs=60 --resume --out nockpt/x.h5 2> nockpt.err
c=$?
grep -v "^im3hrl run\|^trials" nockpt.err > nockpt.first
row "--resume with no checkpoint" $c nockpt.first "$(verdict nockpt/x.h5 $c nockpt.err)"
m="$work/mnt_ro"
mkdir -p "$m"
if mount -t tmpfs -o ro,size=1m tmpfs "$m" 2> /dev/null; then
  run "$m/x.h5" 2> ro.err
  c=$?
  row "--out on a read-only mount" $c ro.err "no"
fi
run missing/deeper/x.h5 2> missing.err
row "--out in a folder that does not exist" $? missing.err "no"
"$bin" version > /dev/full 2> devfull.err
row "version > /dev/full" $? devfull.err "no"
"$bin" inspect ref.h5 >&- 2> closed.err
row "inspect with stdout closed" $? closed.err "no"
"$bin" validate "$spec" > /dev/full 2> devfull2.err
row "validate > /dev/full" $? devfull2.err "no"
(ulimit -v 100000 && "$bin" version > /dev/null 2> ulimit1.err)
row "version under ulimit -v 100000 (100 MB)" $? ulimit1.err "no"
mkdir -p ulimit
for mb in 100 150 400; do
  (ulimit -v $((mb * 1000)) && run ulimit/x_$mb.h5 2> ulimit_$mb.err)
  c=$?
  row "a run under ulimit -v ${mb} MB" $c ulimit_$mb.err "$(verdict ulimit/x_$mb.h5 $c ulimit_$mb.err)"
done
env -i "$bin" run "$spec" --quiet --threads 1 --set schedule.epochs=60 --out envless.h5 2> envless.err
c=$?
row "an empty environment (env -i)" $c envless.err "$(verdict envless.h5 $c envless.err)"
