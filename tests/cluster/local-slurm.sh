#!/usr/bin/env bash
# A real one-node SLURM cluster on this machine, to test profiles/slurm end to end.
#
#   bash tests/cluster/local-slurm.sh start    install slurm-wlm + munge if missing, write
#                                              /etc/slurm/slurm.conf, start munged, slurmctld
#                                              and slurmd, wait until the node is idle
#   bash tests/cluster/local-slurm.sh status   daemons, node and queue
#   bash tests/cluster/local-slurm.sh stop     cancel our jobs, stop the daemons started by
#                                              `start` (by their PID files, nothing else)
#   bash tests/cluster/local-slurm.sh run      start; the same smoke-config targets through
#                                              SLURM and locally (side by side), each in its
#                                              own copy of the tree; check each SLURM job's
#                                              CPUs, memory and time limit against its rule;
#                                              compare the smoke folder's tables/*.csv
#                                              (results/smoke/, config/smoke.yaml); stop
#
# Needs root (apt-get, /etc/slurm, daemons) and the repo's .venv with the cluster extra
# (`make install`, or `pip install -c constraints.txt -e '.[dev,cluster]'`).
# Jobs run as root on this machine, so they see the same .venv and /tmp.
#
# The targets (default `subset`): Figure 3's chain (3 meshes, 3 scalar bases, 3
# convergence runs, the fan-in table make_fig03_table, the report() figure) and Figure 6's
# tables (a vector basis, the transport and lemma experiments): 14 jobs, 5 dependency
# levels, every one with mem_mb and runtime; 12 go through sbatch, the table and the
# figure are `localrules` (common.smk: cheap jobs run by snakemake itself, printed as
# "localrule ...", which the resource check skips).
# Each SLURM job costs ~11 s of status polling per dependency level and two snakemake
# start-ups, so the whole smoke workflow (~115 jobs) takes ~7 min through SLURM; run it
# with COVDER_CLUSTER_TARGETS=all. The local smoke workflow as a whole is the test
# suite's (tests/test_workflow.py).
#
# Environment:
#   COVDER_SLURM_STATE    state/log/pid directory of the cluster (default /tmp/covder-slurm)
#   COVDER_CLUSTER_TREE   what `run` copies: `head` (default; `git archive HEAD`, what CI
#                         sees) or `worktree` (tracked + untracked, uncommitted edits included)
#   COVDER_CLUSTER_TARGETS  `subset` (default, above), `all` (the whole smoke workflow), or
#                         space-separated snakemake targets
#   COVDER_CLUSTER_TIMEOUT  seconds allowed for each snakemake run (default 900; a guard
#                         against hangs: the subset takes ~2 min through SLURM, the whole
#                         smoke workflow ~7 min, on a loaded 2-core machine)
#   COVDER_CLUSTER_KEEP   1 keeps the run directories after a PASS (always kept after a FAIL)
set -euo pipefail

REPO=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
STATE=${COVDER_SLURM_STATE:-/tmp/covder-slurm}
CONF=/etc/slurm/slurm.conf
PARTITION=debug
VENV=$REPO/.venv
TREE=${COVDER_CLUSTER_TREE:-head}
RUN_TIMEOUT=${COVDER_CLUSTER_TIMEOUT:-900}
# The smoke workflow's results folder (config/smoke.yaml's `results`, e.g. results/smoke).
SMOKE_RESULTS=$(sed -n 's/^results: *\([^ #]*\).*/\1/p' "$REPO/config/smoke.yaml")
SMOKE_RESULTS=${SMOKE_RESULTS:-results}
SUBSET_TARGETS=("$SMOKE_RESULTS/figures/fig03_sphere_convergence.png"
                "$SMOKE_RESULTS/tables/fig06_transport.csv"
                "$SMOKE_RESULTS/tables/lemma_checks.csv")
case ${COVDER_CLUSTER_TARGETS:-subset} in
    subset) TARGETS=("${SUBSET_TARGETS[@]}") ;;
    all) TARGETS=() ;;
    *) read -ra TARGETS <<<"$COVDER_CLUSTER_TARGETS" ;;
esac
# Marks the slurm.conf written here, so a foreign one is backed up, never overwritten.
CONF_MARK="# written by covder tests/cluster/local-slurm.sh"

# CPUs of this machine: nproc alone obeys OMP_NUM_THREADS, which run exports as 1.
CPUS=$(env -u OMP_NUM_THREADS -u OMP_THREAD_LIMIT nproc)

log() { printf '[local-slurm %s] %s\n' "$(date -u +%H:%M:%S)" "$*"; }
die() { log "ERROR: $*"; exit 1; }
now() { date +%s.%N; }
elapsed() { awk -v a="$1" -v b="$(now)" 'BEGIN { printf "%.1f", b - a }'; }

# --- install ------------------------------------------------------------------------------

install_packages() {
    if command -v slurmctld >/dev/null && command -v slurmd >/dev/null \
        && command -v sbatch >/dev/null && command -v munged >/dev/null; then
        log "slurm-wlm and munge already installed ($(slurmctld -V 2>/dev/null))"
        return
    fi
    [ "$(id -u)" = 0 ] || die "installing slurm-wlm needs root"
    log "installing slurm-wlm and munge (apt-get)"
    export DEBIAN_FRONTEND=noninteractive
    # A fresh machine may have no package lists yet: update once, only if the install fails.
    if ! apt-get install -y -qq --no-install-recommends slurm-wlm munge >"$STATE/apt.log" 2>&1
    then
        log "apt-get install failed; running apt-get update and retrying"
        apt-get update -qq >>"$STATE/apt.log" 2>&1
        apt-get install -y -qq --no-install-recommends slurm-wlm munge >>"$STATE/apt.log" 2>&1 \
            || { tail -20 "$STATE/apt.log"; die "apt-get install slurm-wlm munge failed"; }
    fi
    log "installed $(slurmctld -V)"
}

# --- config -------------------------------------------------------------------------------

write_conf() {
    local host cpus mem
    host=$(hostname -s)
    cpus=$CPUS
    # RealMemory ~95% of MemTotal: slurmd drains a node that reports less than configured.
    mem=$(awk '/^MemTotal:/ { printf "%d", $2 / 1024 * 0.95 }' /proc/meminfo)
    mkdir -p /etc/slurm
    if [ -f "$CONF" ] && ! grep -qF "$CONF_MARK" "$CONF"; then
        log "backing up the existing $CONF to $CONF.covder-backup"
        cp -p "$CONF" "$CONF.covder-backup"
    fi
    # Jobs (srun inside sbatch) read /etc/slurm/slurm.conf: the jobstep plugin drops
    # SLURM_CONF, and jobs then stay held. Hence the fixed path.
    cat >"$CONF" <<EOF
$CONF_MARK ($(date -u +%FT%TZ))
# One node, no cgroups, no accounting database. Remove with: local-slurm.sh stop; rm $CONF
ClusterName=covder
SlurmctldHost=$host(127.0.0.1)
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$STATE/munge/munge.socket.2
StateSaveLocation=$STATE/ctld
SlurmdSpoolDir=$STATE/spool
SlurmctldPidFile=$STATE/slurmctld.pid
SlurmdPidFile=$STATE/slurmd.pid
SlurmctldLogFile=$STATE/slurmctld.log
SlurmdLogFile=$STATE/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
DefMemPerCPU=256
# squeue as the plugin's status command needs finished jobs listed for >= 3 x its
# first-check delay (600 s leaves room for a slow poll), and run's resource check reads
# every finished job of the run back: 3600 s covers the whole smoke workflow too.
MinJobAge=3600
MailProg=/bin/true
ReturnToService=2
SlurmdTimeout=300
InactiveLimit=0
KillWait=5
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=$PARTITION Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
    log "wrote $CONF (node $host, CPUs=$cpus, RealMemory=${mem} MB, partition $PARTITION)"
}

# --- daemons ------------------------------------------------------------------------------

# pid_alive FILE NAME: the PID in FILE is running and is the program NAME.
pid_alive() {
    local pid
    # munged deletes its own PID file on exit: the file may vanish between test and read.
    pid=$(tr -dc '0-9' 2>/dev/null <"$1") || return 1
    [ -n "$pid" ] && [ "$(ps -p "$pid" -o comm= 2>/dev/null)" = "$2" ]
}

wait_for() {  # wait_for SECONDS DESCRIPTION COMMAND...
    local limit=$1 what=$2 t0
    shift 2
    t0=$(date +%s)
    until "$@" >/dev/null 2>&1; do
        if [ $(( $(date +%s) - t0 )) -ge "$limit" ]; then
            log "timed out after ${limit}s waiting for $what"
            return 1
        fi
        sleep 0.2
    done
}

node_idle() { [ "$(sinfo -h -N -p "$PARTITION" -o %T 2>/dev/null | head -1)" = idle ]; }

start_cluster() {
    [ "$(id -u)" = 0 ] || die "start needs root"
    mkdir -p "$STATE"
    [ "${1:-}" = --installed ] || install_packages
    if pid_alive "$STATE/slurmctld.pid" slurmctld && pid_alive "$STATE/slurmd.pid" slurmd \
        && node_idle; then
        log "cluster already running (state in $STATE)"
        return
    fi
    write_conf
    # A fresh controller state: jobs left by an earlier (killed) run must not come back.
    if ! pid_alive "$STATE/slurmctld.pid" slurmctld; then
        rm -rf "$STATE/ctld" "$STATE/spool"
    fi
    mkdir -p "$STATE/ctld" "$STATE/spool"
    # munged refuses directories writable by others; its socket, pid, log and seed live here.
    mkdir -p "$STATE/munge"
    chown munge:munge "$STATE/munge"
    chmod 0755 "$STATE/munge"
    if [ ! -s /etc/munge/munge.key ]; then
        log "creating /etc/munge/munge.key"
        runuser -u munge -- mungekey --create --keyfile=/etc/munge/munge.key
    fi
    if pid_alive "$STATE/munge/munged.pid" munged; then
        log "munged already running"
    else
        runuser -u munge -- munged --socket="$STATE/munge/munge.socket.2" \
            --pid-file="$STATE/munge/munged.pid" --log-file="$STATE/munge/munged.log" \
            --seed-file="$STATE/munge/munged.seed"
        wait_for 10 "munged" test -S "$STATE/munge/munge.socket.2" \
            || die "munged did not start (see $STATE/munge/munged.log)"
        log "munged started (pid $(cat "$STATE/munge/munged.pid"))"
    fi
    pid_alive "$STATE/slurmctld.pid" slurmctld || slurmctld -f "$CONF"
    wait_for 20 "slurmctld" pid_alive "$STATE/slurmctld.pid" slurmctld \
        || { tail -20 "$STATE/slurmctld.log"; die "slurmctld did not start"; }
    pid_alive "$STATE/slurmd.pid" slurmd || slurmd -f "$CONF"
    wait_for 20 "slurmd" pid_alive "$STATE/slurmd.pid" slurmd \
        || { tail -20 "$STATE/slurmd.log"; die "slurmd did not start"; }
    if ! wait_for 30 "the node to become idle" node_idle; then
        sinfo -N -l || true
        tail -20 "$STATE/slurmctld.log" "$STATE/slurmd.log" || true
        die "node not idle"
    fi
    log "cluster up: slurmctld pid $(cat "$STATE/slurmctld.pid"), slurmd pid" \
        "$(cat "$STATE/slurmd.pid"); $(sinfo -h -o '%P %a %D %T %C' | head -1) (CPUs A/I/O/T)"
}

# stop_pid FILE NAME: TERM the daemon in FILE (only if it is NAME), KILL it after 10 s.
stop_pid() {
    local pid i
    if ! pid_alive "$1" "$2"; then
        rm -f "$1"
        return
    fi
    pid=$(tr -dc '0-9' 2>/dev/null <"$1") || return 0
    kill -TERM "$pid" 2>/dev/null || true
    for i in $(seq 50); do
        pid_alive "$1" "$2" || break
        sleep 0.2
    done
    if pid_alive "$1" "$2"; then
        log "$2 (pid $pid) ignored TERM; sending KILL"
        kill -KILL "$pid" 2>/dev/null || true
    fi
    rm -f "$1"
    log "stopped $2 (pid $pid)"
}

stop_cluster() {
    local jobs
    if pid_alive "$STATE/slurmctld.pid" slurmctld; then
        # Everything in this private cluster was submitted by us.
        jobs=$(squeue -h -o %i 2>/dev/null || true)
        if [ -n "$jobs" ]; then
            log "cancelling jobs: $(echo $jobs)"
            # shellcheck disable=SC2086
            scancel $jobs 2>/dev/null || true
            wait_for 20 "jobs to end" test -z "$(squeue -h -t R,CG -o %i 2>/dev/null)" || true
        fi
    fi
    stop_pid "$STATE/slurmd.pid" slurmd
    stop_pid "$STATE/slurmctld.pid" slurmctld
    stop_pid "$STATE/munge/munged.pid" munged
}

status_cluster() {
    local d f ok=0
    for d in munged:munge/munged.pid slurmctld:slurmctld.pid slurmd:slurmd.pid; do
        f=$STATE/${d#*:}
        if pid_alive "$f" "${d%%:*}"; then
            log "${d%%:*}: running (pid $(cat "$f"))"
        else
            log "${d%%:*}: not running"
            ok=1
        fi
    done
    if [ "$ok" = 0 ]; then
        sinfo -N -l
        squeue
    fi
    return "$ok"
}

# --- run: the smoke-config targets through SLURM and locally -------------------------------

# copy_tree DIR: the workflow's files (no results/, no .venv) into DIR.
copy_tree() {
    mkdir -p "$1"
    case $TREE in
        head) git -C "$REPO" archive HEAD | tar -x -C "$1" ;;
        worktree)
            (cd "$REPO" && git ls-files -z --cached --others --exclude-standard \
                | tar --null -T - --ignore-failed-read -cf - 2>/dev/null) | tar -x -C "$1" ;;
        *) die "COVDER_CLUSTER_TREE must be head or worktree, not '$TREE'" ;;
    esac
    # Results are rebuilt from nothing in each copy (a committed results/README.md may stay).
    find "$1/results" -mindepth 1 -maxdepth 1 ! -name README.md -exec rm -rf {} + 2>/dev/null \
        || true
}

# start_smoke NAME DIR ARGS...: snakemake on $TARGETS with the smoke config in DIR, in the
# background (log $RUN_DIR/NAME.log, PID in SMOKE_PIDS[NAME]), with the copy's own src/
# first on sys.path (the editable install points at $REPO/src, which may differ from HEAD).
declare -A SMOKE_PIDS=()
start_smoke() {
    local name=$1 dir=$2
    shift 2
    # SIGINT, not TERM: snakemake ignores TERM while it waits for jobs; on INT it cancels
    # its SLURM jobs and exits. timeout runs in a process group of its own (a Ctrl-C does
    # not reach it), so it runs in the background and the INT/TERM trap forwards the
    # signal (a foreground child would also hold the trap back until it ended).
    # The targets go first: --configfile takes every argument after it up to a flag.
    (
        cd "$dir"
        export PYTHONPATH=$dir/src${PYTHONPATH:+:$PYTHONPATH}
        exec timeout -s INT -k 30 "$RUN_TIMEOUT" \
            "$VENV/bin/snakemake" "${TARGETS[@]}" --configfile config/smoke.yaml "$@"
    ) >"$RUN_DIR/$name.log" 2>&1 &
    SMOKE_PIDS[$name]=$!
}

# wait_smoke NAME: wait for that run; its exit status.
wait_smoke() {
    local name=$1 rc=0
    wait "${SMOKE_PIDS[$name]}" || rc=$?
    unset "SMOKE_PIDS[$name]"
    if [ "$rc" = 124 ]; then
        log "$name: timed out after ${RUN_TIMEOUT}s"
    fi
    return "$rc"
}

# finish_smoke NAME START: wait for run NAME, set SMOKE_ELAPSED (s since START); on
# failure show the end of its log and stop.
finish_smoke() {
    local name=$1 rc=0
    wait_smoke "$name" || rc=$?
    SMOKE_ELAPSED=$(elapsed "$2")
    if [ "$rc" != 0 ]; then
        tail -40 "$RUN_DIR/$name.log"
        log "$name run FAILED (exit $rc) after ${SMOKE_ELAPSED}s"
        exit 1
    fi
}

# interrupt_smoke: INT to every running snakemake (through timeout), wait for them to end.
interrupt_smoke() {
    local name pid i
    for name in "${!SMOKE_PIDS[@]}"; do
        pid=${SMOKE_PIDS[$name]}
        kill -0 "$pid" 2>/dev/null || continue
        log "interrupting the $name snakemake (pid $pid)"
        kill -INT "$pid" 2>/dev/null || true
    done
    for name in "${!SMOKE_PIDS[@]}"; do
        pid=${SMOKE_PIDS[$name]}
        for i in $(seq 300); do
            kill -0 "$pid" 2>/dev/null || break
            sleep 0.2
        done
        kill -KILL "$pid" 2>/dev/null || true
    done
}

# check_resources LOG: every job of the SLURM run's snakemake log went through sbatch and
# ran with its rule's threads as CPUs, mem_mb as memory and runtime as time limit (read
# back from slurmctld: finished jobs stay listed for MinJobAge), and completed.
check_resources() {
    "$VENV/bin/python" - "$1" <<'PYEOF'
import re
import subprocess
import sys

log = open(sys.argv[1]).read()
jobs = {}  # snakemake jobid: (rule, threads, mem_mb, runtime in minutes)
for m in re.finditer(r"^rule (\w+):\n((?:    .*\n)+)", log, re.M):
    body = m[2]
    jobid = re.search(r"^    jobid: (\d+)$", body, re.M)
    resources = re.search(r"^    resources: (.*)$", body, re.M)
    if not (jobid and resources):
        continue
    threads = re.search(r"^    threads: (\d+)$", body, re.M)
    res = dict(re.findall(r"(\w+)=([^,]+)", resources[1]))
    jobs[jobid[1]] = (m[1], int(threads[1]) if threads else 1, int(res["mem_mb"]),
                      int(res["runtime"]))
submitted = dict(re.findall(r"Job (\d+) has been submitted with SLURM jobid (\d+)", log))
out = subprocess.run(["squeue", "-h", "-t", "all", "-o", "%i|%C|%m|%l|%T"], check=True,
                     capture_output=True, text=True).stdout
slurm = {f[0]: f[1:] for f in (line.split("|") for line in out.split())}


def minutes(limit):  # squeue's [days-][hours:]minutes:seconds
    days, _, hms = limit.rpartition("-")
    parts = [int(x) for x in hms.split(":")]
    while len(parts) < 3:
        parts.insert(0, 0)
    return (int(days or 0) * 24 + parts[0]) * 60 + parts[1] + parts[2] / 60


problems = [f"job {j} ({jobs[j][0]}) was not submitted to SLURM"
            for j in sorted(set(jobs) - set(submitted), key=int)]
for job, sid in sorted(submitted.items(), key=lambda kv: int(kv[0])):
    rule, threads, mem, runtime = jobs.get(job, ("?", None, None, None))
    if sid not in slurm:
        problems.append(f"{rule}: SLURM job {sid} not listed by squeue")
        continue
    cpus, memory, limit, state = slurm[sid]
    want = (threads, f"{mem}M", runtime, "COMPLETED")
    got = (int(cpus), memory, minutes(limit), state)
    if got != want:
        problems.append(f"{rule} (SLURM job {sid}): CPUs, memory, time limit, state {got}, "
                        f"declared {want}")
if not jobs:
    problems.append("no jobs in the log")
for p in problems:
    print(p)
rules = sorted({v[0] for v in jobs.values()})
print(f"{len(submitted)} SLURM job(s) of {len(jobs)} ({len(rules)} rules); threads "
      f"{sorted({v[1] for v in jobs.values()})}, mem_mb {sorted({v[2] for v in jobs.values()})}, "
      f"runtime {sorted({v[3] for v in jobs.values()})} min: "
      + ("as declared" if not problems else f"{len(problems)} problem(s)"))
sys.exit(1 if problems else 0)
PYEOF
}

run_all() {
    local t status=0 n_csv
    # Globals, not locals: the EXIT trap prints them after run_all has returned.
    t_install=- t_start=- t_slurm=- t_local=- t_compare=- result=FAIL
    t_all=$(now)
    [ "$(id -u)" = 0 ] || die "run needs root"
    [ -x "$VENV/bin/snakemake" ] || die "no $VENV/bin/snakemake: run make install first"
    "$VENV/bin/python" -c "import snakemake_executor_plugin_slurm" 2>/dev/null \
        || die "snakemake-executor-plugin-slurm missing from $VENV:" \
               "pip install -c constraints.txt -e '.[dev,cluster]'"
    export PATH=$VENV/bin:$PATH
    export OMP_NUM_THREADS=${OMP_NUM_THREADS:-1} OPENBLAS_NUM_THREADS=${OPENBLAS_NUM_THREADS:-1}
    export COVDER_SLURM_PARTITION=$PARTITION
    RUN_DIR=$(mktemp -d /tmp/covder-cluster-run.XXXXXX)
    log "run directory $RUN_DIR (tree: $TREE, timeout ${RUN_TIMEOUT}s per workflow run)"

    summary() {
        log "timings (s): install $t_install, start $t_start, slurm run $t_slurm," \
            "local run $t_local, compare $t_compare, total $(elapsed "$t_all")"
        log "$result: SLURM vs local smoke-config targets (logs in $RUN_DIR)"
        # A plain closing line for CI: the tables compared (or the one failed step).
        if [ -s "$RUN_DIR/compare.counts" ]; then
            echo "cluster-test: $(cat "$RUN_DIR/compare.counts")"
        else
            echo "cluster-test: 0 passed, 1 failed"
        fi
    }
    cleanup() {
        local rc=$?
        trap - EXIT INT TERM
        interrupt_smoke
        log "stopping the cluster"
        stop_cluster || true
        summary
        if [ "$result" = PASS ] && [ "${COVDER_CLUSTER_KEEP:-0}" != 1 ]; then
            rm -rf "$RUN_DIR"
        fi
        exit "$rc"
    }
    trap cleanup EXIT
    trap 'exit 130' INT TERM

    mkdir -p "$STATE"
    t=$(now); install_packages; t_install=$(elapsed "$t")
    t=$(now); start_cluster --installed; t_start=$(elapsed "$t")

    copy_tree "$RUN_DIR/slurm"
    copy_tree "$RUN_DIR/local"
    log "copied the tree ($TREE) to $RUN_DIR/slurm and $RUN_DIR/local"
    if [ "${#TARGETS[@]}" = 0 ]; then
        log "targets: the whole smoke workflow (COVDER_CLUSTER_TARGETS=all)"
    else
        log "targets: ${TARGETS[*]}"
    fi

    # Side by side: the SLURM run mostly waits for status polls, so the local run costs
    # little extra time.
    log "slurm run: snakemake TARGETS --configfile config/smoke.yaml --profile profiles/slurm" \
        "(log: $RUN_DIR/slurm.log)"
    log "local run: snakemake TARGETS --configfile config/smoke.yaml --cores $CPUS" \
        "(log: $RUN_DIR/local.log)"
    t=$(now)
    start_smoke slurm "$RUN_DIR/slurm" --profile profiles/slurm
    start_smoke local "$RUN_DIR/local" --cores "$CPUS"
    finish_smoke local "$t"
    t_local=$SMOKE_ELAPSED
    log "local run done in ${t_local}s"
    finish_smoke slurm "$t"
    t_slurm=$SMOKE_ELAPSED
    log "slurm run done in ${t_slurm}s: $(grep -c 'submitted with SLURM jobid' "$RUN_DIR/slurm.log" || true)" \
        "SLURM jobs; $(grep -E '[0-9]+ of [0-9]+ steps' "$RUN_DIR/slurm.log" | tail -1)"

    log "checking each SLURM job's CPUs, memory and time limit against its rule"
    check_resources "$RUN_DIR/slurm.log" > "$RUN_DIR/resources.out" 2>&1 || status=$?
    cat "$RUN_DIR/resources.out"
    if [ "$status" != 0 ]; then
        log "SLURM jobs did not get their rules' resources"
        exit 1
    fi

    t=$(now)
    n_csv=$(find "$RUN_DIR/local/$SMOKE_RESULTS/tables" -name '*.csv' 2>/dev/null | wc -l)
    log "comparing $n_csv tables $SMOKE_RESULTS/tables/*.csv (numbers to 1e-10 relative)"
    # covder.compare: numbers to 1e-10 relative, text exactly, wall-clock columns skipped
    "$VENV/bin/covder" compare-tables "$RUN_DIR/slurm/$SMOKE_RESULTS/tables" \
        "$RUN_DIR/local/$SMOKE_RESULTS/tables" > "$RUN_DIR/compare.out" 2>&1 || status=$?
    cat "$RUN_DIR/compare.out"
    # tables named in difference lines ("name.column: ..." / "name.csv: only in ...")
    failed=$(grep -v 'table(s) compared' "$RUN_DIR/compare.out" | sed -E 's/[.:].*//' \
             | sort -u | grep -c . || true)
    echo "$((n_csv - failed)) passed, $failed failed" > "$RUN_DIR/compare.counts"
    t_compare=$(elapsed "$t")
    if [ "$status" != 0 ]; then
        log "tables differ"
        exit 1
    fi
    result=PASS
}

case ${1:-} in
    start) start_cluster ;;
    stop) stop_cluster ;;
    status) status_cluster ;;
    run) run_all ;;
    *) echo "usage: $0 start|stop|status|run" >&2; exit 2 ;;
esac
