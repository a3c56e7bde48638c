#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# The Slurm job of `vox run --slurm` and `vox conjecture --slurm` on a real single-node Slurm
# (Debian's slurm-wlm and munge), brought up here on loopback and stopped at the end:
#   1. munged with its own key and socket, slurmctld and slurmd (-D) from a slurm.conf in a
#      temporary folder (ports picked free, state and spool in the folder);
#   2. a small `vox run` sweep and a small `vox conjecture` study, each as an array of 4 shards
#      plus the merge (submit.sh, --dependency=afterok); the merged output must equal an
#      unsharded run in every non-time column;
#   3. the sweep again, one task requeued mid-way (`scontrol requeue JOBID_TASK`): the task
#      resumes from its shard folder and the merge still matches.
# Usage: cluster_test.sh VOX_PROGRAM SOURCE_DIR. Exit 77 (CTest: skipped) without the
# packages or without root (munged and slurmd run as root here). ./vox test-cluster runs it.
set -euo pipefail
vox="$1"
src="$2"
log() { echo "cluster_test: $*" >&2; }
for c in munged slurmctld slurmd sbatch squeue sinfo scontrol python3; do
  command -v "$c" >/dev/null 2>&1 || PATH="$PATH:/usr/sbin"
  command -v "$c" >/dev/null 2>&1 || { log "SKIP: $c not found (apt-get install slurm-wlm munge)"; exit 77; }
done
[ "$(id -u)" -eq 0 ] || { log "SKIP: needs root (slurmd and munged run as root)"; exit 77; }

t0=$(date +%s)
tmp="$(mktemp -d /tmp/vox-cluster.XXXXXX)"
pids=()
cleanup() {
  local st=$?
  # Every process this test started, by its pid (jobs of ours are cancelled first).
  if [ -n "${SLURM_CONF:-}" ] && [ -S "$tmp/munge.socket" ]; then
    scancel --quiet --user=root 2>/dev/null || true
  fi
  local p
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  for p in "${pids[@]}"; do
    for _ in $(seq 50); do kill -0 "$p" 2>/dev/null || break; sleep 0.1; done
    kill -9 "$p" 2>/dev/null || true
  done
  if [ $st -ne 0 ] && [ $st -ne 77 ]; then
    for f in slurmctld.log slurmd.log munged.log; do
      [ -f "$tmp/$f" ] && { echo "--- $f (last 30 lines)" >&2; tail -n 30 "$tmp/$f" >&2; }
    done
    for f in "$tmp"/job*/logs/*; do
      [ -f "$f" ] && { echo "--- $f" >&2; tail -n 20 "$f" >&2; }
    done
  fi
  rm -rf "$tmp"
  exit $st
}
trap cleanup EXIT
trap 'exit 1' INT TERM

free_port() { python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'; }

# --- munge ---------------------------------------------------------------------------------
dd if=/dev/urandom of="$tmp/munge.key" bs=1024 count=1 status=none
chmod 400 "$tmp/munge.key"
munged -F --force --socket="$tmp/munge.socket" --key-file="$tmp/munge.key" \
  --pid-file="$tmp/munged.pid" --seed-file="$tmp/munged.seed" --log-file="$tmp/munged.log" \
  > "$tmp/munged.out" 2>&1 &
pids+=($!)
for _ in $(seq 100); do [ -S "$tmp/munge.socket" ] && break; sleep 0.1; done
[ -S "$tmp/munge.socket" ] || { log "munged did not start"; exit 1; }

# --- slurm.conf ----------------------------------------------------------------------------
mem_mib=$(awk '/MemTotal/ {printf "%d", $2 / 1024 / 2}' /proc/meminfo)
ctld_port=$(free_port)
slurmd_port=$(free_port)
while [ "$slurmd_port" = "$ctld_port" ]; do slurmd_port=$(free_port); done
mkdir -p "$tmp/state" "$tmp/spool"
cat > "$tmp/slurm.conf" <<EOF
ClusterName=voxtest
SlurmctldHost=localhost(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$tmp/munge.socket,cred_expire=5
StateSaveLocation=$tmp/state
SlurmdSpoolDir=$tmp/spool
SlurmctldPidFile=$tmp/slurmctld.pid
SlurmdPidFile=$tmp/slurmd.pid
SlurmctldLogFile=$tmp/slurmctld.log
SlurmdLogFile=$tmp/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/builtin
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
ReturnToService=2
MinJobAge=600
KillWait=5
NodeName=localhost NodeAddr=127.0.0.1 CPUs=2 RealMemory=$mem_mib State=UNKNOWN
PartitionName=debug Nodes=localhost Default=YES MaxTime=INFINITE State=UP
EOF
export SLURM_CONF="$tmp/slurm.conf"
slurmctld -D -f "$SLURM_CONF" > "$tmp/slurmctld.out" 2>&1 &
pids+=($!)
slurmd -D -N localhost -f "$SLURM_CONF" > "$tmp/slurmd.out" 2>&1 &
pids+=($!)
state=""
for _ in $(seq 300); do
  state=$(sinfo -h -n localhost -o %t 2>/dev/null || true)
  [ "$state" = idle ] && break
  sleep 0.2
done
[ "$state" = idle ] || { log "the node is not idle after 60 s (sinfo: '$state')"; cat "$tmp"/*.out >&2; exit 1; }
t_up=$(date +%s)
log "single-node Slurm up in $((t_up - t0)) s (ports $ctld_port, $slurmd_port; RealMemory $mem_mib MiB)"

# Every column but time_*, rows in file order.
compare() {
  python3 - "$1" "$2" <<'EOF'
import csv, sys
def load(p):
    with open(p, newline="") as f:
        rows = list(csv.reader(f))
    keep = [i for i, h in enumerate(rows[0]) if not h.startswith("time")]
    return [[r[i] for i in keep] for r in rows]
a, b = load(sys.argv[1]), load(sys.argv[2])
if a != b:
    print(f"{sys.argv[1]} differs from {sys.argv[2]} ({len(a)} vs {len(b)} rows)", file=sys.stderr)
    for ra, rb in zip(a, b):
        if ra != rb:
            print("  ", ra, "\n  ", rb, file=sys.stderr)
            break
    sys.exit(1)
EOF
}

# Wait until job $1 has left the queue (timeout $2 s), then require it COMPLETED.
wait_job() {
  local id="$1" limit="$2" start
  start=$(date +%s)
  while [ -n "$(squeue -h -j "$id" -o %i 2>/dev/null)" ]; do
    [ $(($(date +%s) - start)) -lt "$limit" ] || { log "job $id still queued after $limit s"; squeue >&2; exit 1; }
    sleep 0.5
  done
  local st
  st=$(scontrol -o show job "$id" | sed -n 's/.*JobState=\([A-Z_]*\).*/\1/p')
  [ "$st" = COMPLETED ] || { log "job $id ended $st"; scontrol show job "$id" >&2; exit 1; }
}

ids() { sed -n "s/^$1 //p" "$2"; }

# --- references: unsharded runs, no Slurm -----------------------------------------------------
"$vox" run "$src/tests/cluster/sweep.yaml" --out "$tmp/ref-sweep" --quiet --no-plots > /dev/null
"$vox" conjecture "$src/tests/cluster/study.yaml" --out "$tmp/ref-study" --quiet > /dev/null

# --- 1. the sweep and the study as arrays of 4 ----------------------------------------------
"$vox" run "$src/tests/cluster/sweep.yaml" --slurm "$tmp/job-sweep" --out "$tmp/sweep" \
  --shards 4 --mem 256M --time 10:00 --partition debug --extra-sbatch "--comment=vox-cluster-test" \
  --submit > "$tmp/submit-sweep.txt"
"$vox" conjecture "$src/tests/cluster/study.yaml" --slurm "$tmp/job-study" --out "$tmp/study" \
  --shards 4 --mem 256M > "$tmp/gen-study.txt"
(cd / && sh "$tmp/job-study/submit.sh") > "$tmp/submit-study.txt"
grep -q -- "--dependency=afterok" "$tmp/job-sweep/submit.sh"
sweep_array=$(ids "array job" "$tmp/submit-sweep.txt")
sweep_merge=$(ids "merge job" "$tmp/submit-sweep.txt")
study_array=$(ids array "$tmp/submit-study.txt")
study_merge=$(ids merge "$tmp/submit-study.txt")
log "submitted: sweep array $sweep_array merge $sweep_merge, study array $study_array merge $study_merge"
# The merge waits for its array.
scontrol -o show job "$sweep_merge" | grep -q "Dependency=afterok:${sweep_array}" ||
  { log "merge job $sweep_merge does not depend on $sweep_array"; scontrol show job "$sweep_merge" >&2; exit 1; }
wait_job "$study_merge" 600
wait_job "$sweep_merge" 600
for i in 0 1 2 3; do
  [ "$(scontrol -o show job "${sweep_array}_$i" | sed -n 's/.*JobState=\([A-Z_]*\).*/\1/p')" = COMPLETED ] ||
    { log "task ${sweep_array}_$i did not complete"; exit 1; }
  [ -f "$tmp/sweep/shard-$i-of-4/cells.csv" ] || { log "no shard folder $i"; exit 1; }
done
compare "$tmp/sweep/cells.csv" "$tmp/ref-sweep/cells.csv"
for f in shapes.csv cases.csv disagreements.csv witnesses.csv; do
  compare "$tmp/study/$f" "$tmp/ref-study/$f"
done
t_arrays=$(date +%s)
log "PASS: sweep and study merged from arrays of 4 equal the unsharded runs ($((t_arrays - t_up)) s)"

# --- 2. the sweep again, one task requeued mid-way ------------------------------------------
"$vox" run "$src/tests/cluster/sweep.yaml" --slurm "$tmp/job-requeue" --out "$tmp/requeue" \
  --shards 4 --mem 256M --time 10:00 --submit > "$tmp/submit-requeue.txt"
array=$(ids "array job" "$tmp/submit-requeue.txt")
merge=$(ids "merge job" "$tmp/submit-requeue.txt")
requeued=""
start=$(date +%s)
while [ -z "$requeued" ] && [ $(($(date +%s) - start)) -lt 300 ]; do
  for task in $(squeue -h -j "$array" -t R -o %i 2>/dev/null); do
    i=${task#*_}
    csv="$tmp/requeue/shard-$i-of-4/cells.csv"
    # Mid-way: at least one finished cell saved, not the task's last (it is still running).
    if [ -f "$csv" ] && [ "$(($(wc -l < "$csv") - 1))" -ge 1 ]; then
      if scontrol requeue "$task" 2>/dev/null; then
        requeued="$task"
        log "requeued $task with $(($(wc -l < "$csv") - 1)) cells of its shard saved"
        break
      fi
    fi
  done
  sleep 0.1
done
[ -n "$requeued" ] || { log "no running task with a saved cell to requeue"; exit 1; }
wait_job "$merge" 600
i=${requeued#*_}
out="$tmp/job-requeue/logs/array-${array}_$i.out"
grep -q "restart 1" "$out" || { log "task $requeued did not run again"; cat "$out" >&2; exit 1; }
# The rerun found the cells saved before the requeue.
grep -Eq "\([0-9]+ computed, [1-9][0-9]* already finished\)" "$out" ||
  { log "task $requeued did not resume"; cat "$out" >&2; exit 1; }
compare "$tmp/requeue/cells.csv" "$tmp/ref-sweep/cells.csv"
t_end=$(date +%s)
log "PASS: with task $requeued requeued mid-way the merge equals the unsharded run ($((t_end - t_arrays)) s)"
log "total $((t_end - t0)) s"
