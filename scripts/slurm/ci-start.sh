#!/bin/bash
# Start a one-node Slurm on this machine, without systemd, for the tests: munged, slurmctld
# and slurmd, one node with all its cores, one partition, no accounting. Needs root and
# Debian's slurm-wlm and munge packages (the munge package makes /etc/munge/munge.key).
# Writes /etc/slurm/slurm.conf. ci-stop.sh stops the three daemons again.
set -eu
if sinfo -h -N -o %T 2>/dev/null | grep -qx idle; then
  echo "ci-start.sh: a Slurm node is up already"
  exit 0
fi
host=$(hostname -s)
cpus=$(nproc)
memory=$(($(free -m | awk '/^Mem:/{print $7}') * 9 / 10))
if [ ! -s /etc/munge/munge.key ]; then
  mungekey --create --force
  chown munge:munge /etc/munge/munge.key
  chmod 0400 /etc/munge/munge.key
fi
install -d -o munge -g munge -m 0755 /run/munge
runuser -u munge -- /usr/sbin/munged
munge -n | unmunge >/dev/null
install -d -o slurm -g slurm /var/spool/slurmctld /var/log/slurm
install -d /var/spool/slurmd /run/slurm
cat >/etc/slurm/slurm.conf <<CONF
ClusterName=ci
SlurmctldHost=$host
SlurmUser=slurm
SlurmdUser=root
AuthType=auth/munge
StateSaveLocation=/var/spool/slurmctld
SlurmdSpoolDir=/var/spool/slurmd
SlurmctldPidFile=/run/slurm/slurmctld.pid
SlurmdPidFile=/run/slurm/slurmd.pid
SlurmctldLogFile=/var/log/slurm/slurmctld.log
SlurmdLogFile=/var/log/slurm/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
ReturnToService=2
NodeName=$host CPUs=$cpus RealMemory=$memory State=UNKNOWN
PartitionName=debug Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
/usr/sbin/slurmctld
/usr/sbin/slurmd
for _ in $(seq 1 60); do
  if [ "$(sinfo -h -N -o %T 2>/dev/null)" = idle ]; then exit 0; fi
  sleep 1
done
echo "ci-start.sh: the Slurm node did not come up idle" >&2
sinfo -N -l >&2
exit 1
