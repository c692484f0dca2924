#!/usr/bin/env bash
# Issue 12, criterion 5: the two dynamics on the proliferating plate, 5 seeds each.
#
#   [MAX_CELLS=N] [RATE=R] [T1_THRESHOLD=L] [INCREMENT=I] [DYNAMICS="growing_plate ..."] [EPIVM=bin]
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
# the last quarter of the samples, taken once per unit of the processes' clock; then the same
# for the interior cells, `interior_side_fractions_late`), and per dynamics the mean and
# seed-to-seed standard deviation of the fractions of 4- to 8-sided apical faces and the
# median costs. A run already
# done in OUT_DIR is kept. Not a CI test: each run takes minutes.
set -euo pipefail
cd "$(dirname "$0")/.."
max_cells=${MAX_CELLS:-300}
# A slower growth rate gives the overdamped dynamics more relaxation time per division: its
# side distribution should approach the quasi-static one as RATE -> 0.
rate=${RATE:-0.05}
threshold=${T1_THRESHOLD:-0.05}
# INCREMENT: the quasi-static stage's clock increment (unset: the scene's); the overdamped run's
# processes see every time step (0.05).
increment=${INCREMENT:-}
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
      -e "${increment:+s/dynamics: QuasiStatic(increment: [0-9.]*)/dynamics: QuasiStatic(increment: $increment)/}" \
      "scenes/$dynamics.ron" > "$dir/scene.ron"
    grep -q "rate: $rate," "$dir/scene.ron" || { echo "no growth rate to set in scenes/$dynamics.ron" >&2; exit 1; }
    grep -q "threshold: $threshold," "$dir/scene.ron" || { echo "no T1 threshold to set in scenes/$dynamics.ron" >&2; exit 1; }
    if [ -n "$increment" ] && grep -q QuasiStatic "$dir/scene.ron"; then
      grep -q "QuasiStatic(increment: $increment)" "$dir/scene.ron" || { echo "no increment to set in scenes/$dynamics.ron" >&2; exit 1; }
    fi
    # A run that stops with a diagnosis still writes its summary; the report below leaves it out
    # of the statistics and says why.
    nice -n 10 "$epivm" run "$dir/scene.ron" --out "$dir" --quiet || echo "$dir stopped with an error"
  done
done
python3 - "$out" "${#dynamics_list[@]}" "${dynamics_list[@]}" "${seeds[@]}" <<'PY'
import json, statistics, sys
out, n = sys.argv[1], int(sys.argv[2])
dynamics_list, seeds = sys.argv[3:3 + n], sys.argv[3 + n:]
runs = {d: [json.load(open(f"{out}/{d}/seed_{s}/summary.json")) for s in seeds] for d in dynamics_list}
def sd(c):
    return statistics.stdev(c) if len(c) > 1 else 0.0
# All cells, then the interior cells only (no free edge: a boundary cell's side count includes
# its free edges, which the boundary rearrangements set).
for key, title in [("side_fractions_late", "all cells"), ("interior_side_fractions_late", "interior cells")]:
    print(f"== late side fractions, {title} ({key})")
    print(f"{'dynamics':28} {'seed':>4} {'wall s':>8} {'steps':>7} {'cells':>6} " + " ".join(f"{n:>6}" for n in "45678"))
    table = {}
    for dynamics in dynamics_list:
        for seed, s in zip(seeds, runs[dynamics]):
            if key not in s:
                print(f"{dynamics} seed {seed}: no {key} (a run of an older epivm)"); continue
            if s.get("diagnosis"):
                print(f"{dynamics} seed {seed}: left out, stopped at {s['cells']} cells: {s['diagnosis']}"); continue
            row = [s[key][n] for n in "45678"]
            table.setdefault(dynamics, []).append((s["wall_seconds"], s["steps"], row))
            print(f"{dynamics:28} {seed:>4} {s['wall_seconds']:8.1f} {s['steps']:7d} {s['cells']:6d} " + " ".join(f"{f:6.3f}" for f in row))
    for dynamics, rows in table.items():
        cols = list(zip(*[r[2] for r in rows]))
        print(f"{dynamics:28} " + "  ".join(f"{n}: {statistics.mean(c):.3f}±{sd(c):.3f}" for n, c in zip("45678", cols)))
    names = list(table)
    if len(names) == 2:
        a, b = (list(zip(*[r[2] for r in table[n]])) for n in names)
        for n, ca, cb in zip("45678", a, b):
            spread = max(sd(ca), sd(cb))
            diff = abs(statistics.mean(ca) - statistics.mean(cb))
            verdict = "within 1 sd" if diff <= spread else ("within 2 sd" if diff <= 2 * spread else "DIFFER (beyond 2 sd)")
            print(f"{n} sides: |difference of means| {diff:.3f}, larger seed-to-seed sd {spread:.3f}: {verdict}")
    print()
if len(dynamics_list) == 2:
    (da, ra), (db, rb) = runs.items()
    med = lambda rs, k: statistics.median(r[k] for r in rs)
    wa, wb = med(ra, "wall_seconds"), med(rb, "wall_seconds")
    print(f"cost (medians): {da} {wa:.1f} s wall, {med(ra, 'steps'):.0f} steps; {db} {wb:.1f} s wall, {med(rb, 'steps'):.0f} steps; wall ratio {wb / wa:.2f}")
PY
