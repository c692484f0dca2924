#!/usr/bin/env bash
# Issue 12, criterion 5: the two dynamics on the proliferating plate, 5 seeds each.
#
#   [MAX_CELLS=N] [RATE=R] [T1_THRESHOLD=L] [DYNAMICS="growing_plate ..."] [EPIVM=bin]
#       scripts/growth_dynamics.sh [OUT_DIR] [SEEDS...]
#       (defaults: MAX_CELLS=300, RATE=0.05 (the scenes' growth rate), T1_THRESHOLD=0.05 (the
#        scenes' t1_transitions threshold; the new edge is 1.5x it), both scenes,
#        output/growth_dynamics, seeds 1 2 3 4 5)
#
# Runs scenes/growing_plate.ron (overdamped Euler) and scenes/growing_plate_quasi_static.ron
# (quasi-static stages, L-BFGS) for each seed under `nice -n 10` with the release binary, both
# stopped at MAX_CELLS cells (the scenes' `stop.max_cells` replaced; 1000 is the scenes' own,
# but ten quasi-static runs to 1000 cells take hours on a shared 2-core machine), then prints
# each run's wall time, steps, cell count and late side distribution (`side_fractions_late`:
# the last quarter of the samples), and per dynamics the mean and seed-to-seed standard
# deviation of the fractions of 4- to 8-sided apical faces and the median costs. A run already
# done in OUT_DIR is kept. Not a CI test: each run takes minutes.
set -euo pipefail
cd "$(dirname "$0")/.."
max_cells=${MAX_CELLS:-300}
# A slower growth rate gives the overdamped dynamics more relaxation time per division: its
# side distribution should approach the quasi-static one as RATE -> 0.
rate=${RATE:-0.05}
threshold=${T1_THRESHOLD:-0.05}
read -r -a dynamics_list <<< "${DYNAMICS:-growing_plate growing_plate_quasi_static}"
out=${1:-output/growth_dynamics}
shift || true
seeds=("$@")
[ ${#seeds[@]} -gt 0 ] || seeds=(1 2 3 4 5)
# EPIVM=path: a binary already built (default: build target/release/epivm).
if [ -n "${EPIVM:-}" ]; then epivm=$EPIVM; else cargo build --release --bin epivm; epivm=target/release/epivm; fi
mkdir -p "$out"
for dynamics in "${dynamics_list[@]}"; do
  for seed in "${seeds[@]}"; do
    dir="$out/$dynamics/seed_$seed"
    if [ -f "$dir/summary.json" ]; then
      echo "kept $dir (done before)"; continue
    fi
    mkdir -p "$dir"
    sed -e "s/^    seed: [0-9]*,/    seed: $seed,/" -e "s/max_cells: Some([0-9]*)/max_cells: Some($max_cells)/" \
      -e "s/law: \"exponential\", rate: 0.05,/law: \"exponential\", rate: $rate,/" \
      -e "s/params: (threshold: 0.05, length:/params: (threshold: $threshold, length:/" \
      "scenes/$dynamics.ron" > "$dir/scene.ron"
    grep -q "rate: $rate," "$dir/scene.ron" || { echo "no growth rate to set in scenes/$dynamics.ron" >&2; exit 1; }
    grep -q "threshold: $threshold," "$dir/scene.ron" || { echo "no T1 threshold to set in scenes/$dynamics.ron" >&2; exit 1; }
    nice -n 10 "$epivm" run "$dir/scene.ron" --out "$dir" --quiet
  done
done
python3 - "$out" "${#dynamics_list[@]}" "${dynamics_list[@]}" "${seeds[@]}" <<'PY'
import json, statistics, sys
out, n = sys.argv[1], int(sys.argv[2])
dynamics_list, seeds = sys.argv[3:3 + n], sys.argv[3 + n:]
print(f"{'dynamics':28} {'seed':>4} {'wall s':>8} {'steps':>7} {'cells':>6} " + " ".join(f"{n:>6}" for n in "45678"))
table = {}
for dynamics in dynamics_list:
    for seed in seeds:
        s = json.load(open(f"{out}/{dynamics}/seed_{seed}/summary.json"))
        late = s["side_fractions_late"]
        row = [late[n] for n in "45678"]
        table.setdefault(dynamics, []).append((s["wall_seconds"], s["steps"], row))
        print(f"{dynamics:28} {seed:>4} {s['wall_seconds']:8.1f} {s['steps']:7d} {s['cells']:6d} " + " ".join(f"{f:6.3f}" for f in row))
print()
for dynamics, runs in table.items():
    cols = list(zip(*[r[2] for r in runs]))
    mean = [statistics.mean(c) for c in cols]
    sd = [statistics.stdev(c) if len(c) > 1 else 0.0 for c in cols]
    wall = statistics.median(r[0] for r in runs)
    steps = statistics.median(r[1] for r in runs)
    print(f"{dynamics:28} median wall {wall:7.1f} s, {steps:8.0f} steps  " + "  ".join(f"{n}: {m:.3f}±{d:.3f}" for n, m, d in zip("45678", mean, sd)))
names = list(table)
if len(names) == 2:
    a, b = (list(zip(*[r[2] for r in table[n]])) for n in names)
    for n, ca, cb in zip("45678", a, b):
        spread = max(statistics.stdev(ca) if len(ca) > 1 else 0, statistics.stdev(cb) if len(cb) > 1 else 0)
        diff = abs(statistics.mean(ca) - statistics.mean(cb))
        verdict = "within 1 sd" if diff <= spread else ("within 2 sd" if diff <= 2 * spread else "DIFFER (beyond 2 sd)")
        print(f"{n} sides: |difference of means| {diff:.3f}, larger seed-to-seed sd {spread:.3f}: {verdict}")
    wa = statistics.median(r[0] for r in table[names[0]])
    wb = statistics.median(r[0] for r in table[names[1]])
    sa = statistics.median(r[1] for r in table[names[0]])
    sb = statistics.median(r[1] for r in table[names[1]])
    print(f"cost (medians): overdamped {wa:.1f} s wall, {sa:.0f} steps; quasi-static {wb:.1f} s wall, {sb:.0f} steps; wall ratio {wb / wa:.2f}")
PY
