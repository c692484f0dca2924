#!/usr/bin/env bash
# The self-contact detector's cost on the (12, 0) shell (issue 17): 300 overdamped Euler steps
# without `self_contact`, with it checking every step, and at its default cadence (every 10),
# interleaved, REPEATS times each; prints each wall time and the medians.
# Usage: scripts/bench_self_contact.sh [EPIVM] [REPEATS]   (EPIVM default: target/release/epivm)
set -euo pipefail
epivm="${1:-target/release/epivm}"
repeats="${2:-3}"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
declare -A modifiers=(
    [off]='(name: "shell_observables")'
    [every1]='(name: "shell_observables"), (name: "self_contact", params: (every: 1))'
    [every10]='(name: "shell_observables"), (name: "self_contact", params: (every: 10))'
)
for v in off every1 every10; do
    cat >"$work/$v.ron" <<SCENE
Scene(
    name: "self_contact_cost_$v",
    seed: 1,
    output: "$work/out_$v",
    generator: (name: "caspar_klug", params: (h: 12, k: 0, gamma_apical: 1.0, gamma_basal: 1.0)),
    forces: [(name: "surface_tension")],
    constraints: [(name: "volume_constraint")],
    modifiers: [${modifiers[$v]}],
    solver: (name: "overdamped_euler", params: (dt: 0.1), stop: (max_force: 1e-12, max_steps: 300)),
    writers: [],
)
SCENE
done
for r in $(seq "$repeats"); do
    for v in off every1 every10; do
        "$epivm" run "$work/$v.ron" --quiet --force >/dev/null
        python3 -c "import json,sys; s=json.load(open(sys.argv[1])); print(sys.argv[2], s['wall_seconds'], s.get('self_contact_checks', 0))" \
            "$work/out_$v/summary.json" "$v" >>"$work/times.txt"
    done
done
python3 - "$work/times.txt" <<'PY'
import statistics, sys
rows = [l.split() for l in open(sys.argv[1])]
median = {v: statistics.median(float(r[1]) for r in rows if r[0] == v) for v in ("off", "every1", "every10")}
checks = {r[0]: int(r[2]) for r in rows}
for r in rows:
    print(f"{r[0]:8} {float(r[1]):8.3f} s  checks {r[2]}")
per_check = (median["every1"] - median["off"]) / checks["every1"]
per_step = median["off"] / 300
print(f"medians: off {median['off']:.3f} s, every 1 {median['every1']:.3f} s, every 10 {median['every10']:.3f} s")
print(f"one check: {per_check * 1e3:.1f} ms = {per_check / per_step:.1f} Euler steps of {per_step * 1e3:.1f} ms; "
      f"every 10 costs {median['every10'] / median['off']:.2f}x the run without it")
PY
