#!/usr/bin/env bash
# A throwaway one-node Slurm cluster on this machine for the tests of `hdm batch`.
#
# Usage:
#   scripts/services/slurm.sh start DIR   start munged, slurmctld and slurmd, all their files in DIR
#   scripts/services/slurm.sh stop DIR    cancel its jobs and stop the three (fine if not running)
#
# start: creates DIR if needed, writes a munge key and DIR/slurm.conf (cluster hdmtest, one node
# named after `hostname -s` at 127.0.0.1 with all of this machine's CPUs, one partition `debug`,
# free ports, no cgroups, no accounting database), starts munged (socket DIR/munge.socket.2),
# slurmctld and slurmd directly (no systemd), waits until sinfo shows the node idle, then checks
# the whole chain with `sbatch --wait --array=0-3`. It writes DIR/env, to be sourced by the tests:
#   export SLURM_CONF=DIR/slurm.conf
# and prints the path of DIR/env as its last line on stdout. Running start again on a DIR whose
# daemons are all up only checks that the node answers and prints the path again.
# On failure it prints why and the daemons' log tails on stderr, stops what it started, and
# exits 1.
#
# Logs: DIR/munged.log, DIR/slurmctld.log, DIR/slurmd.log (and DIR/*.out for anything the daemons
# print before they log). Completed jobs are also listed in DIR/jobcomp.log. There is no
# slurmdbd: sacct does not work; use squeue / scontrol show job (finished jobs stay there for
# MinJobAge=300 s).
#
# It never uses the system-wide munged or Slurm daemons that Debian's packages may have started,
# nor /etc/slurm or /etc/munge: own key, socket, ports, pid files and state. The daemons run as
# root (SlurmUser=root), as CI does. Needs the Debian packages slurm-wlm and munge
# (scripts/install-deps.sh) and python3 (free ports).
set -euo pipefail

prog="slurm.sh"
die() { echo "$prog: error: $*" >&2; exit 1; }
usage() { echo "usage: $0 start DIR | stop DIR" >&2; exit 2; }

[ $# -eq 2 ] || usage
cmd="$1"
dir="$2"
[ -n "$dir" ] || usage
case "$cmd" in start | stop) ;; *) usage ;; esac

if [ "$cmd" = start ]; then
  mkdir -p "$dir" || die "cannot create $dir"
elif [ ! -d "$dir" ]; then
  echo "$prog: no folder $dir, so no cluster running there" >&2
  exit 0
fi
dir="$(cd "$dir" && pwd -P)"

conf="$dir/slurm.conf"
envfile="$dir/env"
msock="$dir/munge.socket.2"
mkey="$dir/munge.key"
export SLURM_CONF="$conf"

# pid of the daemon NAME (munged, slurmctld, slurmd) started from DIR, when it runs: its pid file
# names a live process (not a zombie) whose command line mentions DIR.
daemon_pid() {
  local f="$dir/$1.pid" pid state
  [ -s "$f" ] || return 1
  pid="$(tr -dc 0-9 2>/dev/null <"$f")" || return 1  # the daemon may remove it meanwhile
  [ -n "$pid" ] && [ -r "/proc/$pid/cmdline" ] || return 1
  state="$(awk '{print $3}' "/proc/$pid/stat" 2>/dev/null)" || return 1
  [ "$state" != Z ] && [ "$state" != X ] || return 1
  tr '\0' ' ' <"/proc/$pid/cmdline" | grep -qF "$dir/" || return 1
  echo "$pid"
}

# Stops one daemon: SIGTERM, up to 15 s, then SIGKILL.
stop_daemon() {
  local name="$1" pid i
  pid="$(daemon_pid "$name")" || { rm -f "$dir/$name.pid"; return 0; }
  kill -TERM "$pid" 2>/dev/null || true
  for i in $(seq 1 30); do
    daemon_pid "$name" >/dev/null || break
    sleep 0.5
  done
  if daemon_pid "$name" >/dev/null; then
    echo "$prog: $name ($pid) did not stop in 15 s, killing it" >&2
    kill -KILL "$pid" 2>/dev/null || true
    sleep 0.5
  fi
  rm -f "$dir/$name.pid"
  echo "$prog: stopped $name ($pid)" >&2
}

# Processes of this cluster's jobs that outlive slurmd: slurmstepd (it inherits slurmd's
# SLURM_CONF=DIR/slurm.conf) and job processes (SLURM_JOB_ID set, this SLURM_CONF).
leftover_pids() {
  local p envs
  for p in /proc/[0-9]*; do
    p="${p#/proc/}"
    [ "$p" != $$ ] || continue
    envs="$(tr '\0' '\n' 2>/dev/null <"/proc/$p/environ")" || continue
    grep -qxF "SLURM_CONF=$conf" <<<"$envs" || continue
    if [ "$(cat "/proc/$p/comm" 2>/dev/null)" = slurmstepd ] || grep -q '^SLURM_JOB_ID=' <<<"$envs"; then
      echo "$p"
    fi
  done
}

stop_cluster() {
  local i jobs
  if daemon_pid slurmctld >/dev/null; then
    jobs="$(timeout 15 squeue -h -o %A 2>/dev/null | sort -u | tr '\n' ' ')" || jobs=""
    if [ -n "${jobs// /}" ]; then
      echo "$prog: cancelling jobs $jobs" >&2
      # shellcheck disable=SC2086
      timeout 15 scancel $jobs 2>/dev/null || true
      for i in $(seq 1 20); do
        [ -z "$(timeout 10 squeue -h -t RUNNING,COMPLETING,CONFIGURING -o %A 2>/dev/null)" ] && break
        sleep 0.5
      done
    fi
  fi
  stop_daemon slurmd
  stop_daemon slurmctld
  local left
  left="$(leftover_pids | tr '\n' ' ')"
  if [ -n "${left// /}" ]; then
    echo "$prog: killing leftover job processes $left" >&2
    # shellcheck disable=SC2086
    kill -KILL $left 2>/dev/null || true
  fi
  stop_daemon munged
}

log_tails() {
  local f
  for f in munged.log munged.out slurmctld.log slurmctld.out slurmd.log slurmd.out; do
    [ -s "$dir/$f" ] || continue
    echo "$prog: last lines of $dir/$f:" >&2
    tail -n 25 "$dir/$f" | sed 's/^/  | /' >&2
  done
}

fail() {  # fail MESSAGE: logs, stop what we started, exit 1
  echo "$prog: error: $*" >&2
  log_tails
  stop_cluster >/dev/null 2>&1 || true
  echo "$prog: error: the Slurm cluster in $dir could not start (see above)" >&2
  exit 1
}

# Waits up to $1 seconds for the command after it to succeed.
wait_for() {
  local secs="$1" i
  shift
  for i in $(seq 1 $((secs * 2))); do
    if "$@"; then return 0; fi
    sleep 0.5
  done
  return 1
}

node_state() { timeout 10 sinfo -h -N -n "$host" -o %T 2>/dev/null | head -n 1; }
node_idle() { [ "$(node_state)" = idle ]; }
ctld_up() { timeout 10 scontrol ping 2>/dev/null | grep -q 'is UP'; }

start_cluster() {
  local b
  for b in munged mungekey munge unmunge slurmctld slurmd sbatch sinfo squeue scontrol scancel python3; do
    command -v "$b" >/dev/null || die "$b not found (install the Debian packages slurm-wlm and munge: scripts/install-deps.sh)"
  done
  [ ${#msock} -le 95 ] || die "DIR is too long for a unix socket path (${#msock} > 95 characters): $dir"
  host="$(hostname -s)"
  [ -n "$host" ] || die "hostname -s printed nothing"

  local running=0 d
  for d in munged slurmctld slurmd; do
    if daemon_pid "$d" >/dev/null; then running=$((running + 1)); fi
  done
  if [ "$running" -eq 3 ] && [ -s "$envfile" ]; then
    wait_for 30 node_idle || timeout 10 sinfo -h -N -n "$host" -o %T 2>/dev/null | grep -qE '^(idle|mixed|allocated|completing)' ||
      fail "the cluster in $dir runs but its node is $(node_state || echo unreachable)"
    echo "$prog: the cluster in $dir is already running" >&2
    echo "$envfile"
    return 0
  fi
  if [ "$running" -gt 0 ]; then
    echo "$prog: only part of the cluster in $dir runs; restarting it" >&2
    stop_cluster
  fi

  # --- munge: own key, socket, pid, log and seed files in DIR
  if [ ! -s "$mkey" ]; then
    rm -f "$mkey"
    mungekey -c -k "$mkey" >/dev/null 2>"$dir/mungekey.err" || { cat "$dir/mungekey.err" >&2; die "mungekey could not create $mkey"; }
  fi
  chmod 0400 "$mkey"
  chown "$(id -u)" "$mkey"
  rm -f "$msock" "$msock.lock"
  # munged wants its socket's folder traversable by everyone (clients of any user connect to
  # it); --force turns its remaining checks of the folders above DIR into warnings.
  chmod o+x "$dir"
  munged --force --key-file="$mkey" --socket="$msock" --pid-file="$dir/munged.pid" --log-file="$dir/munged.log" \
    --seed-file="$dir/munged.seed" --num-threads=2 </dev/null >>"$dir/munged.out" 2>&1 ||
    fail "munged did not start"
  wait_for 10 test -S "$msock" || fail "munged made no socket $msock in 10 s"
  munge -n -S "$msock" 2>/dev/null | unmunge -S "$msock" >/dev/null 2>&1 ||
    fail "munge -n | unmunge through $msock fails"

  # --- slurm.conf: free ports, this machine's CPUs and most of its memory
  local ports ctld_port slurmd_port cpus mem_total mem
  ports="$(python3 -c '
import socket
ss = [socket.socket() for _ in range(2)]
for s in ss: s.bind(("127.0.0.1", 0))
print(" ".join(str(s.getsockname()[1]) for s in ss))
for s in ss: s.close()')"
  read -r ctld_port slurmd_port <<<"$ports"
  cpus="$(nproc)"
  mem_total="$(free -m | awk '/^Mem:/ {print $2}')"
  mem=$((mem_total - mem_total / 10))
  [ $((mem_total - mem)) -ge 512 ] || mem=$((mem_total - 512))
  [ "$mem" -ge 256 ] || mem=256
  mkdir -p "$dir/state" "$dir/spool" "$dir/verify"
  chmod 0700 "$dir/state" "$dir/spool"

  cat >"$conf" <<EOF
# Written by scripts/services/slurm.sh: a throwaway one-node test cluster, $(date -Is).
ClusterName=hdmtest
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$msock
MpiDefault=none
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/filetxt
JobCompLoc=$dir/jobcomp.log
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/backfill
SchedulerParameters=batch_sched_delay=0,sched_interval=1
SlurmdParameters=config_overrides
PropagateResourceLimits=NONE
ReturnToService=2
SlurmctldTimeout=60
SlurmdTimeout=120
MessageTimeout=10
InactiveLimit=0
KillWait=5
MinJobAge=300
Waittime=0
MailProg=/bin/true
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/slurmctld.log
SlurmdLogFile=$dir/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
NodeName=$host NodeAddr=127.0.0.1 NodeHostname=$host CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=debug Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
  # No cgroups: nothing above uses them, and slurmd must not look for a system-wide cgroup.conf.
  cat >"$dir/cgroup.conf" <<EOF
# Written by scripts/services/slurm.sh: no cgroup constraints (proctrack/linuxproc, task/none).
CgroupAutomount=no
ConstrainCores=no
ConstrainRAMSpace=no
ConstrainSwapSpace=no
ConstrainDevices=no
EOF
  printf 'export SLURM_CONF=%q\n' "$conf" >"$envfile"

  # --- the daemons (they fork into the background; their output never reaches our stdout/stderr,
  # which a test harness waits on)
  rm -f "$dir/slurmctld.pid" "$dir/slurmd.pid"
  slurmctld -f "$conf" </dev/null >>"$dir/slurmctld.out" 2>&1 || fail "slurmctld did not start"
  wait_for 30 ctld_up || fail "slurmctld does not answer scontrol ping after 30 s"
  slurmd -f "$conf" -N "$host" </dev/null >>"$dir/slurmd.out" 2>&1 || fail "slurmd did not start"
  if ! wait_for 60 node_idle; then
    fail "node $host is not idle after 60 s (sinfo: $(node_state || echo nothing))"
  fi

  # --- end to end: a job array through sbatch
  rm -f "$dir"/verify/out_*.txt
  local out
  # shellcheck disable=SC2016  # $SLURM_ARRAY_TASK_ID is for the job's shell
  if ! out="$(timeout 60 sbatch --wait --array=0-3 --job-name=hdm-svc-check --chdir="$dir/verify" \
      --output="$dir/verify/out_%a.txt" --time=1 --wrap 'echo $SLURM_ARRAY_TASK_ID' 2>&1)"; then
    echo "$out" | sed 's/^/  | /' >&2
    fail "the check job array (sbatch --wait --array=0-3) failed or took over 60 s"
  fi
  local i
  for i in 0 1 2 3; do
    [ "$(cat "$dir/verify/out_$i.txt" 2>/dev/null)" = "$i" ] ||
      fail "the check job array did not write $dir/verify/out_$i.txt with '$i'"
  done
  echo "$prog: Slurm $(sinfo -V | awk '{print $2}') cluster hdmtest ready in $dir (node $host, $cpus CPUs, ${mem} MB; slurmctld :$ctld_port, slurmd :$slurmd_port)" >&2
  echo "$envfile"
}

case "$cmd" in
  start) start_cluster ;;
  stop) stop_cluster ;;
esac
