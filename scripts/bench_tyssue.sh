#!/usr/bin/env bash
# The peer comparison of issue 14: the (12, 0) Caspar–Klug shell at Γ = 1 relaxed by epivm
# (L-BFGS to a largest projected force of 1e-7, exact volumes) and by tyssue (PyPI `tyssue`,
# QSSolver = scipy's L-BFGS-B on SurfaceTension + a CellVolumeElasticity penalty), from the
# same generated shell; prints both wall times and both energies against E_ref, and tyssue's
# volume error. tyssue is installed by this script into a virtual environment under OUT.
#
# Usage: scripts/bench_tyssue.sh [EPIVM] [OUT]
#   EPIVM  the epivm binary (default target/release/epivm, built if missing)
#   OUT    work folder (default output/bench_tyssue; the venv is OUT/.venv)
# Environment: TYSSUE_K="1e2 1e4" penalty stiffnesses K, TYSSUE_SPEC (pip requirement, default:
# the newest `tyssue`, then `tyssue==0.8.0`, the newest release with a pure-Python wheel).
set -euo pipefail
cd "$(dirname "$0")/.."
epivm="${1:-target/release/epivm}"
out="${2:-output/bench_tyssue}"
# E_ref of docs/bench/README.md: L-BFGS to 1e-10, (12, 0) at Γ = 1.
e_ref=5211.742572263260
mkdir -p "$out"
if [ ! -x "$epivm" ]; then cargo build --release; fi

venv="$out/.venv"
pip() { "$venv/bin/python" -m pip --disable-pip-version-check --quiet "$@"; }
# What the benchmark imports; "collision solver could not be imported" is expected (CGAL-only).
imports="import tyssue.dynamics, tyssue.solvers.quasistatic, tyssue.geometry.bulk_geometry"
if [ ! -x "$venv/bin/python" ] || ! "$venv/bin/python" -c "$imports" 2>/dev/null; then
    python3 -m venv "$venv"
    if [ -n "${TYSSUE_SPEC:-}" ]; then
        pip install "$TYSSUE_SPEC"
    # The newest release (1.1.0) is a source distribution (scikit-build-core, pybind11; its C++
    # parts need CGAL and are skipped without it); 0.8.0 is the newest pure-Python wheel.
    elif ! pip install tyssue 2>"$out/pip_newest.log"; then
        echo "note: the newest tyssue did not install (see $out/pip_newest.log); trying 0.8.0" >&2
        pip install "tyssue==0.8.0"
    fi
    # tyssue declares no dependencies: these are the ones its modules import (its repository's
    # requirements.txt lists more, for notebooks and I/O). pandas < 3: tyssue 1.1.0 predates it.
    pip install numpy scipy "pandas<3" scikit-image quantities matplotlib
fi
"$venv/bin/python" -c "from importlib.metadata import version; print('tyssue', version('tyssue'))"

cat >"$out/shell_12_0.ron" <<SCENE
Scene(
    name: "bench_tyssue_shell_12_0",
    seed: 1,
    output: "$out/epivm",
    generator: (name: "caspar_klug", params: (h: 12, k: 0, gamma_apical: 1.0, gamma_basal: 1.0)),
    forces: [(name: "surface_tension")],
    constraints: [(name: "volume_constraint")],
    solver: (name: "lbfgs", stop: (max_force: 1e-7, max_steps: 100000)),
    // The first and the final state, each face as the mesh's polygon (tyssue fans them itself).
    writers: [(name: "vtk", every: 0, params: (faces: "polygon"))],
)
SCENE
# One thread, as tyssue's pandas code runs; wall, user and system seconds of the whole process.
TIMEFORMAT='%R %U %S'
{ time "$epivm" --threads 1 run "$out/shell_12_0.ron" --quiet --force >/dev/null; } 2>"$out/epivm_time.txt"
frames=("$out"/epivm/tissue_*.vtu)
python3 - "$out/epivm/summary.json" "$e_ref" "$(tail -1 "$out/epivm_time.txt")" >"$out/epivm.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
e_ref = float(sys.argv[2])
_, user, system = map(float, sys.argv[3].split())
print(json.dumps({"wall_seconds": s["wall_seconds"], "cpu_seconds": user + system, "steps": s["steps"],
                  "energy": s["energy"], "rel_energy_error": abs(s["energy"] - e_ref) / e_ref,
                  "max_force": s.get("max_force"), "converged": s.get("converged")}))
PY
# shellcheck disable=SC2086
"$venv/bin/python" scripts/bench_tyssue.py "${frames[0]}" "${frames[-1]}" --e-ref "$e_ref" \
    --vol-elasticity ${TYSSUE_K:-1e2 1e4} | tee "$out/tyssue.jsonl"
python3 - "$out/epivm.json" "$out/tyssue.jsonl" <<'PY'
import json, sys
epivm = json.load(open(sys.argv[1]))
rows = [json.loads(l) for l in open(sys.argv[2])]
print()
print(f"{'run':44} {'wall [s]':>9} {'CPU [s]':>8} {'iters':>6} {'E = sum tension*area':>20} "
      f"{'|E-E_ref|/E_ref':>15} {'max |V-1|':>9}")
print(f"{'epivm lbfgs, max force 1e-7, exact volumes':44} {epivm['wall_seconds']:9.2f} "
      f"{epivm['cpu_seconds']:8.2f} {epivm['steps']:6d} {epivm['energy']:20.12f} "
      f"{epivm['rel_energy_error']:15.1e} {'< 1e-12':>9}")
for r in rows:
    if r["kind"] == "tyssue_relaxation":
        name = f"tyssue QSSolver K={r['vol_elasticity']:g}, {r['rule']}"
        print(f"{name:44} {r['wall_seconds']:9.2f} {r['cpu_seconds']:8.2f} {r['iterations']:6d} "
              f"{r['energy']:20.12f} {r['rel_energy_error']:15.1e} {r['max_volume_error']:9.1e}"
              f"   {r['message']}; max |gradient component| {r['max_gradient_component']:.1e}")
    elif r["kind"] == "gradient_check_at_start":
        print(f"tyssue's gradient along a random direction: {r['gradient_along_d']:.6e}, central "
              f"difference of its energy: {r['central_difference']:.6e} (rel. {r['relative_difference']:.1e})")
    else:
        print(f"{r['kind']}: E = {r['energy']:.12f} (rel. {r['rel_energy_error']:.1e}), "
              f"max |V-1| = {r['max_volume_error']:.1e}")
PY
