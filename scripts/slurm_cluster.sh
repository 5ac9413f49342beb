#!/usr/bin/env bash
# A single-node Slurm cluster on this machine, from Debian's packages, for `make test-cluster`.
#
#   scripts/slurm_cluster.sh up       install what is missing, start munged (unless one runs), a private MariaDB,
#                                     slurmdbd, slurmctld and slurmd; wait until a job runs. A state directory
#                                     left by an earlier `up` whose daemons are gone is cleared first
#   scripts/slurm_cluster.sh down     cancel the cluster's jobs, stop only the daemons `up` started, remove the
#                                     files it wrote (packages stay installed)
#   scripts/slurm_cluster.sh status   which of the daemons `up` started still run, and sinfo
#   scripts/slurm_cluster.sh logs     the last lines of the cluster's logs (make test-cluster prints them on failure)
#
# Root only (it writes /etc/slurm and starts daemons). slurmdbd (Slurm's accounting, over MariaDB) is there
# because submitit asks `sacct` for the state of a job that ended without a result (a cancelled task): without
# accounting every poll warns, and submitit's code counts the state it then gets (UNKNOWN) as not finished.
# MariaDB runs as a private instance (its own data directory, socket and port) that leaves any system
# database alone. State, logs and the list of what was started: $HRI_SLURM_STATE (default
# /var/lib/hri_bench-slurm).
set -euo pipefail

STATE=${HRI_SLURM_STATE:-/var/lib/hri_bench-slurm}
DB_PORT=${HRI_SLURM_DB_PORT:-3307}
CLUSTER=hri_bench
MARK="# hri_bench test cluster (scripts/slurm_cluster.sh)"
PACKAGES=(munge slurm-wlm slurmdbd mariadb-server)
COMMANDS=(munged slurmctld slurmd slurmdbd mariadbd sacctmgr)

say() { echo "slurm_cluster: $*"; }
die() { echo "slurm_cluster: error: $*" >&2; exit 1; }

need_root() { [ "$(id -u)" = 0 ] || die "run as root (it installs packages, writes /etc/slurm, starts daemons)"; }

wait_for() {  # wait_for SECONDS DESCRIPTION COMMAND...: until the command succeeds
    local limit=$1 what=$2; shift 2
    for _ in $(seq "$((limit * 2))"); do
        if "$@" >/dev/null 2>&1; then return 0; fi
        sleep 0.5
    done
    die "timed out after ${limit}s waiting for $what (logs in $STATE)"
}

started() { echo "$1 $2" >> "$STATE/started"; }      # name pid: a daemon we started
created() { echo "$1" >> "$STATE/created"; }         # a file we wrote outside $STATE

install_packages() {
    local missing=0
    for c in "${COMMANDS[@]}"; do command -v "$c" >/dev/null || missing=1; done
    if [ "$missing" = 0 ]; then return 0; fi
    say "installing ${PACKAGES[*]} (apt-get)"
    local policy=/usr/sbin/policy-rc.d ours=0
    if [ ! -e "$policy" ]; then  # packages must not start their own daemons: `up` starts what it needs
        printf '#!/bin/sh\nexit 101\n' > "$policy"; chmod 755 "$policy"; ours=1
    fi
    DEBIAN_FRONTEND=noninteractive apt-get update -q >/dev/null
    DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends "${PACKAGES[@]}" >/dev/null
    if [ "$ours" = 1 ]; then rm -f "$policy"; fi
    for c in "${COMMANDS[@]}"; do command -v "$c" >/dev/null || die "$c not found after installing ${PACKAGES[*]}"; done
}

start_munge() {
    if munge -n 2>/dev/null | unmunge >/dev/null 2>&1; then
        say "munged already runs: using it"; return 0
    fi
    if [ ! -s /etc/munge/munge.key ]; then
        mungekey --create --keyfile=/etc/munge/munge.key; chown munge:munge /etc/munge/munge.key
        chmod 400 /etc/munge/munge.key; created /etc/munge/munge.key
    fi
    mkdir -p /run/munge /var/log/munge /var/lib/munge; chown munge:munge /run/munge /var/log/munge /var/lib/munge
    runuser -u munge -- /usr/sbin/munged --pid-file=/run/munge/munged.pid
    wait_for 20 munged sh -c 'munge -n | unmunge'
    started munged "$(cat /run/munge/munged.pid)"
}

start_mariadb() {  # a private server: its own directory (owned by mysql: data, socket, pid, log) and port
    local dir=$STATE/mariadb
    mkdir -p "$dir"; chown mysql:mysql "$dir"
    if [ ! -d "$dir/data/mysql" ]; then
        mariadb-install-db --user=mysql --datadir="$dir/data" --auth-root-authentication-method=socket \
            --skip-test-db >"$STATE/mariadb-install.log" 2>&1 || die "mariadb-install-db failed: $STATE/mariadb-install.log"
    fi
    mariadbd --no-defaults --user=mysql --datadir="$dir/data" --socket="$dir/mysqld.sock" --port="$DB_PORT" \
        --bind-address=127.0.0.1 --pid-file="$dir/mysqld.pid" --log-error="$dir/mysqld.log" >"$STATE/mariadbd.out" 2>&1 &
    started mariadbd $!
    wait_for 60 "MariaDB on port $DB_PORT" mariadb --socket="$dir/mysqld.sock" -u root -e "SELECT 1"
    mariadb --socket="$dir/mysqld.sock" -u root -e "
        CREATE DATABASE IF NOT EXISTS slurm_acct_db;
        CREATE USER IF NOT EXISTS 'slurm'@'127.0.0.1' IDENTIFIED BY 'hri_bench';
        CREATE USER IF NOT EXISTS 'slurm'@'localhost' IDENTIFIED BY 'hri_bench';
        GRANT ALL ON slurm_acct_db.* TO 'slurm'@'127.0.0.1';
        GRANT ALL ON slurm_acct_db.* TO 'slurm'@'localhost';"
}

write_configs() {
    local host cpus mem
    host=$(hostname -s)
    cpus=$(nproc)
    mem=$(( $(awk '/MemTotal/ {print $2}' /proc/meminfo) / 1024 - 512 ))
    mkdir -p /etc/slurm "$STATE/slurmctld" "$STATE/slurmd"
    for f in /etc/slurm/slurm.conf /etc/slurm/slurmdbd.conf; do
        if [ -e "$f" ] && ! grep -qF "$MARK" "$f"; then die "$f exists and is not ours: not touching this machine's Slurm"; fi
        [ -e "$f" ] || created "$f"
    done
    cat > /etc/slurm/slurm.conf <<EOF
$MARK: written by \`up\`, removed by \`down\`
ClusterName=$CLUSTER
SlurmctldHost=$host(127.0.0.1)
SlurmUser=root
AuthType=auth/munge
StateSaveLocation=$STATE/slurmctld
SlurmdSpoolDir=$STATE/slurmd
SlurmctldPidFile=$STATE/slurmctld.pid
SlurmdPidFile=$STATE/slurmd.pid
SlurmctldLogFile=$STATE/slurmctld.log
SlurmdLogFile=$STATE/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
MpiDefault=none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/backfill
ReturnToService=2
AccountingStorageType=accounting_storage/slurmdbd
AccountingStorageHost=127.0.0.1
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
NodeName=localhost NodeAddr=127.0.0.1 NodeHostname=$host CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=debug Nodes=ALL Default=YES MaxTime=INFINITE State=UP
EOF
    cat > /etc/slurm/slurmdbd.conf <<EOF
$MARK: written by \`up\`, removed by \`down\`
AuthType=auth/munge
DbdHost=localhost
DbdAddr=127.0.0.1
SlurmUser=root
PidFile=$STATE/slurmdbd.pid
LogFile=$STATE/slurmdbd.log
StorageType=accounting_storage/mysql
StorageHost=127.0.0.1
StoragePort=$DB_PORT
StorageUser=slurm
StoragePass=hri_bench
StorageLoc=slurm_acct_db
EOF
    chmod 600 /etc/slurm/slurmdbd.conf
}

up() {
    need_root
    if [ -s "$STATE/started" ]; then
        if [ -e "$STATE/up_ok" ] && all_running; then
            say "already up (started by an earlier \`up\`; \`$0 down\` stops it)"; return 0
        fi
        # A state directory from an \`up\` that did not finish, or whose daemons are gone (a reboot, a killed
        # machine, a disk copied from a machine whose cluster was up): clear it as \`down\` would, then start afresh.
        say "$STATE is from an \`up\` that did not finish or whose daemons no longer run: clearing it first"
        down
    fi
    for d in slurmctld slurmd slurmdbd; do
        if pgrep -x "$d" >/dev/null; then die "a $d already runs on this machine: not starting a second cluster"; fi
    done
    install_packages
    mkdir -p "$STATE"; : > "$STATE/started"; : > "$STATE/created"; rm -f "$STATE/up_ok"
    cat /proc/sys/kernel/random/boot_id > "$STATE/boot_id"  # pids recorded below mean nothing after a reboot
    write_configs
    start_munge
    start_mariadb
    slurmdbd -D >"$STATE/slurmdbd.out" 2>&1 &
    started slurmdbd $!
    wait_for 60 slurmdbd sacctmgr -n list cluster
    sacctmgr -n list cluster format=cluster | grep -qw "$CLUSTER" || sacctmgr -i add cluster "$CLUSTER" >/dev/null
    slurmctld -D >"$STATE/slurmctld.out" 2>&1 &
    started slurmctld $!
    wait_for 60 slurmctld scontrol ping
    slurmd -D -N localhost >"$STATE/slurmd.out" 2>&1 &
    started slurmd $!
    wait_for 60 "the node to be idle" sh -c 'sinfo -h -N -o %t | grep -qx idle'
    timeout 60 srun -N1 -n1 -t 1 true || die "a test job (srun true) did not run (logs in $STATE)"
    wait_for 60 "the node to be idle after the test job" sh -c 'sinfo -h -N -o %t | grep -qx idle'
    : > "$STATE/up_ok"  # every daemon started and a job ran: only now is this cluster "up"
    say "up: $(sinfo -h -o '%P %D %c %m %t' | head -1) (partition nodes cpus memory state); state in $STATE"
}

ours() {  # ours NAME PID: that pid runs the daemon we started, in this boot (a pid recorded before a reboot,
          # or on the machine a disk was copied from, names some other process or none)
    [ "$(cat "$STATE/boot_id" 2>/dev/null)" = "$(cat /proc/sys/kernel/random/boot_id)" ] &&
        [ "$(cat "/proc/$2/comm" 2>/dev/null)" = "$1" ]
}

all_running() {  # every daemon listed in $STATE/started still runs
    local name pid
    while read -r name pid; do ours "$name" "$pid" || return 1; done < "$STATE/started"
}

stop_pid() {  # stop_pid NAME PID: only if that pid is still the process we started; says what it did
    local name=$1 pid=$2
    if ! ours "$name" "$pid"; then
        say "$name ($pid) was not running"; return 0
    fi
    kill -TERM "$pid" 2>/dev/null || true
    for _ in $(seq 60); do
        if ! kill -0 "$pid" 2>/dev/null; then say "stopped $name ($pid)"; return 0; fi
        sleep 0.5
    done
    kill -KILL "$pid" 2>/dev/null || true
    say "killed $name ($pid): it did not stop within 30 s"
}

down() {
    need_root
    [ -s "$STATE/started" ] || { say "nothing to stop (not started by \`up\`)"; rm -rf "$STATE"; return 0; }
    if scontrol ping >/dev/null 2>&1; then  # the cluster's own jobs (all of them are ours) end first
        squeue -h -o %A | sort -u | xargs -r scancel 2>/dev/null || true
        for _ in $(seq 60); do [ -z "$(squeue -h -o %A 2>/dev/null)" ] && break; sleep 0.5; done
    fi
    tac "$STATE/started" | while read -r name pid; do
        stop_pid "$name" "$pid"
    done
    while read -r f; do rm -f "$f"; done < "$STATE/created"
    rmdir /etc/slurm 2>/dev/null || true
    rm -rf "$STATE"
    say "down"
}

status() {
    [ -s "$STATE/started" ] || { say "not up"; return 0; }
    while read -r name pid; do
        if ours "$name" "$pid"; then say "$name $pid running"; else say "$name $pid gone"; fi
    done < "$STATE/started"
    sinfo || true
}

logs() {  # the last lines of every log `up` keeps, for a failed test run (`down` removes them)
    [ -d "$STATE" ] || { say "no state directory $STATE"; return 0; }
    local f
    for f in "$STATE"/slurm*.log "$STATE"/*.out "$STATE"/mariadb/mysqld.log /var/log/munge/munged.log; do
        [ -s "$f" ] || continue
        echo "==> $f <=="; tail -n 10 "$f"
    done
}

case "${1:-}" in
    up) up ;;
    down) down ;;
    status) status ;;
    logs) logs ;;
    *) echo "usage: $0 up|down|status|logs" >&2; exit 2 ;;
esac
