#!/usr/bin/env bash
# The Slurm job-array path for real: a single-node Slurm (munged, slurmctld, slurmd, all on
# 127.0.0.1, config and state in a temporary folder) runs a sharded sweep as an array job,
# `crawlsim sweep-merge` joins the shards, and results.csv must equal a local run byte for
# byte. Needs root and Debian's slurm-wlm + munge (tools/setup.sh). If Slurm cannot start,
# the test FAILS (exit 1): it never skips. The daemons are stopped on every exit path.
#
#   tests/slurm_sweep.sh CRAWLSIM SWEEP.lua [SHARDS]
set -euo pipefail

crawlsim="$(readlink -f "${1:?usage: slurm_sweep.sh CRAWLSIM SWEEP.lua [SHARDS]}")"
sweep="$(readlink -f "${2:?usage: slurm_sweep.sh CRAWLSIM SWEEP.lua [SHARDS]}")"
shards="${3:-3}"

fail() { echo "slurm_sweep: FAIL: $*" >&2; exit 1; }

[[ "$(id -u)" -eq 0 ]] || fail "must run as root (it starts munged, slurmctld and slurmd)"
for tool in munged mungekey munge unmunge slurmctld slurmd sbatch sinfo squeue scancel python3; do
  command -v "$tool" >/dev/null || fail "$tool not found: tools/setup.sh installs slurm-wlm and munge"
done

tmp="$(mktemp -d /tmp/crawlsim_slurm.XXXXXX)"
chmod 0755 "$tmp"
pids=()
jobid=""
ok=0
cleanup() {
  set +e
  if [[ -n "$jobid" ]]; then scancel "$jobid" 2>/dev/null; fi
  # slurmd first (its job steps end with it), then the controller, then munged.
  for ((i = ${#pids[@]} - 1; i >= 0; i--)); do kill "${pids[i]}" 2>/dev/null; done
  for pid in "${pids[@]}"; do
    for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -9 "$pid" 2>/dev/null
    wait "$pid" 2>/dev/null
  done
  if ((ok)); then
    rm -rf -- "$tmp"
  else
    echo "slurm_sweep: logs kept in $tmp" >&2
    for log in "$tmp"/log/*.log "$tmp"/job_*.out; do
      [[ -f "$log" ]] && { echo "---- $log (last 15 lines)" >&2; tail -n 15 "$log" >&2; }
    done
  fi
}
trap cleanup EXIT
trap 'exit 1' INT TERM

# wait_for SECONDS WHAT COMMAND...: retries COMMAND every 0.2 s, fails after SECONDS.
wait_for() {
  local seconds="$1" what="$2"
  shift 2
  local deadline=$((SECONDS + seconds))
  until "$@" >/dev/null 2>&1; do
    ((SECONDS < deadline)) || fail "$what did not happen within ${seconds} s"
    for pid in "${pids[@]}"; do
      kill -0 "$pid" 2>/dev/null || fail "a daemon (pid $pid) exited while waiting for: $what"
    done
    sleep 0.2
  done
}

mkdir -p "$tmp"/{munge,run,etc,state,spool,log,out}
chmod 0700 "$tmp/munge"  # the key: munged refuses one others can read

# munge, on its own socket and key (not the system's /run/munge).
sock="$tmp/run/munge.socket"  # its folder must be searchable by all
mungekey --create --keyfile="$tmp/munge/munge.key" || fail "mungekey could not create a key"
munged --foreground --socket="$sock" --key-file="$tmp/munge/munge.key" --pid-file="$tmp/munge/munged.pid" \
       --seed-file="$tmp/munge/munged.seed" --log-file="$tmp/log/munged.log" >>"$tmp/log/munged.log" 2>&1 &
pids+=($!)
wait_for 10 "munged answering on $sock" bash -c "munge -n -S '$sock' | unmunge -S '$sock'"

# Two free TCP ports on 127.0.0.1 (a Slurm already on this machine keeps its own).
read -r ctld_port slurmd_port < <(python3 -c '
import socket
s = [socket.socket() for _ in range(2)]
for x in s: x.bind(("127.0.0.1", 0))
print(*(x.getsockname()[1] for x in s))')

cat > "$tmp/etc/slurm.conf" <<CONF
ClusterName=crawlsimtest
SlurmctldHost=localhost(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$sock
StateSaveLocation=$tmp/state
SlurmdSpoolDir=$tmp/spool
SlurmctldPidFile=$tmp/slurmctld.pid
SlurmdPidFile=$tmp/slurmd.pid
SlurmctldLogFile=$tmp/log/slurmctld.log
SlurmdLogFile=$tmp/log/slurmd.log
# No cgroups, no accounting: a container or CI machine without systemd can run it.
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/backfill
MpiDefault=none
ReturnToService=2
NodeName=localhost NodeAddr=127.0.0.1 CPUs=$(nproc) State=UNKNOWN
PartitionName=crawlsim Nodes=localhost Default=YES MaxTime=10 State=UP
CONF
# Read by slurmd whatever the plugins; nothing here is enforced (task/none).
cat > "$tmp/etc/cgroup.conf" <<CONF
CgroupPlugin=autodetect
IgnoreSystemd=yes
ConstrainCores=no
ConstrainRAMSpace=no
CONF
export SLURM_CONF="$tmp/etc/slurm.conf"

slurmctld -D -i -f "$SLURM_CONF" >>"$tmp/log/slurmctld.stderr.log" 2>&1 &
pids+=($!)
wait_for 20 "slurmctld answering on port $ctld_port" sinfo
slurmd -D -f "$SLURM_CONF" -N localhost >>"$tmp/log/slurmd.stderr.log" 2>&1 &
pids+=($!)
wait_for 30 "node localhost idle" bash -c '[[ "$(sinfo -h -N -n localhost -o %T)" == idle ]]'

# The array job: task I runs shard I of N into its own folder.
cat > "$tmp/job.sh" <<JOB
#!/bin/bash
#SBATCH --array=1-$shards
#SBATCH --cpus-per-task=1
#SBATCH --time=5
#SBATCH --output=$tmp/job_%A_%a.out
exec "$crawlsim" sweep "$sweep" --out "$tmp/out/shard\$SLURM_ARRAY_TASK_ID" \\
     --jobs "\$SLURM_CPUS_PER_TASK" --shard "\$SLURM_ARRAY_TASK_ID/$shards" --quiet
JOB
echo "+ sbatch --wait $tmp/job.sh"
start=$SECONDS
set +e
jobid_out="$(timeout 150 sbatch --parsable --wait --chdir="$tmp" "$tmp/job.sh")"
rc=$?
set -e
jobid="${jobid_out%%;*}"
[[ $rc -eq 124 ]] && fail "the array job did not finish within 150 s"
[[ $rc -eq 0 ]] || fail "sbatch --wait: the array job failed (exit $rc)"
jobid=""  # finished: nothing to cancel
echo "slurm_sweep: array job of $shards tasks done in $((SECONDS - start)) s"

shard_dirs=()
for ((i = 1; i <= shards; i++)); do
  [[ -f "$tmp/out/shard$i/results.csv" ]] || fail "shard $i wrote no results.csv"
  shard_dirs+=("$tmp/out/shard$i")
done
"$crawlsim" sweep-merge "${shard_dirs[@]}" --out "$tmp/out/merged" || fail "sweep-merge failed"
"$crawlsim" sweep "$sweep" --out "$tmp/out/local" --quiet || fail "the local run failed"
cmp "$tmp/out/merged/results.csv" "$tmp/out/local/results.csv" ||
  fail "results.csv of the merged Slurm shards differs from the local run"
echo "slurm_sweep: merged results.csv of $shards Slurm shards equals the local run ($(($(wc -l < "$tmp/out/local/results.csv") - 1)) points)"
ok=1
