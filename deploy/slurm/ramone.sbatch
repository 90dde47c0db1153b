#!/usr/bin/env bash
# ramone-tune on a Slurm allocation: the coordinator on the first node, the workers on the
# others (on the first node too when the allocation has only one), all over Cyclone DDS with
# deploy/cyclonedds/cluster.xml and the peers derived from the allocation.
#
#   sbatch [--nodes=N] [--ntasks-per-node=K] [--cpus-per-task=S] \
#          deploy/slurm/ramone.sbatch JOB_CONFIG OUT_DIR
#
# Submit from the source tree (or set RAMONE_HOME to it); the nodes must see it at the same
# path (a shared file system) with the binaries built in RAMONE_HOME/build/bin (or RAMONE_BIN).
# One worker per task slot of the other nodes (K per node, S evaluation slots each); the
# coordinator waits for all of them, then runs the job and writes OUT_DIR.
#
# Environment:
#   RAMONE_HOME      source tree (default: the submit directory)
#   RAMONE_BIN       directory of ramone-coordinator and ramone-worker (RAMONE_HOME/build/bin)
#   RAMONE_BACKEND   sim (walking episodes, default) or analytic (test functions)
#   RAMONE_DOMAIN    DDS domain id (default 0)
#   RAMONE_DDS_INTERFACE  network interface of the DDS traffic on every node; default: the
#                    one holding the node's Slurm address (NodeAddr) on the first node, the
#                    one routing to it on the others
#   RAMONE_DDS_CERTS DDS Security: a scripts/make-certs directory made with the worker ids
#                    worker-0 .. worker-<n-1>; the coordinator runs as identity coordinator,
#                    worker k as worker-k (deploy/cyclonedds/secure.xml)
#   RAMONE_TASK_TIMEOUT  seconds before an unanswered task is assigned again (default 30)
#
#SBATCH --job-name=ramone-tune
#SBATCH --nodes=2
#SBATCH --ntasks-per-node=1
#SBATCH --overcommit
set -euo pipefail

if [ $# -ne 2 ]; then
  echo "usage: sbatch deploy/slurm/ramone.sbatch JOB_CONFIG OUT_DIR" >&2
  exit 2
fi
config=$(realpath "$1")
out=$(realpath -m "$2")
home=${RAMONE_HOME:-${SLURM_SUBMIT_DIR:-$PWD}}
bin=${RAMONE_BIN:-$home/build/bin}
backend=${RAMONE_BACKEND:-sim}
domain=${RAMONE_DOMAIN:-0}
task=$home/deploy/slurm/ramone-task
for f in "$config" "$bin/ramone-coordinator" "$bin/ramone-worker" "$task"; do
  [ -e "$f" ] || { echo "ramone.sbatch: $f not found (RAMONE_HOME=$home)" >&2; exit 2; }
done

# The allocation: node names and the addresses Slurm knows them by.
mapfile -t nodes < <(scontrol show hostnames "$SLURM_JOB_NODELIST")
addr_of() {
  local a
  a=$(scontrol show node "$1" | sed -n 's/.*NodeAddr=\([^ ]*\).*/\1/p')
  echo "${a:-$1}"
}
first=${nodes[0]}
coordinator_addr=$(addr_of "$first")
peers="<Discovery><Peers>"
for n in "${nodes[@]}"; do peers+="<Peer address=\"$(addr_of "$n")\"/>"; done
peers+="</Peers></Discovery>"

per_node=${SLURM_NTASKS_PER_NODE:-1}
per_node=${per_node%%(*}  # "2(x3)" -> "2"
slots=${SLURM_CPUS_PER_TASK:-1}
if [ ${#nodes[@]} -eq 1 ]; then
  worker_nodes=1
  placement=(--nodelist="$first")
else
  worker_nodes=$(( ${#nodes[@]} - 1 ))
  placement=(--exclude="$first")
fi
workers=$(( worker_nodes * per_node ))
# The workers' --job: the config's job_id (JobConfig's default "sweep" when it has none).
job_id=$(sed -n 's/^[[:space:]]*job_id:[[:space:]]*"\([^"]*\)".*/\1/p' "$config" | head -n 1)
job_id=${job_id:-sweep}

export RAMONE_DDS_URI_BASE="file://$home/deploy/cyclonedds/cluster.xml,$peers"
export RAMONE_DDS_PEER=$coordinator_addr
export RAMONE_COORDINATOR_ADDR=$coordinator_addr
export RAMONE_SECURE_XML=$home/deploy/cyclonedds/secure.xml
echo "ramone.sbatch: job $SLURM_JOB_ID, coordinator on $first ($coordinator_addr), $workers" \
  "$backend worker(s) of $slots slot(s) on $worker_nodes node(s), domain $domain," \
  "peers: ${nodes[*]}"

# Workers: one step, one task each; ids worker-<rank> (the certificate names of make-certs).
srun --overlap --nodes="$worker_nodes" --ntasks="$workers" --ntasks-per-node="$per_node" \
  "${placement[@]}" --kill-on-bad-exit=0 \
  "$task" worker "$bin/ramone-worker" --backend "$backend" --slots "$slots" \
  --domain "$domain" --job "$job_id" &
worker_step=$!

rc=0
srun --overlap --nodes=1 --ntasks=1 --nodelist="$first" \
  "$task" coordinator "$bin/ramone-coordinator" --config "$config" --out "$out" \
  --min-workers "$workers" --domain "$domain" --task-timeout "${RAMONE_TASK_TIMEOUT:-30}" || rc=$?

# The workers shut down cleanly on SIGTERM (srun passes it on to every task).
kill -TERM "$worker_step" 2>/dev/null || true
wait "$worker_step" || true
echo "ramone.sbatch: coordinator exited with $rc; results in $out"
exit "$rc"
