#!/usr/bin/env bash
# A one-node Slurm on this machine (Debian's slurm-wlm and munge, run as root) runs a
# two-shard benchmark suite as a job array (`sbatch --array=0-1`); `bench suite merge` joins
# the shards, and the merged folder must equal an unsharded run's byte for byte.
#   scripts/slurm_one_node.sh PROXEMIC_BINARY SUITE_DIR
# tests/slurm.rs runs it (ignored by default: it needs slurm-wlm installed and root).
set -euo pipefail
bin=$(realpath "$1")
suite=$(realpath "$2")
work=$(mktemp -d /tmp/proxemic-slurm.XXXXXX)
cleanup() {
  for p in "${pids[@]:-}"; do kill "$p" 2>/dev/null || true; done
  for p in "${pids[@]:-}"; do wait "$p" 2>/dev/null || true; done
  if [ -n "$munged_pid" ]; then kill "$munged_pid" 2>/dev/null || true; fi
}
pids=()
munged_pid=
trap cleanup EXIT
host=$(hostname -s)
cpus=$(nproc)
mkdir -p "$work/spool/ctld" "$work/spool/d" "$work/log"
cat > "$work/slurm.conf" <<CONF
ClusterName=proxemic
SlurmctldHost=$host
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
StateSaveLocation=$work/spool/ctld
SlurmdSpoolDir=$work/spool/d
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldLogFile=$work/log/slurmctld.log
SlurmdLogFile=$work/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SchedulerType=sched/builtin
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
MpiDefault=none
NodeName=$host CPUs=$cpus State=UNKNOWN
PartitionName=debug Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF="$work/slurm.conf"
if ! pgrep -x munged >/dev/null; then
  [ -f /etc/munge/munge.key ] || /usr/sbin/mungekey --create
  mkdir -p /run/munge && chown munge:munge /run/munge 2>/dev/null || true
  /usr/sbin/munged --force --pid-file="$work/munged.pid"
  munged_pid=$(cat "$work/munged.pid")
fi
slurmctld -D -f "$SLURM_CONF" > "$work/log/ctld.out" 2>&1 &
pids+=($!)
slurmd -D -f "$SLURM_CONF" > "$work/log/d.out" 2>&1 &
pids+=($!)
for _ in $(seq 60); do
  if sinfo -h -o %T 2>/dev/null | grep -q idle; then break; fi
  sleep 1
done
sinfo
cat > "$work/job.sh" <<JOB
#!/usr/bin/env bash
"$bin" bench suite "$suite" --controllers impedance,pid --seeds 3 --jobs 1 \
  --out "$work/shard-\$SLURM_ARRAY_TASK_ID" --shard "\$SLURM_ARRAY_TASK_ID/2"
JOB
chmod +x "$work/job.sh"
sbatch --wait --array=0-1 --output="$work/log/task-%a.out" "$work/job.sh"
"$bin" bench suite merge --suite "$suite" --out "$work/merged" "$work/shard-0" "$work/shard-1"
"$bin" bench suite "$suite" --controllers impedance,pid --seeds 3 --out "$work/whole" > /dev/null
diff -r "$work/whole" "$work/merged"
echo "slurm: two shards through sbatch --array, merged, byte-identical to an unsharded run ($work)"
