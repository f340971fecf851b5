#!/usr/bin/env bash
# End-to-end test of scripts/slurm-sweep on a real Slurm: brings up a one-node cluster of its own
# (munged, slurmctld, slurmd from Debian's packages, on 127.0.0.1, free ports, a generated
# slurm.conf in a temporary folder, no systemd and no cgroups), then
#   1. runs tests/cluster/tiny_sweep.toml (6 DEM points) unsharded: the reference sweep.csv;
#   2. submits it with -n 3 held, checks that a second submission into the folder is refused
#      while the first is queued, cancels array task 1 while it is pending and task 2 while it
#      runs its second point (after its first finished), and checks that the gather job did not
#      run and the shards' state is as left;
#   3. resubmits the same command with --wait: only shards 1 and 2 run, shard 0 and shard 2's
#      finished point are not rerun, shard 2's stopped point resumes, and the gathered sweep.csv
#      equals the reference.
# Stops the daemons and every job on exit (trap). Needs root (the daemons run as root).
#   tests/cluster/slurm_sweep.sh            (GRANMIX=path/to/granmix, default build/granmix)
#   KEEP=1 tests/cluster/slurm_sweep.sh     keep the temporary folder
# Exit 0 on success; 1 with a message saying which check failed (and the daemons' log tails).
set -uo pipefail
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
CASE=$ROOT/tests/cluster/tiny_sweep.toml
GRANMIX=${GRANMIX:-$ROOT/build/granmix}
T0=$(date +%s)

say() { echo "cluster test [$(( $(date +%s) - T0 )) s]: $*" >&2; }
fail() {
  echo "cluster test: FAILED: $*" >&2
  show_logs
  exit 1
}
show_logs() {
  [[ -n "${T:-}" && -d "${T:-}" ]] || return 0
  for f in "$T"/munged.log "$T"/slurmctld.log "$T"/slurmd.log "$T"/sweep/logs/*.out; do
    [[ -f "$f" ]] || continue
    echo "----- last lines of $f" >&2
    tail -n 15 "$f" >&2
  done
}

[[ $(id -u) -eq 0 ]] || fail "run as root: the test starts munged, slurmctld and slurmd itself"
[[ -x "$GRANMIX" ]] || fail "no granmix binary at $GRANMIX (build it: scripts/build, or set GRANMIX)"

# Packages: as scripts/deps installs the build's (apt-get as root), plus Slurm and MUNGE.
GRANMIX_CLUSTER=1 "$ROOT/scripts/deps" || fail "could not install slurm-wlm and munge (scripts/deps)"
for b in munged mungekey munge slurmctld slurmd sbatch squeue scontrol scancel sinfo; do
  command -v "$b" >/dev/null || [[ -x /usr/sbin/$b ]] || fail "$b not found after installing slurm-wlm and munge"
done
export PATH=$PATH:/usr/sbin

T=$(mktemp -d /tmp/granmix-slurm-test.XXXXXX) || fail "mktemp failed"
chmod 700 "$T"
PIDS=()
cleanup() {
  local rc=$?
  trap - EXIT INT TERM
  if [[ -f "$T/slurm.conf" ]] && [[ -n "${PIDS[*]:-}" ]]; then
    # Jobs first (their processes are the daemons' children or stepd's), then the daemons.
    timeout 10 scancel --quiet --full "--partition=test" >/dev/null 2>&1
    for _ in $(seq 1 20); do
      [[ -z "$(timeout 5 squeue -h -o %i 2>/dev/null)" ]] && break
      sleep 0.5
    done
  fi
  # Anything still running from this folder (a granmix point the scheduler lost): by process id.
  local p pid
  for p in /proc/[0-9]*; do
    pid=${p#/proc/}
    [[ " ${PIDS[*]:-} " == *" $pid "* ]] && continue  # the daemons: stopped below
    [[ "$( { tr '\0' ' ' <"$p/cmdline"; } 2>/dev/null)" == *"$T/"* ]] && kill -9 "$pid" 2>/dev/null
  done
  for ((k = ${#PIDS[@]} - 1; k >= 0; k--)); do kill "${PIDS[k]}" 2>/dev/null; done
  for pid in "${PIDS[@]}"; do
    for _ in $(seq 1 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.2; done
    kill -9 "$pid" 2>/dev/null
  done
  if [[ $rc -eq 0 && "${KEEP:-0}" != 1 ]]; then rm -rf "$T"; else echo "cluster test: files kept in $T" >&2; fi
  exit $rc
}
trap cleanup EXIT
trap 'fail "interrupted"' INT TERM

# wait_for SECONDS WHAT COMMAND...: polls COMMAND every 0.2 s; fails with WHAT after SECONDS.
wait_for() {
  local limit=$1 what=$2; shift 2
  local end=$(( $(date +%s) + limit ))
  until "$@" >/dev/null 2>&1; do
    (( $(date +%s) < end )) || fail "timed out after ${limit} s waiting for $what"
    sleep 0.2
  done
}

# A TCP port nobody listens on (from /proc/net/tcp*, state 0A = LISTEN).
listening() {
  local f addr rest st
  for f in /proc/net/tcp /proc/net/tcp6; do
    [[ -r $f ]] || continue
    while read -r _ addr rest st _; do [[ $st == 0A ]] && echo $((16#${addr##*:})); done < <(tail -n +2 "$f")
  done
}
free_port() {
  local used p
  used=$(listening)
  for _ in $(seq 1 200); do
    p=$(( 20000 + RANDOM % 30000 ))
    grep -qx "$p" <<<"$used" || { echo "$p"; return; }
  done
  fail "no free TCP port found"
}
CTLD_PORT=$(free_port)
SLURMD_PORT=$(free_port)
[[ "$SLURMD_PORT" != "$CTLD_PORT" ]] || SLURMD_PORT=$((CTLD_PORT + 1))

# 1. The reference: the same sweep unsharded (two points at once; parallel changes no result).
# Run while nothing else of the test runs, so that it takes the cores alone.
say "reference sweep (6 points, unsharded)"
timeout 300 "$GRANMIX" run "$CASE" --set sweep.parallel=2 --quiet -o "$T/reference" >"$T/reference.log" 2>&1 ||
  { cat "$T/reference.log" >&2; fail "the unsharded reference sweep failed (log above)"; }
[[ $(wc -l <"$T/reference/sweep.csv") -eq 7 ]] || fail "the reference sweep.csv should have a header and 6 rows"

# MUNGE: a key and a socket of our own.
mkdir -p "$T/munge" "$T/state" "$T/spool"
chmod 700 "$T/munge"
mungekey --create --keyfile="$T/munge/munge.key" >/dev/null 2>&1 ||
  dd if=/dev/urandom of="$T/munge/munge.key" bs=1024 count=1 status=none || fail "cannot create a MUNGE key"
chmod 400 "$T/munge/munge.key"
SOCK=$T/munge/munge.socket
munged --foreground --force --socket="$SOCK" --key-file="$T/munge/munge.key" --log-file="$T/munged.log" \
  --pid-file="$T/munge/munged.pid" --seed-file="$T/munge/munged.seed" >>"$T/munged.log" 2>&1 &
PIDS+=($!)
wait_for 20 "munged's socket $SOCK" test -S "$SOCK"
munge_ok() { munge --socket="$SOCK" -n | unmunge --socket="$SOCK"; }
wait_for 20 "a MUNGE credential to encode and decode" munge_ok

# slurm.conf: this host as controller and only node, with its real CPUs and memory.
HOST=$(hostname -s)
NODE=$(slurmd -C 2>/dev/null | head -n 1)
[[ "$NODE" == NodeName=* ]] || fail "slurmd -C printed no node line"
CPUS=$(grep -o 'CPUs=[0-9]*' <<<"$NODE" | cut -d= -f2)
MEM=$(grep -o 'RealMemory=[0-9]*' <<<"$NODE" | cut -d= -f2)
[[ -n "$CPUS" && -n "$MEM" ]] || fail "cannot read CPUs and RealMemory from slurmd -C: $NODE"
NODE_TOPOLOGY=$(grep -o '\(Boards\|SocketsPerBoard\|CoresPerSocket\|ThreadsPerCore\)=[0-9]*' <<<"$NODE" | paste -sd' ' -)
: >"$T/plugstack.conf"
cat >"$T/slurm.conf" <<EOF
ClusterName=granmixtest
SlurmctldHost=$HOST(127.0.0.1)
SlurmctldPort=$CTLD_PORT
SlurmdPort=$SLURMD_PORT
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$SOCK
StateSaveLocation=$T/state
SlurmdSpoolDir=$T/spool
SlurmctldPidFile=$T/slurmctld.pid
SlurmdPidFile=$T/slurmd.pid
SlurmctldLogFile=$T/slurmctld.log
SlurmdLogFile=$T/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
PlugStackConfig=$T/plugstack.conf
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
ReturnToService=2
KillWait=5
MinJobAge=600
InactiveLimit=0
MessageTimeout=20
SlurmctldTimeout=60
SlurmdTimeout=60
NodeName=$HOST NodeAddr=127.0.0.1 CPUs=$CPUS $NODE_TOPOLOGY RealMemory=$MEM State=UNKNOWN
PartitionName=test Nodes=$HOST Default=YES MaxTime=INFINITE State=UP
EOF
export SLURM_CONF=$T/slurm.conf

say "starting slurmctld (port $CTLD_PORT) and slurmd (port $SLURMD_PORT) on $HOST, $CPUS CPUs"
slurmctld -D -i -f "$SLURM_CONF" >>"$T/slurmctld.out" 2>&1 &
PIDS+=($!)
ctld_up() { timeout 5 scontrol ping | grep -q UP; }
wait_for 30 "slurmctld to answer (scontrol ping)" ctld_up
slurmd -D -N "$HOST" -f "$SLURM_CONF" >>"$T/slurmd.out" 2>&1 &
PIDS+=($!)
node_idle() { [[ "$(timeout 5 sinfo -h -N -n "$HOST" -o %T)" == idle ]]; }
wait_for 60 "the node to be idle (sinfo)" node_idle
say "cluster up"

none_listed() { [[ -z "$(timeout 10 squeue -h -j "$1" -o %i 2>/dev/null)" ]]; }

SWEEP=("$ROOT/scripts/slurm-sweep" "$CASE" -n 3 -o "$T/sweep" --granmix "$GRANMIX" --time=10)
DIR=$T/sweep

# 2. First submission, held so that task 1 can be cancelled while pending.
timeout 60 "${SWEEP[@]}" --hold >"$T/submit1.out" 2>&1 || { cat "$T/submit1.out" >&2; fail "the first submission failed"; }
cat "$T/submit1.out" >&2
ARRAY=$(sed -n 's/^array=//p' "$DIR/slurm/jobs")
GATHER=$(sed -n 's/^gather=//p' "$DIR/slurm/jobs")
[[ -n "$ARRAY" && -n "$GATHER" ]] || fail "slurm-sweep recorded no job ids in $DIR/slurm/jobs"
grep -q "array job $ARRAY: shards 0-2 of 3" "$T/submit1.out" || fail "the first submission should print the array job's id and shards 0-2"
grep -q "gather job $GATHER" "$T/submit1.out" || fail "the first submission should print the gather job's id"

# A second submission while the first is queued is refused (exit 3), and another -n (exit 2).
timeout 60 "${SWEEP[@]}" >"$T/submit-busy.out" 2>&1
rc=$?
[[ $rc -eq 3 ]] || { cat "$T/submit-busy.out" >&2; fail "a submission while jobs are queued should exit 3, got $rc"; }
timeout 60 "$ROOT/scripts/slurm-sweep" "$CASE" -n 2 -o "$DIR" --granmix "$GRANMIX" >"$T/submit-n2.out" 2>&1
rc=$?
[[ $rc -eq 2 ]] || { cat "$T/submit-n2.out" >&2; fail "a submission with another -n should exit 2, got $rc"; }

say "cancelling array task ${ARRAY}_1 while it is pending, then releasing the jobs"
timeout 10 scancel "${ARRAY}_1" || fail "scancel ${ARRAY}_1 failed"
# (A pending task leaves the array's list of tasks; the array job no longer "succeeds".)
task1_gone() { ! timeout 10 squeue -h -r -j "$ARRAY" -o %i | grep -qx "${ARRAY}_1"; }
wait_for 30 "array task ${ARRAY}_1 to leave the queue" task1_gone
timeout 10 scontrol release "$ARRAY" || fail "scontrol release $ARRAY failed"
timeout 10 scontrol release "$GATHER" || fail "scontrol release $GATHER failed"

# Task 2 runs points 2 and 5 one after the other: stop it once point 2 finished and 5 started.
point5_started() { [[ -f "$DIR/shard-2/points/0002/summary.json" && -d "$DIR/shard-2/points/0005" ]]; }
wait_for 120 "shard 2 to finish point 2 and start point 5" point5_started
sleep 1
say "cancelling array task ${ARRAY}_2 while it runs"
timeout 10 scancel "${ARRAY}_2" || fail "scancel ${ARRAY}_2 failed"
wait_for 120 "the array job $ARRAY to end" none_listed "$ARRAY"
wait_for 60 "the gather job $GATHER to be dropped (its dependency failed)" none_listed "$GATHER"
CANCELLED_RUNNING=1
if [[ -f "$DIR/shard-2/points/0005/summary.json" ]]; then  # (a point takes seconds: unlikely)
  CANCELLED_RUNNING=0
  say "note: shard 2's point 5 finished before the cancel arrived; its resume is not checked this time"
fi

[[ -f "$DIR/shard-0/summary.json" ]] || fail "shard 0 should have finished ($(ls "$DIR"/logs))"
[[ ! -e "$DIR/shard-1/summary.json" ]] || fail "shard 1 was cancelled before it started but has a summary.json"
[[ ! -f "$DIR/sweep.csv" ]] || fail "the gather job ran although array tasks were cancelled"
[[ -z "$(ls "$DIR"/logs/gather-* 2>/dev/null)" ]] || fail "the gather job left a log although it should never have run"
if (( CANCELLED_RUNNING )); then
  [[ ! -f "$DIR/shard-2/summary.json" ]] || fail "shard 2 was cancelled while running but finished"
  grep -q CANCELLED "$DIR/logs/shard-2-$ARRAY.out" || fail "shard 2's log $DIR/logs/shard-2-$ARRAY.out does not say it was cancelled"
fi
if [[ -f "$DIR/shard-2/summary.json" ]] && (( ! CANCELLED_RUNNING )); then
  expect_shards=1 expect_done=2  # (shard 2 finished before its cancel arrived)
else
  expect_shards=1,2 expect_done=1
fi
stamp0=$(stat -c %Y.%i "$DIR/shard-0/summary.json")
stamp2=$(stat -c %Y.%i "$DIR/shard-2/points/0002/summary.json")
runs5=$(grep -c '^report: ' "$DIR/shard-2/points/0005.log" 2>/dev/null)

# 3. The same command again: only the unfinished shards and points run, then the gather.
say "resubmitting the same command (--wait)"
sleep 1  # (a second later: a rewritten summary.json would show in its time stamp)
timeout 300 "${SWEEP[@]}" --wait >"$T/submit2.out" 2>&1
rc=$?
cat "$T/submit2.out" >&2
[[ $rc -eq 0 ]] || fail "the resubmission with --wait exited $rc (output above)"
grep -q "shards $expect_shards of 3" "$T/submit2.out" || fail "the resubmission should run only shards $expect_shards"
grep -q "$expect_done of 3 shards finished earlier" "$T/submit2.out" ||
  fail "the resubmission should say that $expect_done of 3 shards finished earlier"
[[ "$(stat -c %Y.%i "$DIR/shard-0/summary.json")" == "$stamp0" ]] || fail "shard 0 ran again"
[[ "$(stat -c %Y.%i "$DIR/shard-2/points/0002/summary.json")" == "$stamp2" ]] || fail "shard 2's finished point 2 ran again"
if (( CANCELLED_RUNNING )); then
  (( $(grep -c '^report: ' "$DIR/shard-2/points/0005.log") == runs5 + 1 )) ||
    fail "shard 2's stopped point 5 should have been run once more (points/0005.log)"
fi
[[ -f "$DIR/sweep.csv" ]] || fail "no gathered $DIR/sweep.csv"
if ! cmp -s "$DIR/sweep.csv" "$T/reference/sweep.csv"; then
  diff "$T/reference/sweep.csv" "$DIR/sweep.csv" >&2
  fail "the gathered sweep.csv differs from the unsharded sweep's (diff above: reference <, gathered >)"
fi
say "passed: the gathered sweep.csv equals the unsharded sweep's"
