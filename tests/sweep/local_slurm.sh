# A real single-node Slurm on this machine, from Debian's packages (munge, slurmctld, slurmd):
# its own munge key and socket, a generated slurm.conf on free loopback ports, state and logs in
# one folder. `source` it, then `start_local_slurm DIR` (exports SLURM_CONF; the daemons need
# root) and `stop_local_slurm` (also on exit).
start_local_slurm() {
  slurm_dir=$1
  mkdir -p "$slurm_dir"/{munge,state,spool,log}
  chmod 700 "$slurm_dir/munge"
  mungekey -c -k "$slurm_dir/munge/munge.key" || return 1
  munged -f --key-file="$slurm_dir/munge/munge.key" --socket="$slurm_dir/munge/socket" \
    --pid-file="$slurm_dir/munge/pid" --log-file="$slurm_dir/munge/log" \
    --seed-file="$slurm_dir/munge/seed" || return 1
  local ports
  ports=$(/usr/bin/python3 -c "
import socket
s = [socket.socket() for _ in range(2)]
for x in s: x.bind(('127.0.0.1', 0))
print(' '.join(str(x.getsockname()[1]) for x in s))")
  read -r controller_port node_port <<<"$ports"
  cat >"$slurm_dir/slurm.conf" <<CONF
ClusterName=granmod-test
SlurmctldHost=localhost
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$slurm_dir/munge/socket
CredType=cred/munge
SlurmctldPort=$controller_port
SlurmdPort=$node_port
StateSaveLocation=$slurm_dir/state
SlurmdSpoolDir=$slurm_dir/spool
SlurmctldPidFile=$slurm_dir/slurmctld.pid
SlurmdPidFile=$slurm_dir/slurmd.pid
SlurmctldLogFile=$slurm_dir/log/slurmctld.log
SlurmdLogFile=$slurm_dir/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/builtin
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MpiDefault=none
ReturnToService=2
InactiveLimit=0
KillWait=5
MinJobAge=600
NodeName=localhost NodeHostname=$(hostname) CPUs=$(nproc) RealMemory=1000 State=UNKNOWN
PartitionName=test Nodes=localhost Default=YES MaxTime=INFINITE State=UP
CONF
  export SLURM_CONF=$slurm_dir/slurm.conf
  slurmctld -i || return 1
  slurmd -N localhost || return 1
  local waited=0
  until sinfo -h -o %t 2>/dev/null | grep -q idle; do
    sleep 0.5; waited=$((waited + 1))
    [ $waited -lt 60 ] || { echo "local slurm: the node never became idle" >&2; return 1; }
  done
}

stop_local_slurm() {
  [ -n "${slurm_dir:-}" ] || return 0
  scontrol shutdown >/dev/null 2>&1
  local pid_file pid waited
  for pid_file in "$slurm_dir/slurmd.pid" "$slurm_dir/slurmctld.pid" "$slurm_dir/munge/pid"; do
    [ -f "$pid_file" ] || continue
    pid=$(cat "$pid_file")
    kill "$pid" 2>/dev/null
    waited=0  # gone before its folder is removed
    while kill -0 "$pid" 2>/dev/null && [ "$(ps -o stat= -p "$pid")" != Z ] && [ $waited -lt 50 ]; do
      sleep 0.2; waited=$((waited + 1))
    done
  done
  slurm_dir=
}

# wait_for_jobs SECONDS ID...: until none of the jobs (or their array tasks) is in the queue.
wait_for_jobs() {
  local limit=$1; shift
  local ids
  ids=$(IFS=,; echo "$*")
  local start=$SECONDS
  while [ -n "$(squeue -h -j "$ids" 2>/dev/null)" ]; do
    [ $((SECONDS - start)) -lt "$limit" ] || { echo "local slurm: jobs $ids still queued after $limit s" >&2; return 1; }
    sleep 0.5
  done
}
