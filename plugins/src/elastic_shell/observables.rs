//! `triangulated_shell_observables`: how spherical a triangulated shell is, over its vertices.
//!
//! R_i is the distance of vertex i from the vertex centroid; asphericity α = ⟨(R − ⟨R⟩)²⟩/⟨R²⟩
//! (the definition of `shell_observables`, over vertices instead of cells); the FvK number
//! γ = Y⟨R⟩²/κ with Y = 2ε/√3 and κ = √3κ̃/2 (Lidmar et al.'s convention) at the cells' mean ε
//! and κ̃. Summary keys: `asphericity`, `mean_radius`, `fvk_number` (absent when κ̃ = 0),
//! `youngs_modulus`, `bending_rigidity`, and `defect_radius_excess` (signed: the five-fold
//! vertices' mean radius relative to ⟨R⟩, as in `shell_observables`). No cell data (one cell).

use epivm_core::prelude::*;

use super::{bending_rigidity, youngs_modulus, RIGIDITY, STIFFNESS};

/// The observables modifier (no parameters).
#[derive(Debug, Clone, Default)]
pub struct TriangulatedShellObservables;

/// Mean vertex radius ⟨R⟩ about the vertex centroid and the asphericity α.
pub fn vertex_asphericity(positions: &[Vector3<f64>]) -> (f64, f64) {
    let radii = vertex_radii(positions);
    let n = radii.len() as f64;
    let mean = radii.iter().sum::<f64>() / n;
    let mean_square = radii.iter().map(|r| r * r).sum::<f64>() / n;
    let variance = radii.iter().map(|r| (r - mean).powi(2)).sum::<f64>() / n;
    (mean, variance / mean_square)
}

/// Distance of every vertex from the vertex centroid.
pub fn vertex_radii(positions: &[Vector3<f64>]) -> Vec<f64> {
    let centre = positions.iter().sum::<Vector3<f64>>() / positions.len() as f64;
    positions.iter().map(|p| (p - centre).norm()).collect()
}

/// (⟨R⟩ of the vertices in other than six triangles − ⟨R⟩)/⟨R⟩: signed, positive when the
/// five-fold disclinations stick out (a faceted icosahedron); `None` without such vertices.
pub fn defect_radius_excess(index: &MeshIndex, positions: &[Vector3<f64>]) -> Option<f64> {
    let mut degree = vec![0usize; index.vertex_count()];
    for f in 0..index.face_count() {
        for &v in index.face_vertices(f) {
            degree[v as usize] += 1;
        }
    }
    let radii = vertex_radii(positions);
    let mean = radii.iter().sum::<f64>() / radii.len() as f64;
    let defects: Vec<f64> = (0..radii.len())
        .filter(|&v| degree[v] != 6)
        .map(|v| radii[v])
        .collect();
    if defects.is_empty() {
        return None;
    }
    Some((defects.iter().sum::<f64>() / defects.len() as f64 - mean) / mean)
}

impl Modifier for TriangulatedShellObservables {
    /// Only on surface meshes: it reads the elastic shell's stiffness and rigidity.
    fn requires(&self) -> &'static [MeshShape] {
        MeshShape::SURFACE
    }

    fn at_end(&mut self, context: &StepContext, summary: &mut Summary) {
        let (mean_radius, asphericity) = vertex_asphericity(context.positions);
        let mean = |name| {
            let column = context
                .population
                .property_column(name, context.index, f64::NAN);
            column.iter().sum::<f64>() / column.len() as f64
        };
        let young = youngs_modulus(mean(STIFFNESS));
        let kappa = bending_rigidity(mean(RIGIDITY));
        let o = &mut summary.observables;
        o.insert("asphericity".into(), asphericity.into());
        o.insert("mean_radius".into(), mean_radius.into());
        o.insert("youngs_modulus".into(), young.into());
        o.insert("bending_rigidity".into(), kappa.into());
        if let Some(excess) = defect_radius_excess(context.index, context.positions) {
            o.insert("defect_radius_excess".into(), excess.into());
        }
        if kappa > 0.0 {
            let fvk = young * mean_radius * mean_radius / kappa;
            o.insert("fvk_number".into(), fvk.into());
        }
    }
}

impl FromParams for TriangulatedShellObservables {
    type Params = NoParams;
    fn from_params(_: NoParams, _: &Params) -> Result<Self, ConfigError> {
        Ok(TriangulatedShellObservables)
    }
}

epivm_core::register!(Modifier, TriangulatedShellObservables, "triangulated_shell_observables", "asphericity over vertices, mean radius, Y = 2 stiffness/sqrt 3, kappa = sqrt 3 rigidity/2 and FvK number of a triangulated shell (summary)");

#[cfg(test)]
mod tests {
    use super::super::generator::TriangulatedShell;
    use super::*;

    fn positions(h: u32, k: u32) -> Vec<Vector3<f64>> {
        let population = TriangulatedShell::new(h, k, 1.0, 1.0, 0.0)
            .generate(0)
            .unwrap();
        let index = MeshIndex::build(&population.mesh);
        index.gather_positions(&population.mesh)
    }

    #[test]
    fn regular_shell_is_round_and_an_ellipsoid_has_the_analytic_asphericity() {
        let x = positions(4, 1);
        let (radius, alpha) = vertex_asphericity(&x);
        // Every generated vertex lies on one sphere (rounding only); the centroid is the
        // centre by icosahedral symmetry.
        assert!(alpha < 1e-24, "{alpha}");
        assert!((radius - x[0].norm()).abs() < 1e-12 * radius);
        // Scale z by 1.3: R_i = R √(1 + 0.69 ẑ_i²) exactly (the centroid stays at 0 by
        // symmetry); α from those radii, computed independently of the vertex positions.
        let y: Vec<Vector3<f64>> = x
            .iter()
            .map(|p| Vector3::new(p.x, p.y, 1.3 * p.z))
            .collect();
        let r: Vec<f64> = x
            .iter()
            .map(|p| radius * (1.0 + 0.69 * (p.z / p.norm()).powi(2)).sqrt())
            .collect();
        let n = r.len() as f64;
        let m = r.iter().sum::<f64>() / n;
        let expected =
            r.iter().map(|v| (v - m).powi(2)).sum::<f64>() / r.iter().map(|v| v * v).sum::<f64>();
        let (_, stretched) = vertex_asphericity(&y);
        assert!(
            (stretched - expected).abs() < 1e-12 * expected,
            "{stretched} {expected}"
        );
        assert!(stretched > 1e-3);
    }

    #[test]
    fn defect_excess_is_zero_on_the_sphere_and_signed_when_the_pentagons_move() {
        let population = TriangulatedShell::new(3, 0, 1.0, 1.0, 0.0)
            .generate(0)
            .unwrap();
        let index = MeshIndex::build(&population.mesh);
        let x = index.gather_positions(&population.mesh);
        assert!(defect_radius_excess(&index, &x).unwrap().abs() < 1e-14);
        // The 12 icosahedron vertices come first (caspar_klug lattice order): push them out by
        // 10 % of R. With R = ⟨R⟩ of the others, ⟨R⟩ = R(1 + 0.1·12/N) and the excess is
        // 1.1/(1 + 1.2/N) − 1, with the centroid unmoved by symmetry.
        let n = x.len() as f64;
        let y: Vec<Vector3<f64>> = x
            .iter()
            .enumerate()
            .map(|(i, p)| if i < 12 { p * 1.1 } else { *p })
            .collect();
        let expected = 1.1 / (1.0 + 1.2 / n) - 1.0;
        let excess = defect_radius_excess(&index, &y).unwrap();
        assert!((excess - expected).abs() < 1e-12, "{excess} {expected}");
        let z: Vec<Vector3<f64>> = x
            .iter()
            .enumerate()
            .map(|(i, p)| if i < 12 { p * 0.9 } else { *p })
            .collect();
        assert!(defect_radius_excess(&index, &z).unwrap() < 0.0);
    }
}
