#!/usr/bin/env bash
# A single-node Slurm on this machine (slurmctld + slurmd + munge on localhost), for the
# Slurm executor's test and for trying `eventlab batch run --executor slurm` without a
# cluster. Idempotent: running it again only starts what is not running and rewrites
# slurm.conf only when it would change. Needs root (apt-get, daemons).
#
#   sudo scripts/slurm-local.sh          # install (Debian: slurm-wlm, munge) and start
#   sudo scripts/slurm-local.sh --stop   # stop the daemons
#
# The node gets this machine's CPUs and memory (minus 512 MiB); one partition `debug`.
# Process tracking is linuxproc and there is no cgroup or accounting plugin, so it runs in
# containers (sacct is therefore unavailable; `eventlab batch status` does not need it).
set -euo pipefail

log() { printf 'slurm-local: %s\n' "$*" >&2; }
if [ "$(id -u)" -ne 0 ]; then
  log "run as root (apt-get and the Slurm daemons need it)"; exit 1
fi

CONF_DIR=/etc/slurm
CONF="$CONF_DIR/slurm.conf"

stop() {
  for d in slurmd slurmctld; do
    if pid=$(pgrep -x "$d"); then log "stopping $d ($pid)"; kill $pid || true; fi
  done
}
if [ "${1:-}" = "--stop" ]; then stop; exit 0; fi

# 1. Packages (Debian 12: slurm-wlm pulls slurmctld, slurmd and slurm-client).
missing=()
command -v slurmctld >/dev/null 2>&1 || missing+=(slurm-wlm)
command -v munged >/dev/null 2>&1 || missing+=(munge)
if [ ${#missing[@]} -gt 0 ]; then
  log "installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

# 2. Munge: a key, a running daemon.
mkdir -p /etc/munge /run/munge /var/lib/munge /var/log/munge
if [ ! -s /etc/munge/munge.key ]; then
  log "creating /etc/munge/munge.key"
  dd if=/dev/urandom of=/etc/munge/munge.key bs=1024 count=1 status=none
fi
chown -R munge:munge /etc/munge /run/munge /var/lib/munge /var/log/munge
chmod 0400 /etc/munge/munge.key
chmod 0755 /run/munge
if ! pgrep -x munged >/dev/null; then
  log "starting munged"
  runuser -u munge -- /usr/sbin/munged
fi
munge -n | unmunge >/dev/null || { log "munge does not work"; exit 1; }

# 3. slurm.conf for one node with this machine's resources.
NODE=$(hostname -s)
CPUS=$(nproc)
MEM_MB=$(( $(awk '/^MemTotal:/ {print $2}' /proc/meminfo) / 1024 - 512 ))
mkdir -p "$CONF_DIR" /var/spool/slurmctld /var/spool/slurmd /var/log/slurm
new_conf=$(cat <<CONF
# Written by eventlab scripts/slurm-local.sh: a single-node cluster on localhost.
ClusterName=eventlab-local
SlurmctldHost=$NODE(127.0.0.1)
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
MpiDefault=none
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU_Memory
ReturnToService=2
StateSaveLocation=/var/spool/slurmctld
SlurmdSpoolDir=/var/spool/slurmd
SlurmctldPidFile=/run/slurmctld.pid
SlurmdPidFile=/run/slurmd.pid
SlurmctldLogFile=/var/log/slurm/slurmctld.log
SlurmdLogFile=/var/log/slurm/slurmd.log
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
MaxArraySize=100001
NodeName=$NODE NodeAddr=127.0.0.1 CPUs=$CPUS RealMemory=$MEM_MB State=UNKNOWN
PartitionName=debug Nodes=$NODE Default=YES MaxTime=INFINITE State=UP
CONF
)
changed=0
if [ ! -f "$CONF" ] || [ "$(cat "$CONF")" != "$new_conf" ]; then
  log "writing $CONF ($CPUS CPUs, $MEM_MB MiB on node $NODE)"
  printf '%s\n' "$new_conf" > "$CONF"
  changed=1
fi
if [ "$changed" = 1 ]; then stop; sleep 1; fi

# 4. Daemons.
if ! pgrep -x slurmctld >/dev/null; then log "starting slurmctld"; slurmctld; fi
if ! pgrep -x slurmd >/dev/null; then log "starting slurmd"; slurmd; fi

# 5. Wait for the controller and an idle node.
for _ in $(seq 1 60); do
  if scontrol ping 2>/dev/null | grep -q UP; then break; fi
  sleep 1
done
scontrol ping | grep -q UP || { log "slurmctld does not answer; see /var/log/slurm/slurmctld.log"; exit 1; }
for _ in $(seq 1 60); do
  state=$(sinfo -h -n "$NODE" -o %T 2>/dev/null | head -1)
  case "$state" in
    idle*|mixed*|allocated*) log "ready: node $NODE is $state"; exit 0 ;;
    down*|drain*) scontrol update nodename="$NODE" state=resume 2>/dev/null || true ;;
  esac
  sleep 1
done
log "node $NODE did not become idle (state: ${state:-unknown}); see /var/log/slurm/slurmd.log"
exit 1
