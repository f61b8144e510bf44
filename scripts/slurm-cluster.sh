#!/usr/bin/env bash
# A real one-node Slurm cluster on localhost, every file of it in one folder: the farm's tests and
# its benchmark start one, run sbatch/squeue against it and stop it.
#
#   scripts/slurm-cluster.sh start DIR [NAME=VALUE]...
#                                        starts munged, slurmctld and slurmd; prints the line
#                                        `export SLURM_CONF=DIR/slurm.conf` once the node is idle;
#                                        each NAME=VALUE is added to slurm.conf (MaxArraySize=41)
#   scripts/slurm-cluster.sh stop DIR    stops them by the pids in DIR (never by name: another
#                                        cluster, or a studio's own, may run on the same machine)
#
# Runs as root without systemd (Debian 12's slurm-wlm 22.05 and munge, from scripts/setup.sh).
# Config, state, spool, logs, pid files and munge's key and socket all live in DIR, so two clusters
# in two folders do not meet, and removing DIR after `stop` leaves nothing behind.
set -euo pipefail

usage() { echo "usage: $0 start DIR [NAME=VALUE]... | stop DIR" >&2; exit 2; }
[ $# -ge 2 ] || usage
cmd=$1
dir=$2
shift 2
extra=("$@")
[ "$cmd" = start ] || [ ${#extra[@]} -eq 0 ] || usage
for line in "${extra[@]}"; do
    case "$line" in
    [A-Za-z]*=*) ;;
    *) echo "$0: '$line' is not a NAME=VALUE line for slurm.conf" >&2; exit 2 ;;
    esac
done

# Waits up to $1 tenths of a second for the command after it to succeed.
wait_for() {
    local tenths=$1; shift
    for ((i = 0; i < tenths; ++i)); do
        if "$@" > /dev/null 2>&1; then return 0; fi
        sleep 0.1
    done
    return 1
}

port_is_free() { [ -z "$(ss -Htan "sport = :$1")" ]; }

# Two free TCP ports next to each other for slurmctld and slurmd, from a range away from the
# usual services (and from Slurm's default 6817/6818, which a real installation may hold).
free_ports() {
    local p
    for ((p = 16817 + RANDOM % 2000 * 2; p < 30000; p += 2)); do
        if port_is_free "$p" && port_is_free $((p + 1)); then echo "$p"; return 0; fi
    done
    echo "$0: no two free ports found between 16817 and 30000" >&2
    return 1
}

# Whether a process runs: a daemon that has exited stays a zombie until whatever adopted it reaps
# it (in a container, a pid 1 that may take a second or two), and a zombie holds nothing.
alive() {
    local state
    state=$(sed -n 's/^State:[[:space:]]*\([A-Z]\).*/\1/p' "/proc/$1/status" 2> /dev/null) || return 1
    [ -n "$state" ] && [ "$state" != Z ]
}

# The pid in a pid file, if that process is still alive.
live_pid() {
    local f=$1 pid
    [ -s "$f" ] || return 1
    pid=$(cat "$f")
    alive "$pid" && echo "$pid"
}

# Sends SIGTERM to the daemon whose pid is in $1, waits up to 5 s, then SIGKILL.
stop_daemon() {
    local f=$1 pid
    pid=$(live_pid "$f") || return 0
    kill -TERM "$pid" 2> /dev/null || true
    for ((i = 0; i < 50; ++i)); do
        alive "$pid" || { rm -f "$f"; return 0; }
        sleep 0.1
    done
    echo "$0: pid $pid ($f) did not stop on SIGTERM within 5 s: SIGKILL" >&2
    kill -KILL "$pid" 2> /dev/null || true
    rm -f "$f"
}

stop() {
    # slurmd first: it ends the jobs' steps; then the controller; munged last, which both use.
    stop_daemon "$dir/slurmd.pid"
    stop_daemon "$dir/slurmctld.pid"
    stop_daemon "$dir/munge/munged.pid"
}

start() {
    for tool in munged mungekey slurmctld slurmd sinfo ss; do
        command -v "$tool" > /dev/null || { echo "$0: $tool is not installed (scripts/setup.sh installs slurm-wlm and munge)" >&2; exit 1; }
    done
    mkdir -p "$dir"
    dir=$(cd "$dir" && pwd)
    if live_pid "$dir/slurmctld.pid" > /dev/null || live_pid "$dir/munge/munged.pid" > /dev/null; then
        echo "$0: a cluster already runs in $dir (stop it first)" >&2
        exit 1
    fi
    mkdir -p "$dir/munge" "$dir/state" "$dir/spool" "$dir/log"
    # munged refuses a socket folder that others may write to.
    chmod 0755 "$dir" "$dir/munge"
    # If anything below fails, what did start is stopped again.
    trap 'echo "$0: start failed; logs in $dir/log and $dir/munge" >&2; stop' ERR

    [ -f "$dir/munge/munge.key" ] || mungekey --create --keyfile="$dir/munge/munge.key"
    chmod 0600 "$dir/munge/munge.key"
    # --force: munged refuses a socket that not everyone could reach through the folders above it,
    # and DIR may lie under one only its owner can enter (a checkout in a mktemp folder, as CI's
    # fresh clone may be). Every daemon and command of this cluster runs as root, which reaches it;
    # --force makes the refusal a warning in munged.log, and changes nothing else.
    munged --force --key-file="$dir/munge/munge.key" --socket="$dir/munge/munge.socket" --pid-file="$dir/munge/munged.pid" \
        --log-file="$dir/munge/munged.log" --seed-file="$dir/munge/munged.seed"
    wait_for 50 test -S "$dir/munge/munge.socket"

    local port node
    port=$(free_ports)
    # The node as slurmd sees this machine (its name, CPUs, sockets, cores, memory); UpTime is not
    # a node parameter.
    node=$(slurmd -C | head -n 1)
    local name=${node#NodeName=}
    name=${name%% *}
    cat > "$dir/slurm.conf" << EOF
# A one-node cluster on localhost, written by scripts/slurm-cluster.sh.
ClusterName=kage
SlurmctldHost=$name(127.0.0.1)
SlurmctldPort=$port
SlurmdPort=$((port + 1))
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$dir/munge/munge.socket
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
MpiDefault=none
ReturnToService=2
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
SchedulerParameters=batch_sched_delay=0,sched_interval=1,bf_interval=1
$node NodeAddr=127.0.0.1 State=UNKNOWN
PartitionName=debug Nodes=ALL Default=YES MaxTime=INFINITE State=UP
EOF
    printf '%s\n' "${extra[@]}" >> "$dir/slurm.conf"
    export SLURM_CONF="$dir/slurm.conf"
    # -c: a fresh cluster, no state from an earlier one in this folder.
    slurmctld -c
    wait_for 50 live_pid "$dir/slurmctld.pid"
    slurmd
    wait_for 50 live_pid "$dir/slurmd.pid"
    if ! wait_for 150 sh -c 'sinfo -h -N -o %t | grep -qx idle'; then
        echo "$0: the node did not become idle within 15 s:" >&2
        sinfo -N >&2 || true
        false
    fi
    trap - ERR
    echo "export SLURM_CONF=$SLURM_CONF"
}

case "$cmd" in
start) start ;;
stop) [ -d "$dir" ] || { echo "$0: no folder $dir" >&2; exit 1; }; stop ;;
*) usage ;;
esac
