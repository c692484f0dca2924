#!/usr/bin/env python3
"""The (12, 0) shell relaxed by tyssue (issue 14, the peer comparison); run by bench_tyssue.sh.

Reads two frames epivm wrote with polygon faces (`faces: "polygon"`): the start (epivm's
generated shell) and epivm's relaxed state. Builds the same shell as a tyssue `Epithelium`
(each cell owns its faces; a lateral face shared by two cells is one face per cell, with
tension Γl/2 on each copy, so Σ tension·area is epivm's Σ_cells (Γa·Aa + Γb·Ab + ½ Σ Γl·Al)),
with `BulkGeometry`, whose faces are fans around the vertex mean exactly as epivm's. It then
  1. evaluates tyssue's energy and volumes on epivm's relaxed state (the two models agree on
     what they minimise: the energy must be E_ref and every volume 1),
  2. relaxes the start with `QSSolver` (scipy's L-BFGS-B) on SurfaceTension +
     CellVolumeElasticity (½ K (V − 1)², a penalty: tyssue has no exact volume constraint),
     for each K given, to tyssue's own stopping rule and to a tightened one,
and prints one JSON line per result for the shell script's table.
"""

import argparse
import base64
import json
import struct
import sys
import time
import xml.etree.ElementTree as ET

import numpy as np
import pandas as pd

DTYPES = {"Float64": "<f8", "Float32": "<f4", "Int64": "<i8", "Int32": "<i4",
          "UInt64": "<u8", "UInt8": "u1"}


def data_array(element):
    """A `format="binary"` DataArray: base64 of a UInt64 byte count and the bytes."""
    raw = base64.b64decode("".join(element.text.split()))
    (count,) = struct.unpack("<Q", raw[:8])
    values = np.frombuffer(raw[8:8 + count], dtype=DTYPES[element.get("type")]).copy()
    components = int(element.get("NumberOfComponents", "1"))
    return values.reshape(-1, components) if components > 1 else values


def read_frame(path):
    """Points, each cell's faces (lists of point ids) and the cell-data arrays of a .vtu."""
    piece = ET.parse(path).getroot().find("UnstructuredGrid/Piece")
    points = data_array(piece.find("Points/DataArray"))
    cells = {e.get("Name"): data_array(e) for e in piece.find("Cells")}
    cell_data = {e.get("Name"): data_array(e) for e in piece.find("CellData")}
    stream, ends = cells["faces"], cells["faceoffsets"]
    polyhedra, at = [], 0
    for end in ends:
        count, at, faces = int(stream[at]), at + 1, []
        for _ in range(count):
            n = int(stream[at])
            faces.append([int(i) for i in stream[at + 1:at + 1 + n]])
            at += 1 + n
        assert at == end, "faceoffsets disagree with the face stream"
        polyhedra.append(faces)
    return points, polyhedra, cell_data


def fan_normal(points, face):
    """Σ (r_i − p) × (r_{i+1} − p) around the vertex mean p (twice the fan's vector area)."""
    r = points[face] - points[face].mean(axis=0)
    return np.cross(r, np.roll(r, -1, axis=0)).sum(axis=0)


def epithelium(points, polyhedra, gamma, vol_elasticity):
    """A tyssue Epithelium of the shell, every face oriented outwards of its cell."""
    from tyssue import Epithelium, config

    shared = {}
    for faces in polyhedra:
        for face in faces:
            key = frozenset(face)
            shared[key] = shared.get(key, 0) + 1
    rows, tensions, flipped = [], [], 0
    face_id = 0
    for cell, faces in enumerate(polyhedra):
        centre = points[sorted({v for f in faces for v in f})].mean(axis=0)
        for face in faces:
            outward = np.dot(fan_normal(points, face), points[face].mean(axis=0) - centre)
            if outward < 0:
                face, flipped = face[::-1], flipped + 1
            for i, srce in enumerate(face):
                rows.append((srce, face[(i + 1) % len(face)], face_id, cell))
            # A face of two cells is a lateral face: each cell's copy carries Γl/2.
            tensions.append(gamma / 2 if shared[frozenset(face)] == 2 else gamma)
            face_id += 1
    datasets = {
        # A copy: tyssue moves the vertices in place, and every run starts from `points`.
        "vert": pd.DataFrame(points.copy(), columns=["x", "y", "z"]),
        "edge": pd.DataFrame(rows, columns=["srce", "trgt", "face", "cell"]),
        "face": pd.DataFrame({"surface_tension": tensions}),
        "cell": pd.DataFrame({"prefered_vol": np.ones(len(polyhedra)),
                              "vol_elasticity": np.full(len(polyhedra), vol_elasticity)}),
    }
    datasets["vert"]["is_active"] = 1
    eptm = Epithelium("shell_12_0", datasets, config.geometry.bulk_spec())
    return eptm, flipped


def state(eptm, model, e_ref):
    """Σ tension·area, its error against E_ref, the penalty and the volume errors."""
    surface = float((eptm.face_df.surface_tension * eptm.face_df.area).sum())
    vol_error = (eptm.cell_df.vol - 1.0).abs()
    return {
        "energy": surface,
        "rel_energy_error": abs(surface - e_ref) / e_ref,
        "total_energy_with_penalty": float(model.compute_energy(eptm)),
        "max_volume_error": float(vol_error.max()),
        "mean_volume_error": float(vol_error.mean()),
    }


def directional_derivative(eptm, geom, model, seed=1, eps=1e-6):
    """tyssue's gradient along a random direction d against the central difference of its
    energy, (E(x + εd) − E(x − εd)) / 2ε: tyssue's area and volume gradients leave out the
    motion of the face centres, so they are not the exact gradient of the energy it computes."""
    rng = np.random.default_rng(seed)
    pos = eptm.vert_df[eptm.coords].to_numpy().copy()
    d = rng.standard_normal(pos.shape)
    geom.update_all(eptm)
    grad = model.compute_gradient(eptm).loc[eptm.vert_df.index].to_numpy()
    analytic = float((grad * d).sum())

    def energy_at(x):
        eptm.vert_df[eptm.coords] = x
        geom.update_all(eptm)
        return model.compute_energy(eptm)

    central = (energy_at(pos + eps * d) - energy_at(pos - eps * d)) / (2 * eps)
    eptm.vert_df[eptm.coords] = pos
    geom.update_all(eptm)
    return analytic, float(central)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("start", help="epivm's first frame (.vtu, polygon faces)")
    parser.add_argument("relaxed", help="epivm's final frame (.vtu, polygon faces)")
    parser.add_argument("--e-ref", type=float, required=True)
    parser.add_argument("--gamma", type=float, default=1.0)
    parser.add_argument("--vol-elasticity", type=float, nargs="+", default=[1e2, 1e4])
    parser.add_argument("--gtol", type=float, default=1e-7,
                        help="the tightened rule's largest gradient component")
    parser.add_argument("--maxiter", type=int, default=300,
                        help="the tightened rule's iteration cap (one energy + gradient ≈ 1 s)")
    parser.add_argument("--tightened-k", type=float, nargs="*", default=None,
                        help="the K of the tightened runs (default: the largest K given)")
    args = parser.parse_args()

    import tyssue
    from importlib.metadata import version
    from tyssue import config
    from tyssue.dynamics import effectors, model_factory
    from tyssue.geometry.bulk_geometry import BulkGeometry, MonolayerGeometry
    from tyssue.solvers.quasistatic import QSSolver

    model = model_factory([effectors.SurfaceTension, effectors.CellVolumeElasticity])
    out = lambda **row: print(json.dumps(row), flush=True)

    # 1. The same energy on the same state: tyssue on epivm's relaxed shell.
    points, polyhedra, data = read_frame(args.relaxed)
    eptm, flipped = epithelium(points, polyhedra, args.gamma, args.vol_elasticity[0])
    BulkGeometry.update_all(eptm)
    row = state(eptm, model, args.e_ref)
    row["epivm_volume_array_max_error"] = float(np.abs(data["volume"] - 1.0).max())
    out(kind="epivm_relaxed_in_tyssue", tyssue=version("tyssue"), cells=len(polyhedra),
        vertices=len(points), half_edges=len(eptm.edge_df), faces_flipped=flipped, **row)
    # The convention tyssue's monolayer class uses instead: perimeter-weighted face centres.
    MonolayerGeometry.update_all(eptm)
    out(kind="epivm_relaxed_in_tyssue_monolayer_geometry", **state(eptm, model, args.e_ref))

    # 2. Relaxations from epivm's start, for each penalty stiffness K.
    points, polyhedra, _ = read_frame(args.start)
    eptm, _ = epithelium(points, polyhedra, args.gamma, args.vol_elasticity[0])
    analytic, central = directional_derivative(eptm, BulkGeometry, model)
    out(kind="gradient_check_at_start", vol_elasticity=args.vol_elasticity[0],
        gradient_along_d=analytic, central_difference=central,
        relative_difference=abs(analytic - central) / abs(central))
    defaults = config.solvers.quasistatic()
    tightened_k = args.tightened_k
    if tightened_k is None:
        tightened_k = [max(args.vol_elasticity)]
    tightened = {"method": "L-BFGS-B",
                 "options": {"gtol": args.gtol, "ftol": 1e-15, "maxiter": args.maxiter,
                             "maxfun": 2 * args.maxiter}}
    for k in args.vol_elasticity:
        rules = [("tyssue_default", dict(defaults))]
        if k in tightened_k:
            rules.append(("tightened", tightened))
        for rule, settings in rules:
            eptm, _ = epithelium(points, polyhedra, args.gamma, k)
            BulkGeometry.update_all(eptm)
            start = state(eptm, model, args.e_ref)
            solver = QSSolver()
            began, began_cpu = time.perf_counter(), time.process_time()
            res = solver.find_energy_min(eptm, BulkGeometry, model, **settings)
            wall, cpu = time.perf_counter() - began, time.process_time() - began_cpu
            BulkGeometry.update_all(eptm)
            grad = model.compute_gradient(eptm).values
            out(kind="tyssue_relaxation", vol_elasticity=k, rule=rule,
                options=settings.get("options", {}), wall_seconds=wall, cpu_seconds=cpu,
                iterations=int(res.get("nit", -1)), evaluations=int(res.get("nfev", -1)),
                message=str(res.get("message")), success=bool(res.get("success")),
                max_gradient_component=float(np.abs(grad).max()),
                max_vertex_gradient=float(np.linalg.norm(grad, axis=1).max()),
                start_energy=start["energy"], start_max_volume_error=start["max_volume_error"],
                **state(eptm, model, args.e_ref))
    return 0


if __name__ == "__main__":
    sys.exit(main())
