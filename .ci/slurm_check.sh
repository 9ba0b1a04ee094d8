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
    { apt-get update && DEBIAN_FRONTEND=noninteractive apt-get install -y slurmctld slurmd slurm-client munge; } \
        >"$state/log/apt.log" 2>&1 || { tail -n 30 "$state/log/apt.log"; fail "apt-get install failed"; }
fi
version=$(sinfo --version)
log "$version; $(dpkg-query -W -f='munge ${Version}' munge 2>/dev/null || munge --version)"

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
    # One node, no cgroups (linuxproc + task/none load no cgroup plugin), no accounting.
    mkdir -p /etc/slurm
    cat >/etc/slurm/slurm.conf <<EOF
ClusterName=ci
SlurmctldHost=$node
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
NodeName=$node CPUs=$(nproc) State=UNKNOWN
PartitionName=debug Nodes=$node Default=YES MaxTime=INFINITE State=UP
EOF
    slurmctld && started+=(slurmctld)
    slurmd && started+=(slurmd)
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
export PATH="$repo/target/release:$PATH"

# A scratch folder holding problems/, as the README's commands expect; the jobs inherit PATH and the folder.
work=$(mktemp -d /tmp/posture-opt-slurm.XXXXXX)
mkdir "$work/problems"
cp problems/gain-study.json "$work/problems/"
cd "$work"
log "submitting examples/slurm/submit.sh --wait from $work"
t=$SECONDS
merge=$(timeout 600 "$repo/examples/slurm/submit.sh" --wait 2>submit.err) || {
    cat submit.err
    array=$(sed -n 's/^submitted array job //p' submit.err)
    fail "the array or the merge failed or timed out"
}
array=$(sed -n 's/^submitted array job //p' submit.err)
log "array job $array and merge job $merge done in $((SECONDS - t)) s"
grep -h "JobId=${array}_\|JobId=$merge " "$state/log/jobcomp.txt" 2>/dev/null |
    sed -E 's/.*(JobId=[^ ]+).*(JobState=[^ ]+).*(StartTime=[^ ]+).*(EndTime=[^ ]+).*/    \1 \2 \3 \4/' || true
cat slurm-*.out

t=$SECONDS
posture-opt study problems/gain-study.json --threads "$(nproc)" --quiet --out single
log "single run in $((SECONDS - t)) s"

merged=out/gain-study/study
[ "$(cd single && find . -type f | sort)" = "$(cd $merged && find . -type f | sort)" ] ||
    fail "the merge and the single run wrote different file sets"
n=0
for f in $(cd single && find . -type f | sort); do
    cmp "single/$f" "$merged/$f" || fail "${f#./} differs between the merge and the single run"
    n=$((n + 1))
done
log "compared: $(cd single && find . -type f -printf '%P\n' | sort | tr '\n' ' ')"
reason="$version: $(ls -d shards/* | wc -l) array tasks + merge byte-identical to the single run in all $n files"
