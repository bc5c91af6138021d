#!/usr/bin/env bash
# Stop the one-node test cluster of tools/slurm/start.sh: cancel its jobs, then end slurmd,
# slurmctld and (when start.sh started it) munged, each by its pid file. The job record
# ($RTSA_SLURM_DIR/jobcomp.log) stays for a later start; the configuration
# /etc/slurm/slurm.conf is removed (start.sh writes it afresh): with a configuration and no
# controller, every `scontrol` waits about 9 s for it - and the SLURM executor plugin runs
# `scontrol show config` whenever Snakemake starts, so a stopped test cluster made every later
# `snakemake` call on the machine 9 s slower.
set -uo pipefail

STATE="${RTSA_SLURM_DIR:-/var/tmp/rtsa-slurm}"
CONF=/etc/slurm/slurm.conf
MARK="# one-node test cluster written by rtsa tools/slurm/start.sh"

say() { echo "slurm: $*" >&2; }

if [ ! -f "$CONF" ] || ! grep -qF "$MARK" "$CONF"; then
    say "no test cluster of tools/slurm/start.sh configured here; nothing to stop"
    exit 0
fi

stop_pid() {  # name, pid file: only that daemon, never a program that took over its pid since
    local pid
    [ -f "$2" ] || return 0
    pid="$(cat "$2")"
    if [ "$(cat "/proc/$pid/comm" 2>/dev/null)" = "$1" ]; then
        kill -TERM "$pid"
        for _ in $(seq 40); do kill -0 "$pid" 2>/dev/null || break; sleep 0.25; done
        kill -0 "$pid" 2>/dev/null && kill -KILL "$pid"
        say "stopped $1 ($pid)"
    fi
    rm -f "$2"
}

if [ -f "$STATE/slurmctld.pid" ] && [ "$(cat "/proc/$(cat "$STATE/slurmctld.pid")/comm" 2>/dev/null)" = slurmctld ]; then
    scancel --full --quiet --partition debug 2>/dev/null || true
fi
stop_pid slurmd "$STATE/slurmd.pid"
stop_pid slurmctld "$STATE/slurmctld.pid"
if [ -f "$STATE/munged.ours" ]; then
    stop_pid munged /run/munge/munged.pid
    rm -f "$STATE/munged.ours"
fi
rm -f "$CONF" && say "removed $CONF"
exit 0
