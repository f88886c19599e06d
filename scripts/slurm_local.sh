#!/usr/bin/env bash
# A one-node SLURM cluster on this machine, with accounting (slurmdbd on
# MariaDB), for testing profiles/slurm against a real scheduler.
#
#   bash scripts/slurm_local.sh start    # install (Debian packages), configure, start, wait for an idle node
#   bash scripts/slurm_local.sh status   # which daemons run; sinfo
#   bash scripts/slurm_local.sh env      # the line to source: export SLURM_CONF=...
#   bash scripts/slurm_local.sh stop     # stop what start started and remove its state directory
#
# Everything start writes lives in one directory, $RP2B_SLURM_DIR (default
# /tmp/rp2b-slurm): configuration, daemon state, logs, pid files and the
# MariaDB data, plus one symbolic link, /etc/slurm/slurm.conf -> that
# directory's slurm.conf. The link is needed because SLURM_CONF alone does not
# reach the job steps: the jobstep executor plugin removes every SLURM_*
# variable before it calls srun, so srun inside a job reads the default
# /etc/slurm/slurm.conf, as on a real site. start refuses to replace an
# /etc/slurm/slurm.conf that is not its own link; stop removes the link.
# munged is started only if no munge daemon answers (then with its socket in
# /run/munge and Debian's key /etc/munge/munge.key, created if missing), and
# stopped only if start started it. The Debian packages stay installed.
# A failed start leaves what it had started running, for inspection; stop
# removes it.
# Needs root (apt-get, daemons). Ports: RP2B_SLURM_PORT_CTLD (6817),
# RP2B_SLURM_PORT_SLURMD (6818), RP2B_SLURM_PORT_DBD (6819),
# RP2B_SLURM_PORT_DB (6820, MariaDB on 127.0.0.1).
# A failure to start prints one line "slurm_local: cannot start: <why>" and exits 1.
set -euo pipefail

D=${RP2B_SLURM_DIR:-/tmp/rp2b-slurm}
PORT_CTLD=${RP2B_SLURM_PORT_CTLD:-6817}
PORT_SLURMD=${RP2B_SLURM_PORT_SLURMD:-6818}
PORT_DBD=${RP2B_SLURM_PORT_DBD:-6819}
PORT_DB=${RP2B_SLURM_PORT_DB:-6820}
CLUSTER=rp2b
ACCOUNT=rp2b
PARTITION=rp2b
NODE=$(hostname -s)
export SLURM_CONF="$D/etc/slurm.conf"
PACKAGES=(slurmctld slurmd slurmdbd slurm-client munge mariadb-server)
MUNGE_SOCKET=/run/munge/munge.socket.2

die() { echo "slurm_local: cannot start: $*" >&2; exit 1; }
log_tail() { [ -s "$1" ] && tail -n 1 "$1" | tr -s ' \t' ' ' | cut -c1-200 || echo "no log at $1"; }

pid_alive() {  # pid file -> 0 if its process runs
    [ -s "$1" ] && kill -0 "$(cat "$1")" 2>/dev/null
}

port_check() {  # name port -> dies if something listens there already
    local who
    who=$(ss -Hltnp "sport = :$2" 2>/dev/null | head -n 1)
    [ -z "$who" ] || die "port $2 for $1 is in use ($(echo "$who" | grep -o 'users:.*' || echo "$who"))"
}

wait_for() {  # seconds description command... -> 0 when the command succeeds in time
    local t=$1 i; shift
    for ((i = 0; i < t * 4; i++)); do
        "$@" >/dev/null 2>&1 && return 0
        sleep 0.25
    done
    return 1
}

install_packages() {
    local missing=0 c
    for c in slurmctld slurmd slurmdbd sacctmgr sinfo munged mariadbd mariadb-install-db; do
        command -v "$c" >/dev/null 2>&1 || missing=1
    done
    [ $missing = 0 ] && return 0
    [ "$(id -u)" = 0 ] || die "SLURM is not installed and installing it needs root (apt-get install ${PACKAGES[*]})"
    echo "slurm_local: installing ${PACKAGES[*]} (apt-get)"
    # keep the packages' maintainer scripts from starting daemons with their
    # own configuration (Debian's documented policy-rc.d switch)
    local policy_created=0
    if [ ! -e /usr/sbin/policy-rc.d ]; then
        printf '#!/bin/sh\nexit 101\n' > /usr/sbin/policy-rc.d && chmod +x /usr/sbin/policy-rc.d
        policy_created=1
    fi
    local rc=0
    { apt-get update -q && DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends "${PACKAGES[@]}"; } \
        > "$D/log/apt.log" 2>&1 || rc=$?
    [ $policy_created = 1 ] && rm -f /usr/sbin/policy-rc.d
    [ $rc = 0 ] || die "apt-get install failed: $(log_tail "$D/log/apt.log") (see $D/log/apt.log)"
}

start_munge() {
    if munge -n -S "$MUNGE_SOCKET" 2>/dev/null | unmunge -S "$MUNGE_SOCKET" >/dev/null 2>&1; then
        return 0  # a munge daemon answers already (ours from an earlier start, or the system's)
    fi
    [ -s /etc/munge/munge.key ] || { mungekey --create --keyfile=/etc/munge/munge.key >/dev/null 2>&1 && chown munge:munge /etc/munge/munge.key && chmod 600 /etc/munge/munge.key; } \
        || die "munge has no key /etc/munge/munge.key and mungekey could not create one"
    mkdir -p /run/munge /var/lib/munge /var/log/munge
    chown munge:munge /run/munge /var/lib/munge /var/log/munge
    chmod 755 /run/munge
    mkdir -p "$D/munge" && chown munge:munge "$D/munge"
    runuser -u munge -- munged --force --pid-file="$D/munge/munged.pid" --log-file="$D/munge/munged.log" 2>"$D/log/munged.err" \
        || die "munge is not running: munged failed: $(log_tail "$D/log/munged.err")"
    wait_for 10 bash -c "munge -n -S $MUNGE_SOCKET | unmunge -S $MUNGE_SOCKET" \
        || die "munge is not running: munged does not answer on $MUNGE_SOCKET ($(log_tail "$D/munge/munged.log"))"
    wait_for 5 test -s "$D/munge/munged.pid" || die "munged wrote no pid file $D/munge/munged.pid"
    cp "$D/munge/munged.pid" "$D/run/munged.pid"  # marks munged as started by us
}

start_mariadb() {
    pid_alive "$D/mysql/mariadb.pid" && return 0
    port_check MariaDB "$PORT_DB"
    mkdir -p "$D/mysql"
    chown mysql:mysql "$D/mysql"
    if [ ! -d "$D/mysql/data/mysql" ]; then
        mariadb-install-db --no-defaults --user=mysql --datadir="$D/mysql/data" --auth-root-authentication-method=socket \
            --skip-test-db > "$D/log/mariadb-install.log" 2>&1 \
            || die "mariadb-install-db failed: $(log_tail "$D/log/mariadb-install.log")"
    fi
    # --innodb-use-native-aio=0: no Linux AIO in sandboxed kernels
    rm -f "$D/mysql/mariadb.log"
    setsid mariadbd --no-defaults --user=mysql --datadir="$D/mysql/data" --socket="$D/mysql/mysqld.sock" \
        --port="$PORT_DB" --bind-address=127.0.0.1 --pid-file="$D/mysql/mariadb.pid" --log-error="$D/mysql/mariadb.log" \
        --innodb-use-native-aio=0 --innodb-buffer-pool-size=256M --innodb-lock-wait-timeout=900 \
        < /dev/null > /dev/null 2>&1 &
    wait_for 60 mariadb-admin --no-defaults --socket="$D/mysql/mysqld.sock" ping \
        || die "MariaDB did not start: $(log_tail "$D/mysql/mariadb.log")"
    wait_for 10 test -s "$D/mysql/mariadb.pid" || die "MariaDB wrote no pid file $D/mysql/mariadb.pid"
    cp "$D/mysql/mariadb.pid" "$D/run/mariadb.pid"
}

db_password() {
    [ -s "$D/etc/db_password" ] || { head -c 18 /dev/urandom | base64 | tr -d '/+=' > "$D/etc/db_password"; chmod 600 "$D/etc/db_password"; }
    cat "$D/etc/db_password"
}

setup_db_user() {
    local pw; pw=$(db_password)
    mariadb --no-defaults --socket="$D/mysql/mysqld.sock" -uroot > "$D/log/mariadb-setup.log" 2>&1 <<SQL || die "creating the slurm database user failed: $(log_tail "$D/log/mariadb-setup.log")"
CREATE USER IF NOT EXISTS 'slurm'@'127.0.0.1' IDENTIFIED BY '$pw';
CREATE USER IF NOT EXISTS 'slurm'@'localhost' IDENTIFIED BY '$pw';
CREATE DATABASE IF NOT EXISTS slurm_acct_db;
GRANT ALL ON slurm_acct_db.* TO 'slurm'@'127.0.0.1';
GRANT ALL ON slurm_acct_db.* TO 'slurm'@'localhost';
FLUSH PRIVILEGES;
SQL
}

write_configs() {
    local node_line
    node_line=$(slurmd -C | head -n 1) || die "slurmd -C cannot read this machine's CPUs and memory"
    case $node_line in NodeName=*) ;; *) die "slurmd -C printed no NodeName line: $node_line" ;; esac
    cat > "$D/etc/slurm.conf" <<EOF
# written by scripts/slurm_local.sh: one node, this machine's real cores and memory
ClusterName=$CLUSTER
SlurmctldHost=$NODE(127.0.0.1)
SlurmctldPort=$PORT_CTLD
SlurmdPort=$PORT_SLURMD
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
StateSaveLocation=$D/state
SlurmdSpoolDir=$D/spool/%n
SlurmctldPidFile=$D/run/slurmctld.pid
SlurmdPidFile=$D/run/slurmd.pid
SlurmctldLogFile=$D/log/slurmctld.log
SlurmdLogFile=$D/log/slurmd.log
MpiDefault=none
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
ReturnToService=2
InactiveLimit=0
KillWait=10
MinJobAge=300
JobAcctGatherType=jobacct_gather/linux
JobAcctGatherFrequency=30
AccountingStorageType=accounting_storage/slurmdbd
AccountingStorageHost=localhost
AccountingStoragePort=$PORT_DBD
AccountingStorageEnforce=associations,limits
$node_line NodeAddr=127.0.0.1 State=UNKNOWN
PartitionName=$PARTITION Nodes=$NODE Default=YES MaxTime=INFINITE State=UP
EOF
    cat > "$D/etc/slurmdbd.conf" <<EOF
# written by scripts/slurm_local.sh
AuthType=auth/munge
DbdHost=localhost
DbdPort=$PORT_DBD
SlurmUser=root
PidFile=$D/run/slurmdbd.pid
LogFile=$D/log/slurmdbd.log
StorageType=accounting_storage/mysql
StorageHost=127.0.0.1
StoragePort=$PORT_DB
StorageUser=slurm
StoragePass=$(db_password)
StorageLoc=slurm_acct_db
EOF
    chmod 600 "$D/etc/slurmdbd.conf"
    link_conf
}

SYSTEM_CONF=/etc/slurm/slurm.conf

link_conf() {  # /etc/slurm/slurm.conf -> $SLURM_CONF, unless another configuration is there
    if [ -L "$SYSTEM_CONF" ] && [ "$(readlink "$SYSTEM_CONF")" = "$SLURM_CONF" ]; then return 0; fi
    if [ -e "$SYSTEM_CONF" ] || [ -L "$SYSTEM_CONF" ]; then
        die "$SYSTEM_CONF exists and is not this script's link to $SLURM_CONF (another SLURM configuration; move it away or stop that cluster)"
    fi
    mkdir -p "$(dirname "$SYSTEM_CONF")"
    ln -s "$SLURM_CONF" "$SYSTEM_CONF"
}

start_daemon() {  # name port command... (the daemon forks; its pid file is $D/run/<name>.pid)
    local name=$1 port=$2; shift 2
    pid_alive "$D/run/$name.pid" && return 0
    port_check "$name" "$port"
    "$@" > "$D/log/$name.out" 2>&1 || die "$name exited at start: $(log_tail "$D/log/$name.log")"
    wait_for 30 bash -c "ss -Hltn 'sport = :$port' | grep -q ." \
        || die "$name does not listen on port $port: $(log_tail "$D/log/$name.log")"
}

sacctmgr_setup() {
    wait_for 30 sacctmgr -n list cluster || die "slurmdbd does not answer sacctmgr: $(log_tail "$D/log/slurmdbd.log")"
    local user; user=$(id -un)
    [ -n "$(sacctmgr -n -P list cluster "$CLUSTER" format=cluster)" ] \
        || sacctmgr -i add cluster "$CLUSTER" > "$D/log/sacctmgr.log" 2>&1 || die "sacctmgr add cluster failed: $(log_tail "$D/log/sacctmgr.log")"
    [ -n "$(sacctmgr -n -P list account "$ACCOUNT" format=account)" ] \
        || sacctmgr -i add account "$ACCOUNT" cluster="$CLUSTER" description="rp2b test account" organization=rp2b \
            >> "$D/log/sacctmgr.log" 2>&1 || die "sacctmgr add account failed: $(log_tail "$D/log/sacctmgr.log")"
    [ -n "$(sacctmgr -n -P list assoc cluster="$CLUSTER" account="$ACCOUNT" user="$user" format=user)" ] \
        || sacctmgr -i add user "$user" account="$ACCOUNT" cluster="$CLUSTER" defaultaccount="$ACCOUNT" \
            >> "$D/log/sacctmgr.log" 2>&1 || die "sacctmgr add user failed: $(log_tail "$D/log/sacctmgr.log")"
}

node_state() { sinfo -h -n "$NODE" -o %t 2>/dev/null | head -n 1; }

cmd_start() {
    [ "$(id -u)" = 0 ] || die "needs root (it starts munged, MariaDB and the SLURM daemons)"
    mkdir -p "$D"/{etc,run,log,state,spool}
    chmod 755 "$D" "$D/log"
    install_packages
    start_munge
    start_mariadb
    setup_db_user
    write_configs
    start_daemon slurmdbd "$PORT_DBD" slurmdbd
    sacctmgr_setup
    start_daemon slurmctld "$PORT_CTLD" slurmctld
    start_daemon slurmd "$PORT_SLURMD" slurmd -N "$NODE"
    local s=""
    for _ in $(seq 1 120); do
        s=$(node_state)
        case $s in idle) break ;; drain*|down*|inval*|fail*) scontrol update nodename="$NODE" state=resume >/dev/null 2>&1 || true ;; esac
        sleep 0.5
    done
    [ "$s" = idle ] || die "node $NODE is '${s:-unknown}', not idle: $(sinfo -h -R -n "$NODE" -o '%E' 2>/dev/null | head -n 1) $(log_tail "$D/log/slurmd.log")"
    echo "slurm_local: cluster $CLUSTER up: node $NODE idle ($(sinfo -h -n "$NODE" -o '%c CPUs, %m MB')), partition $PARTITION, account $ACCOUNT"
    echo "slurm_local: export SLURM_CONF=$SLURM_CONF"
}

cmd_status() {
    local name up=0
    for name in munged mariadb slurmdbd slurmctld slurmd; do
        if pid_alive "$D/run/$name.pid"; then echo "$name: running (pid $(cat "$D/run/$name.pid"))"; up=$((up + 1))
        elif [ $name = munged ] && munge -n 2>/dev/null | unmunge >/dev/null 2>&1; then echo "munged: running (not started by this script)"; up=$((up + 1))
        else echo "$name: not running"; fi
    done
    if [ -f "$SLURM_CONF" ] && pid_alive "$D/run/slurmctld.pid"; then
        sinfo
        echo "export SLURM_CONF=$SLURM_CONF"
    fi
    [ $up = 5 ]
}

stop_pid() {  # name -> stops the process of $D/run/<name>.pid, waits for it
    local f="$D/run/$1.pid" pid
    pid_alive "$f" || { rm -f "$f"; return 0; }
    pid=$(cat "$f")
    kill "$pid" 2>/dev/null || true
    for _ in $(seq 1 60); do kill -0 "$pid" 2>/dev/null || break; sleep 0.25; done
    kill -0 "$pid" 2>/dev/null && { kill -9 "$pid" 2>/dev/null || true; sleep 0.5; }
    rm -f "$f"
    echo "slurm_local: stopped $1 (pid $pid)"
}

cmd_stop() {
    if pid_alive "$D/run/slurmctld.pid"; then
        scancel --cluster="$CLUSTER" --user="$(id -un)" >/dev/null 2>&1 || true
        for _ in $(seq 1 60); do [ -z "$(squeue -h -o %i 2>/dev/null)" ] && break; sleep 0.5; done
    fi
    stop_pid slurmd
    # job steps left behind by a killed slurmd
    local p
    for p in $(pgrep -x slurmstepd || true); do
        grep -qz "^SLURM_CONF=$SLURM_CONF$" "/proc/$p/environ" 2>/dev/null && kill "$p" 2>/dev/null || true
    done
    stop_pid slurmctld
    stop_pid slurmdbd
    stop_pid mariadb
    stop_pid munged
    if [ -L "$SYSTEM_CONF" ] && [ "$(readlink "$SYSTEM_CONF")" = "$SLURM_CONF" ]; then rm -f "$SYSTEM_CONF"; fi
    rm -rf "$D"
    echo "slurm_local: stopped; removed $D"
}

case ${1:-} in
    start) cmd_start ;;
    stop) cmd_stop ;;
    status) cmd_status ;;
    env) echo "export SLURM_CONF=$SLURM_CONF" ;;
    *) echo "usage: $0 start|stop|status|env" >&2; exit 2 ;;
esac
