//! `midplane_sphere`: every lateral-edge centre on a sphere of curvature c (spherical bending of
//! the plate, paper main text "Stretching and bending"); see [`crate::midplane_surface`] for the
//! surface, its sign convention and the rows.

use crate::midplane_surface::{MidplaneSurface, Sphere};

epivm_core::register!(BoundaryCondition::Constraint, MidplaneSurface<Sphere>, "midplane_sphere", "every lateral-edge centre held on a sphere of curvature c through the plate's mid-plane centre (exact)");

#[cfg(test)]
mod tests {
    use crate::midplane_surface::{MidplaneSurface, Sphere};
    use crate::tests::support::{check_rows, constraint, plate, relax, surface_tension, volumes};
    use epivm_core::prelude::*;

    type V3 = Vector3<f64>;

    fn worst_distance(surface: &MidplaneSurface<Sphere>, x: &[V3]) -> f64 {
        let r = 1.0 / surface.curvature;
        let centre = surface.origin() + V3::z() * r;
        surface
            .edges()
            .iter()
            .map(|e| ((e.centre(x) - centre).norm() - r.abs()).abs())
            .fold(0.0, f64::max)
    }

    #[test]
    fn rows_have_exact_gradients() {
        for c in [0.2, -0.1, 0.0] {
            let (population, index, x) = plate(3, 4, 0.1, 4);
            let mut surface = MidplaneSurface::<Sphere>::new(c, 1e-12);
            surface.setup(&population, &index, &x).unwrap();
            assert_eq!(check_rows(&surface, &index, &x), index.vertex_count() / 2);
        }
    }

    #[test]
    fn relaxes_onto_the_sphere_at_constant_volume() {
        let c = 0.1;
        let (population, index, x) = plate(4, 4, 0.05, 6);
        let mut surface = MidplaneSurface::<Sphere>::new(c, 1e-12);
        surface.setup(&population, &index, &x).unwrap();
        let relaxed = relax(
            &population,
            vec![surface_tension()],
            vec![
                constraint("midplane_sphere", "(curvature: 0.1)"),
                constraint("orthogonal_boundary", "()"),
            ],
            400,
        );
        volumes(&relaxed.system, &relaxed.x);
        assert!(worst_distance(&surface, &relaxed.x) < 1e-10);
        relaxed.assert_relaxed();
    }
}
