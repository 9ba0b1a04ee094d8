#!/usr/bin/env bash
# Issue 26: the README's Slurm example (examples/slurm/) on a real one-node Slurm. Installs Debian's slurm-wlm and
# munge if sbatch is missing, starts munged, slurmctld and slurmd (reusing any already running), submits the shard
# array and the dependent merge from a scratch folder, and checks every file of the merge byte-identical to the
# same study run in one process. Stops the daemons it started; exits non-zero on any failure.
set -euo pipefail
cd "$(dirname "$0")/.."
repo=$PWD
t0=$SECONDS
log() { printf '[slurm_check %3d s] %s\n' $((SECONDS - t0)) "$*"; }
fail() {
    reason=$*
    exit 1
}
reason="unexpected error"
state=/tmp/slurm # spool, state and logs of the cluster this script configures
started=()       # daemons this script started, stopped on exit
work=""
array="" merge=""

stop_started() {
    local d pid i
    for ((i = ${#started[@]} - 1; i >= 0; i--)); do
        d=${started[i]}
        case $d in
            munged) pid=$(cat /run/munge/munged.pid 2>/dev/null || true) ;;
            *) pid=$(cat "$state/$d.pid" 2>/dev/null || true) ;;
        esac
        [ -n "$pid" ] || continue
        kill "$pid" 2>/dev/null || continue
        for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.2; done
        log "stopped $d (pid $pid)"
    done
}
finish() {
    local rc=$?
    trap - EXIT
    trap "" PIPE # a closed stdout must not stop the cleanup
    if [ "$rc" -ne 0 ]; then
        [ -n "$array$merge" ] && scancel $array $merge 2>/dev/null || true
        if [ -n "$work" ]; then
            for f in "$work"/slurm-*.out; do [ -e "$f" ] && { echo "--- $f"; tail -n 20 "$f"; }; done
            log "scratch folder kept: $work"
        fi
        [ -e "$state/log/slurmctld.log" ] && { echo "--- slurmctld.log"; tail -n 15 "$state/log/slurmctld.log"; }
    elif [ -n "$work" ]; then
        rm -rf "$work"
    fi
    stop_started
    if [ "$rc" -eq 0 ]; then
        echo "slurm_check: PASS: $reason ($((SECONDS - t0)) s)"
    else
        echo "slurm_check: FAIL: $reason (exit $rc, $((SECONDS - t0)) s)"
    fi
    exit "$rc"
}
trap finish EXIT
trap 'reason="line $LINENO failed: $BASH_COMMAND"' ERR

# The README quotes the example files verbatim: each block follows a `<!-- file: PATH -->` line.
readme_block() {
    awk -v m="<!-- file: $1 -->" '$0 == m { f = 1; next } f && /^```/ { if (b) exit; b = 1; next } f && b' README.md
}
for f in examples/slurm/study_array.sbatch examples/slurm/submit.sh; do
    diff -u <(readme_block "$f") "$f" || fail "README.md's block for $f is not the file"
done
log "README.md quotes examples/slurm/study_array.sbatch and submit.sh verbatim"

if ! command -v sbatch >/dev/null; then
    log "installing slurmctld slurmd slurm-client munge"
    mkdir -p "$state/log"
    { apt-get update && DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends slurmctld slurmd slurm-client munge; } \
        >"$state/log/apt.log" 2>&1 || { tail -n 30 "$state/log/apt.log"; fail "apt-get install failed"; }
fi
version="slurm-wlm $(dpkg-query -W -f='${Version}' slurmctld 2>/dev/null || echo '(not from apt)')"
log "$version, munge $(dpkg-query -W -f='${Version}' munge 2>/dev/null || echo '(not from apt)')"

# A /dev/null that is not the character device (seen in containers) makes munged fail.
[ -c /dev/null ] || { rm -f /dev/null; mknod -m 666 /dev/null c 1 3; }
mkdir -p "$state"/{ctld,d,log} /run/munge
chown munge:munge /run/munge
[ -e /etc/munge/munge.key ] || runuser -u munge -- mungekey --create
if pgrep -x munged >/dev/null; then
    log "reusing the running munged"
else
    runuser -u munge -- /usr/sbin/munged
    started+=(munged)
fi
munge -n | unmunge >/dev/null || fail "munge credential round trip failed"

node=$(hostname -s)
if pgrep -x slurmctld >/dev/null || pgrep -x slurmd >/dev/null; then
    log "reusing the running Slurm daemons and their /etc/slurm/slurm.conf"
    pgrep -x slurmctld >/dev/null || fail "slurmd runs without slurmctld"
    pgrep -x slurmd >/dev/null || fail "slurmctld runs without slurmd"
else
    # One node at 127.0.0.1 (its name need not resolve), no cgroups (linuxproc + task/none load no cgroup
    # plugin), no accounting.
    mkdir -p /etc/slurm
    cat >/etc/slurm/slurm.conf <<EOF
ClusterName=ci
SlurmctldHost=$node(127.0.0.1)
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
StateSaveLocation=$state/ctld
SlurmdSpoolDir=$state/d
SlurmctldPidFile=$state/slurmctld.pid
SlurmdPidFile=$state/slurmd.pid
SlurmctldLogFile=$state/log/slurmctld.log
SlurmdLogFile=$state/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/filetxt
JobCompLoc=$state/log/jobcomp.txt
MpiDefault=none
ReturnToService=2
SchedulerType=sched/backfill
SlurmctldTimeout=30
SlurmdTimeout=30
NodeName=$node NodeAddr=127.0.0.1 CPUs=$(nproc) State=UNKNOWN
PartitionName=debug Nodes=$node Default=YES MaxTime=INFINITE State=UP
EOF
    slurmctld || fail "slurmctld did not start (see $state/log/slurmctld.log)"
    started+=(slurmctld)
    slurmd || fail "slurmd did not start (see $state/log/slurmd.log)"
    started+=(slurmd)
    log "started slurmctld and slurmd (node $node, $(nproc) CPUs)"
fi
for i in $(seq 60); do
    s=$(sinfo -h -n "$node" -o %T 2>/dev/null || true)
    case $s in idle | mixed | allocated) break ;; esac
    [ "$i" -lt 60 ] || fail "node $node is not up (state: ${s:-none})"
    sleep 0.5
done
log "node $node: $s"

cargo build --release --locked --bin posture-opt
target=$(cargo metadata --no-deps --format-version 1 | sed -n 's/.*"target_directory":"\([^"]*\)".*/\1/p')
[ -x "$target/release/posture-opt" ] || fail "no $target/release/posture-opt after the build"
export PATH="$target/release:$PATH"

# A scratch folder holding problems/, as the README's commands expect; the jobs inherit PATH and the folder.
work=$(mktemp -d /tmp/posture-opt-slurm.XXXXXX)
mkdir "$work/problems"
cp problems/gain-study.json "$work/problems/"
cd "$work"
# One line per job (array task or merge): id, name, state, exit code, run time, as the controller holds them.
job_line() {
    awk '{
        for (i = 1; i <= NF; i++) { k = $i; sub(/=.*/, "", k); v[k] = substr($i, length(k) + 2) }
        id = ("ArrayTaskId" in v) ? v["ArrayJobId"] "_" v["ArrayTaskId"] : v["JobId"]
        printf "    %-6s %-17s %-10s exit %-5s run %s\n", id, v["JobName"], v["JobState"], v["ExitCode"], v["RunTime"]
        delete v
    }'
}
job_states() {
    scontrol show job -o "$array" | job_line | sort
    [ -z "$merge" ] || scontrol show job -o "$merge" | job_line
}
log "submitting examples/slurm/submit.sh from $work ($(command -v posture-opt))"
t=$SECONDS
rc=0
merge=$("$repo/examples/slurm/submit.sh" 2>submit.err) || rc=$?
array=$(sed -n 's/^submitted array job //p' submit.err)
[ "$rc" -eq 0 ] || { cat submit.err; fail "submit.sh failed"; }
# Poll the queue every second (sbatch --wait polls after 2, 8, then every 32 s, and exits 0 when Slurm cancels
# the merge because a task failed), then check every job's final state.
while [ -n "$(squeue -h -j "$array,$merge" -o %i 2>/dev/null)" ]; do
    [ $((SECONDS - t)) -lt 600 ] || { job_states; fail "the jobs did not finish in 600 s"; }
    sleep 1
done
log "array job $array and merge job $merge left the queue after $((SECONDS - t)) s"
states=$(job_states)
echo "$states"
tasks=$(grep -c "^    ${array}_" <<<"$states" || true)
[ "$(grep -c ' COMPLETED  *exit 0:0 ' <<<"$states" || true)" -eq $((tasks + 1)) ] ||
    fail "a job of the array or the merge did not complete (states above)"
for f in slurm-*.out; do echo "    $f: $(tail -n 1 "$f")"; done

t=$SECONDS
posture-opt study problems/gain-study.json --threads "$(nproc)" --quiet --out single >single.log
log "single run in $((SECONDS - t)) s: $(tail -n 1 single.log)"

merged=out/gain-study/study
[ "$(cd single && find . -type f | sort)" = "$(cd $merged && find . -type f | sort)" ] ||
    fail "the merge and the single run wrote different file sets"
n=0
for f in $(cd single && find . -type f | sort); do
    cmp "single/$f" "$merged/$f" || fail "${f#./} differs between the merge and the single run"
    n=$((n + 1))
done
log "compared: $(cd single && find . -type f -printf '%P\n' | sort | tr '\n' ' ')"
reason="$version: $tasks array tasks + merge byte-identical to the single run in all $n files"
