//! Topological defects of a generated plate: T1 transitions applied to chosen-at-random interior
//! edges (`hex_plate`'s `defects` parameter).
//!
//! Each defect is the quartet a T1 leaves in the hexagonal lattice: the two cells that lose
//! contact become pentagons, the two that gain it heptagons (5-7-5-7). The lattice of regular
//! hexagons is the ground state of the surface tensions (equal volumes, the honeycomb), so a
//! plate with defects relaxes towards it only if its edges may rearrange: with
//! `t1_transitions` the new edge of each quartet shrinks and is swapped back, without it the
//! edge shrinks to a four-fold vertex and stays. Edges are drawn from a generator seeded by the
//! scene seed (SplitMix64, never hash order); the quartets are kept apart (no cell of one
//! quartet touches a cell of another), so each relaxes on its own.

use std::collections::BTreeSet;

use epivm_core::mesh::{t1_transition, T1Lengths};
use epivm_core::prelude::*;
use epivm_core::rng::SplitMix64;

/// Applies `count` T1 transitions on interior edges drawn with `seed`, each new edge `length`
/// long on both sheets. Fails, naming the parameter, when fewer isolated quartets fit.
pub fn apply_defects(
    population: &mut Population,
    count: usize,
    length: f64,
    seed: u64,
) -> Result<(), String> {
    if count == 0 {
        return Ok(());
    }
    let mesh = &mut population.mesh;
    // Interior apical edges (a lateral face shared by two cells), in handle order.
    let mut edges: Vec<(VertexHandle, VertexHandle)> = mesh
        .faces()
        .filter(|(f, face)| face.kind == FaceKind::Lateral && mesh.face_cells(*f).len() == 2)
        .filter_map(|(_, face)| {
            let mut apical = face
                .vertices
                .iter()
                .copied()
                .filter(|&v| mesh.vertex(v).is_some_and(|x| x.side == Side::Apical));
            let (a, b) = (apical.next()?, apical.next()?);
            Some((a.min(b), a.max(b)))
        })
        .collect();
    edges.sort_unstable();
    // Fisher–Yates with the scene's seed (offset so it differs from the vertex noise's stream).
    let mut rng = SplitMix64::new(seed ^ 0x7431_6465_6665_6374);
    for i in (1..edges.len()).rev() {
        let j = (rng.next_u64() % (i as u64 + 1)) as usize;
        edges.swap(i, j);
    }
    let mut taken: BTreeSet<CellHandle> = BTreeSet::new();
    let mut applied = 0;
    for (p, q) in edges {
        if applied == count {
            break;
        }
        let quartet: BTreeSet<CellHandle> =
            [p, q].iter().flat_map(|&v| mesh.vertex_cells(v)).collect();
        let near = |c: &CellHandle| {
            taken.contains(c)
                || (mesh.cell(*c).expect("live cell").faces.iter())
                    .any(|o| mesh.face_cells(o.face).iter().any(|n| taken.contains(n)))
        };
        if quartet.iter().any(near) {
            continue;
        }
        if t1_transition(mesh, p, q, T1Lengths::both(length)).is_ok() {
            taken.extend(quartet);
            applied += 1;
        }
    }
    if applied < count {
        return Err(format!(
            "only {applied} isolated defects fit this plate, {count} asked for"
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use crate::generators::hex_plate::HexPlate;
    use epivm_core::mesh::{cell_sides, validate};
    use epivm_core::prelude::*;

    /// Each defect turns two hexagons into pentagons and two into heptagons and leaves every
    /// other cell as it was; the mesh stays valid; asking for more than fit is an error naming
    /// the parameter.
    #[test]
    fn defects_are_isolated_5_7_5_7_quartets() {
        let sides = |defects: usize| {
            let population = HexPlate {
                defects,
                ..HexPlate::new(8, 8, 1.0)
            }
            .generate(5)
            .unwrap();
            let index = MeshIndex::build(&population.mesh);
            validate(&index, &index.gather_positions(&population.mesh)).unwrap();
            cell_sides(&index)
        };
        let (lattice, defected) = (sides(0), sides(3));
        let changed: Vec<(usize, usize)> = lattice
            .iter()
            .zip(&defected)
            .filter(|(a, b)| a != b)
            .map(|(&a, &b)| (a, b))
            .collect();
        assert_eq!(changed.len(), 4 * 3, "{changed:?}");
        assert_eq!(changed.iter().filter(|&&(a, b)| b == a - 1).count(), 6);
        assert_eq!(changed.iter().filter(|&&(a, b)| b == a + 1).count(), 6);
        assert!(
            changed.iter().all(|&(a, _)| a == 6),
            "interior hexagons only"
        );

        let error = epivm_core::registry::build::<dyn Generator>(
            "hex_plate",
            &Params::new(
                ron::from_str("(nx: 3, ny: 3, defects: 5)").unwrap(),
                "generator.params",
            ),
            "generator.name",
        )
        .unwrap()
        .generate(1)
        .unwrap_err();
        assert!(error.to_string().contains("defects"), "{error}");
    }
}
