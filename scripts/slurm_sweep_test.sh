#!/usr/bin/env bash
# A sharded sweep on a real Slurm: installs Debian's slurm-wlm and munge if missing, starts a
# single-node cluster on this machine (slurmctld + slurmd, config in a temporary folder), writes
# the array job with `epivm sweep --slurm`, submits it, waits, and compares the merged sweep.csv
# with a local run of the same sweep (equal apart from the wall_seconds column). Stops the
# daemons it started. Usage: scripts/slurm_sweep_test.sh [path/to/epivm]  (run as root)
set -euo pipefail
cd "$(dirname "$0")/.."
epivm=$(realpath "${1:-target/release/epivm}")
[ -x "$epivm" ] || { echo "no epivm binary at $epivm (cargo build --release)"; exit 2; }

if ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq slurm-wlm munge >/dev/null
fi

work=$(mktemp -d /tmp/epivm-slurm.XXXXXX)
started=()
started_munged=""
cleanup() {
    for pid in "${started[@]}"; do kill "$pid" 2>/dev/null || true; done
    [ -z "$started_munged" ] || pkill -x munged || true
    sleep 1
    rm -rf "$work"
}
trap cleanup EXIT

# munge: the authentication every Slurm daemon and client uses.
if ! pgrep -x munged >/dev/null; then
    [ -s /etc/munge/munge.key ] || { mungekey --create --force 2>/dev/null || \
        dd if=/dev/urandom of=/etc/munge/munge.key bs=1 count=1024 2>/dev/null; }
    chown munge:munge /etc/munge/munge.key; chmod 400 /etc/munge/munge.key
    mkdir -p /run/munge /var/lib/munge /var/log/munge
    chown munge:munge /run/munge /var/lib/munge /var/log/munge
    runuser -u munge -- /usr/sbin/munged
    started_munged=1 # stopped by name at the end: it forks, so its pid is not known here
    sleep 1
fi

host=$(hostname -s)
cpus=$(nproc)
mem=$(awk '/MemTotal/ {print int($2 / 1024 * 0.8)}' /proc/meminfo)
mkdir -p "$work/state" "$work/spool" "$work/log"
cat > "$work/slurm.conf" <<CONF
ClusterName=epivm-test
SlurmctldHost=$host
SlurmUser=root
AuthType=auth/munge
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldLogFile=$work/log/slurmctld.log
SlurmdLogFile=$work/log/slurmd.log
SlurmctldPort=16817
SlurmdPort=16818
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
MpiDefault=none
ReturnToService=2
JobCompType=jobcomp/none
AccountingStorageType=accounting_storage/none
NodeName=$host CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=test Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF="$work/slurm.conf"
slurmctld -c -f "$SLURM_CONF"
slurmd -f "$SLURM_CONF"
sleep 2
started+=("$(cat "$work/slurmctld.pid")" "$(cat "$work/slurmd.pid")")
for _ in $(seq 60); do
    sinfo -h -o %t 2>/dev/null | grep -qE '^(idle|mix|alloc)' && break
    sleep 1
done
sinfo

# The sweep: nine small plates (three sizes, three tensions).
cat > "$work/template.ron" <<'RON'
Scene(
    name: "slurm_plate",
    seed: 2,
    generator: (name: "hex_plate", params: (nx: {{n}}, ny: 3, gamma_apical: {{gamma}}, gamma_basal: {{gamma}}, noise: 0.05)),
    forces: [(name: "surface_tension")],
    constraints: [(name: "volume_constraint")],
    boundary_conditions: [(name: "orthogonal_boundary")],
    solver: (name: "lbfgs", stop: (max_force: 1e-7, max_steps: 3000)),
)
RON
cat > "$work/sweep.ron" <<'RON'
Sweep(name: "slurm_test", scene: "template.ron", output: "out",
      grid: [("n", ["2", "3", "4"]), ("gamma", ["0.7", "1.0", "1.3"])])
RON

"$epivm" sweep "$work/sweep.ron" --out "$work/local" --jobs 2 --quiet
"$epivm" sweep "$work/sweep.ron" --out "$work/cluster" --slurm --shards 3 \
    --cpus-per-task 1 --time 00:10:00 --mem 500M
echo "== the generated array job =="; cat "$work/cluster/slurm/sweep.sbatch"
bash "$work/cluster/slurm/submit.sh"
for _ in $(seq 600); do
    [ -z "$(squeue -h 2>/dev/null)" ] && break
    sleep 1
done
[ -z "$(squeue -h)" ] || { echo "FAIL: jobs still queued after 10 min"; squeue; exit 1; }
cat "$work/cluster/slurm/merge.log"

drop_wall_time() {
    awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == "wall_seconds") w = i }
             { out = ""; for (i = 1; i <= NF; i++) if (i != w) out = out (out == "" ? "" : ",") $i; print out }' "$1"
}
if diff <(drop_wall_time "$work/local/sweep.csv") <(drop_wall_time "$work/cluster/sweep.csv"); then
    echo "PASS: the Slurm shards merged equal the local sweep ($(($(wc -l < "$work/local/sweep.csv") - 1)) points, bitwise apart from wall_seconds)"
else
    echo "FAIL: the merged sweep.csv differs from the local run"; exit 1
fi
