#!/usr/bin/env bash
# Starts a single-node Slurm on this machine from Debian's packages (slurm-wlm, munge): munged,
# slurmctld and slurmd as root, one partition "debug" holding this node. For CI and for trying
# the Slurm executor on a workstation; a real cluster needs none of this (see README).
#
# Idempotent: when a Slurm already answers (sinfo), nothing is changed. An existing
# /etc/slurm/slurm.conf that this script did not write is left alone (this may be a cluster node).
# No cgroups (sandboxes and containers often lack them): proctrack/linuxproc, task/none.
# No slurmdbd: accounting_storage/none, so sacct has nothing; states come from squeue and
# scontrol, which keep finished jobs for MinJobAge seconds.
set -euo pipefail

conf=/etc/slurm/slurm.conf
marker="# written by vsl scripts/slurm_local.sh"
log_dir=/var/log/slurm

wait_idle() {
    for _ in $(seq 1 60); do
        state=$(sinfo --noheader --nodes="$(hostname -s)" --format=%t 2>/dev/null | head -1 || true)
        case "$state" in
            idle*|mix*|alloc*) echo "slurm_local: node $(hostname -s) is $state"; return 0 ;;
            drain*|down*) scontrol update nodename="$(hostname -s)" state=resume 2>/dev/null || true ;;
        esac
        sleep 1
    done
    echo "slurm_local: the node did not come up; logs in $log_dir" >&2
    tail -n 20 "$log_dir"/*.log >&2 || true
    return 1
}

if sinfo --noheader >/dev/null 2>&1 && [ -n "$(sinfo --noheader 2>/dev/null)" ]; then
    echo "slurm_local: a Slurm answers already"
    sinfo
    exit 0
fi

if [ "$(id -u)" -ne 0 ]; then
    echo "slurm_local: must run as root (it starts munged, slurmctld and slurmd)" >&2
    exit 1
fi

missing=()
for p in slurm-wlm munge; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
    echo "slurm_local: installing ${missing[*]}"
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

if [ -e "$conf" ] && ! grep -qF "$marker" "$conf"; then
    echo "slurm_local: $conf exists and was not written by this script; not touching it" >&2
    exit 1
fi

host=$(hostname -s)
# CPUs, sockets, cores, threads and memory exactly as slurmd sees them, so the node is not
# drained for a mismatch.
node_hw=$(slurmd -C | head -1 | sed -e "s/^NodeName=[^ ]* //")
mkdir -p /etc/slurm /var/spool/slurmctld /var/spool/slurmd "$log_dir" /run/munge
cat > "$conf" <<CONF
$marker
ClusterName=vsl-local
SlurmctldHost=$host
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
StateSaveLocation=/var/spool/slurmctld
SlurmdSpoolDir=/var/spool/slurmd
SlurmctldPidFile=/run/slurmctld.pid
SlurmdPidFile=/run/slurmd.pid
SlurmctldLogFile=$log_dir/slurmctld.log
SlurmdLogFile=$log_dir/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
ReturnToService=2
SlurmctldTimeout=30
SlurmdTimeout=30
InactiveLimit=0
KillWait=5
MinJobAge=600
SchedulerType=sched/backfill
SchedulerParameters=sched_interval=2
MaxArraySize=100000
NodeName=$host $node_hw State=UNKNOWN
PartitionName=debug Nodes=$host Default=YES MaxTime=INFINITE State=UP OverSubscribe=NO
CONF
# An empty cgroup.conf keeps slurmd from probing cgroups it does not use.
[ -e /etc/slurm/cgroup.conf ] || echo "$marker" > /etc/slurm/cgroup.conf

if [ ! -s /etc/munge/munge.key ]; then
    dd if=/dev/urandom bs=1 count=1024 of=/etc/munge/munge.key 2>/dev/null
fi
chown munge:munge /etc/munge/munge.key /run/munge 2>/dev/null || true
chmod 0400 /etc/munge/munge.key
if ! munge -n >/dev/null 2>&1; then
    mkdir -p /var/lib/munge /var/log/munge
    chown munge:munge /var/lib/munge /var/log/munge 2>/dev/null || true
    su -s /bin/sh munge -c "/usr/sbin/munged" 2>/dev/null || /usr/sbin/munged --force
    for _ in $(seq 1 20); do munge -n >/dev/null 2>&1 && break; sleep 0.5; done
fi
munge -n | unmunge >/dev/null

pgrep -x slurmctld >/dev/null || /usr/sbin/slurmctld -i
pgrep -x slurmd >/dev/null || /usr/sbin/slurmd
wait_idle
