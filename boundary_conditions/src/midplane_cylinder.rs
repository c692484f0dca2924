//! `midplane_cylinder`: every lateral-edge centre on a cylinder of curvature c with its axis
//! along y (cylindrical bending of the plate, paper main text "Stretching and bending"); see
//! [`crate::midplane_surface`] for the surface, its sign convention and the rows.

use crate::midplane_surface::{Cylinder, MidplaneSurface};

epivm_core::register!(BoundaryCondition::Constraint, MidplaneSurface<Cylinder>, "midplane_cylinder", "every lateral-edge centre held on a cylinder (axis along y) of curvature c through the plate's mid-plane centre (exact)");

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tests::support::{check_rows, constraint, plate, relax, surface_tension, volumes};
    use epivm_core::prelude::*;

    type V3 = Vector3<f64>;

    /// Distance of each lateral-edge centre from the cylinder, from its exact geometry.
    fn worst_distance(surface: &MidplaneSurface<Cylinder>, x: &[V3]) -> f64 {
        let r = 1.0 / surface.curvature;
        let axis = surface.origin() + V3::z() * r;
        surface
            .edges()
            .iter()
            .map(|e| {
                let d = e.centre(x) - axis;
                (d.x.hypot(d.z) - r.abs()).abs()
            })
            .fold(0.0, f64::max)
    }

    fn cylinder(
        c: f64,
        nx: i64,
        ny: i64,
        noise: f64,
    ) -> (Population, MeshIndex, Vec<V3>, MidplaneSurface<Cylinder>) {
        let (population, index, x) = plate(nx, ny, noise, 2);
        let mut surface = MidplaneSurface::<Cylinder>::new(c, 1e-12);
        surface.setup(&population, &index, &x).unwrap();
        (population, index, x, surface)
    }

    #[test]
    fn rows_have_exact_gradients_for_both_signs_and_flat() {
        for c in [0.1, -0.3, 0.0] {
            let (_, index, x, surface) = cylinder(c, 3, 3, 0.1);
            let mut bent = x.clone();
            for p in &mut bent {
                p.z += 0.5 * c * p.x * p.x; // near the surface, off it by O(c³)
            }
            assert_eq!(
                check_rows(&surface, &index, &bent),
                index.vertex_count() / 2
            );
        }
    }

    #[test]
    fn relaxes_onto_the_cylinder_at_constant_volume() {
        for c in [0.1, -0.05] {
            let (population, _, _, surface) = cylinder(c, 4, 4, 0.05);
            let params = format!("(curvature: {c})");
            let relaxed = relax(
                &population,
                vec![surface_tension()],
                vec![
                    constraint("midplane_cylinder", &params),
                    constraint("orthogonal_boundary", "()"),
                ],
                400,
            );
            volumes(&relaxed.system, &relaxed.x);
            assert!(worst_distance(&surface, &relaxed.x) < 1e-10);
            // Bent towards +z for c > 0: the centres farthest along x rise above the origin.
            let o = surface.origin();
            let end = surface
                .edges()
                .iter()
                .map(|e| e.centre(&relaxed.x))
                .max_by(|a, b| (a.x - o.x).abs().total_cmp(&(b.x - o.x).abs()))
                .unwrap();
            assert_eq!(end.z > o.z + 0.01, c > 0.0, "end at {end}, origin {o}");
            assert_eq!(end.z < o.z - 0.01, c < 0.0, "end at {end}, origin {o}");
            relaxed.assert_relaxed();
        }
    }
}
