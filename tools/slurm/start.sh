#!/usr/bin/env bash
# A real one-node SLURM on this machine, for the tests marked `slurm` (docs/cluster.md).
#
# Installs Debian's slurm-wlm and munge (apt, as root) when they are missing, writes a one-node
# configuration for this machine (CPUs and memory as `slurmd -C` reads them now), starts munged,
# slurmctld and slurmd without systemd and waits until `sinfo` shows the node idle.
# Idempotent: with the node already up it only says so. Stop it with tools/slurm/stop.sh.
#
# No accounting storage (no slurmdbd): jobs are listed by `squeue` for MinJobAge seconds after
# they end, and every finished job is recorded in $RTSA_SLURM_DIR/jobcomp.log (jobcomp/filetxt).
# Snakemake's SLURM executor must therefore poll with squeue (profiles/slurm does).
#
# Exit codes: 0 the node is idle; 2 SLURM cannot be started here (not root, no apt-get, the
# packages cannot be installed, or /etc/slurm/slurm.conf belongs to another cluster); 1 it was
# started but did not come up (the daemons' logs are printed).
set -uo pipefail

STATE="${RTSA_SLURM_DIR:-/var/tmp/rtsa-slurm}"
CONF=/etc/slurm/slurm.conf
MARK="# one-node test cluster written by rtsa tools/slurm/start.sh"
PARTITION=debug
WAIT="${RTSA_SLURM_WAIT:-60}"

say() { echo "slurm: $*" >&2; }
cannot() { say "cannot start SLURM here: $*"; exit 2; }

node_idle() {
    local state
    state="$(sinfo -h -N -p "$PARTITION" -o %t 2>/dev/null | head -1)"
    [ "$state" = "idle" ] || [ "$state" = "mix" ] || [ "$state" = "alloc" ]
}

# the daemon of a pid file is running (its pid not taken over by another program since)
alive() { [ -f "$1" ] && [ "$(cat "/proc/$(cat "$1")/comm" 2>/dev/null)" = "$(basename "$1" .pid)" ]; }

# The partition's limits as snakemake-executor-plugin-slurm reads them (--slurm-partition-config):
# a job or group job that fits no partition is reported instead of waiting in the queue.
write_partitions() {
    local cpus memory
    read -r cpus memory < <(sinfo -h -N -p "$PARTITION" -o '%c %m' | head -1)
    cat >"$STATE/partitions.yaml" <<EOF
# $PARTITION of the one-node test cluster (tools/slurm/start.sh), from sinfo
partitions:
  $PARTITION:
    max_threads: $cpus
    max_cpus_per_task: $cpus
    max_mem_mb: $memory
    max_nodes: 1
EOF
}

up() {
    write_partitions
    say "up: $(sinfo -h -N -o '%N %P %t %c CPUs %m MB'); partition limits in $STATE/partitions.yaml"
    exit 0
}

[ "$(id -u)" -eq 0 ] || cannot "it needs root (apt-get install, daemons)"

if [ -f "$CONF" ] && ! grep -qF "$MARK" "$CONF"; then
    cannot "$CONF exists and was not written by this script (a real cluster's configuration is left alone)"
fi

if [ -f "$CONF" ] && alive "$STATE/slurmctld.pid" && alive "$STATE/slurmd.pid" && node_idle; then
    up
fi

# ---------------------------------------------------------------------------------- packages
if ! command -v slurmctld >/dev/null 2>&1 || ! command -v slurmd >/dev/null 2>&1 \
        || ! command -v munged >/dev/null 2>&1 || ! command -v sbatch >/dev/null 2>&1; then
    command -v apt-get >/dev/null 2>&1 || cannot "slurm-wlm is not installed and there is no apt-get"
    say "installing slurm-wlm and munge (apt)"
    export DEBIAN_FRONTEND=noninteractive
    if ! apt-get install -y -q --no-install-recommends slurm-wlm munge </dev/null >"/tmp/rtsa-slurm-apt.log" 2>&1; then
        apt-get update -q </dev/null >>"/tmp/rtsa-slurm-apt.log" 2>&1
        apt-get install -y -q --no-install-recommends slurm-wlm munge </dev/null >>"/tmp/rtsa-slurm-apt.log" 2>&1 \
            || { tail -5 /tmp/rtsa-slurm-apt.log >&2; cannot "apt-get install slurm-wlm munge failed (/tmp/rtsa-slurm-apt.log)"; }
    fi
fi
say "$(slurmctld -V)"

# ---------------------------------------------------------------------------------- config
host="$(hostname -s)"
hw="$(slurmd -C | head -1)"                       # NodeName=... CPUs=2 ... RealMemory=24105
field() { sed -n "s/.* $1=\([0-9]*\).*/\1/p" <<<"$hw"; }
cpus="$(field CPUs)"
sockets="$(field SocketsPerBoard)"
cores="$(field CoresPerSocket)"
threads="$(field ThreadsPerCore)"
memory="$(field RealMemory)"
[ -n "$cpus" ] && [ -n "$memory" ] || cannot "slurmd -C did not report CPUs and memory: $hw"
# leave a tenth of the memory (at least 1 GB) to the operating system and the submitting host
memory=$(( memory - (memory / 10 > 1024 ? memory / 10 : 1024) ))

mkdir -p "$STATE/ctld" "$STATE/spool" "$(dirname "$CONF")"
cat >"$CONF" <<EOF
$MARK
# for this machine: $hw
ClusterName=rtsa
SlurmctldHost=$host(127.0.0.1)
SlurmUser=root
AuthType=auth/munge
CredType=cred/munge
MpiDefault=none
# no systemd, no cgroup hierarchy of our own: plain process tracking, no task binding
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
SchedulerType=sched/backfill
ReturnToService=2
# no slurmdbd: squeue lists a job for MinJobAge s after it ended; every ended job is in JobCompLoc
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/filetxt
JobCompLoc=$STATE/jobcomp.log
MinJobAge=300
KillWait=5
# a job that asks for no memory gets this much per CPU, not the whole node
DefMemPerCPU=1024
InactiveLimit=0
# a job that asks for more than the partition has is refused at submission, not left pending
EnforcePartLimits=ALL
StateSaveLocation=$STATE/ctld
SlurmdSpoolDir=$STATE/spool
SlurmctldPidFile=$STATE/slurmctld.pid
SlurmdPidFile=$STATE/slurmd.pid
SlurmctldLogFile=$STATE/slurmctld.log
SlurmdLogFile=$STATE/slurmd.log
SlurmctldPort=6817
SlurmdPort=6818
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cpus SocketsPerBoard=${sockets:-1} CoresPerSocket=${cores:-$cpus} ThreadsPerCore=${threads:-1} RealMemory=$memory State=UNKNOWN
PartitionName=$PARTITION Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
say "wrote $CONF: node $host, $cpus CPUs, $memory MB, partition $PARTITION (default)"

# ---------------------------------------------------------------------------------- daemons
if ! munge -n </dev/null 2>/dev/null | unmunge >/dev/null 2>&1; then
    [ -f /etc/munge/munge.key ] || { mungekey --create 2>/dev/null || cannot "no munge key"; chown munge:munge /etc/munge/munge.key; }
    install -d -o munge -g munge -m 0755 /run/munge
    install -d -o munge -g munge -m 0700 /var/lib/munge /var/log/munge
    runuser -u munge -- /usr/sbin/munged || cannot "munged did not start"
    touch "$STATE/munged.ours"
    for _ in $(seq 20); do munge -n </dev/null 2>/dev/null | unmunge >/dev/null 2>&1 && break; sleep 0.5; done
fi

alive "$STATE/slurmctld.pid" || slurmctld -f "$CONF" || { cat "$STATE/slurmctld.log" >&2; exit 1; }
alive "$STATE/slurmd.pid" || slurmd -f "$CONF" || { cat "$STATE/slurmd.log" >&2; exit 1; }

for ((i = 0; i < WAIT * 2; i++)); do
    if node_idle; then
        up
    fi
    # a node that registered as down after an unclean stop is put back into service
    if [ "$((i % 10))" -eq 9 ] && sinfo -h -N -o %t 2>/dev/null | grep -qE 'down|drain'; then
        scontrol update nodename="$host" state=resume 2>/dev/null
    fi
    sleep 0.5
done
say "the node did not become idle within ${WAIT} s: $(sinfo -N 2>&1 | tail -1)"
tail -20 "$STATE/slurmctld.log" "$STATE/slurmd.log" >&2
exit 1
