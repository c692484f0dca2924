//! The mid-plane surface shared by `midplane_cylinder` and `midplane_sphere`: every lateral-edge
//! centre is held on a cylinder (axis along y) or a sphere of curvature c = 1/R (paper,
//! supplement IV: "all lateral edge centers are constrained to the surface of the corresponding
//! deflection function").
//!
//! The surface touches the initial mid-plane at its centre P₀ = (x̄, ȳ, z̄) (the plate's origin at
//! height h/2, see [`crate::plate_edges::plate_centre`]) and follows the paper's deflection
//! f = R − √(R² − r²): for c > 0 the plate bends towards +z (the apical side, which becomes the
//! concave side), the centre of curvature is P₀ + R ẑ; c < 0 bends towards −z; c = 0 is the flat
//! mid-plane. With q = p − P₀ (for the cylinder without its y component) each row is
//!
//!   g(p) = q_z − (c/2)|q|²  = −(c/2)(|p − centre|² − R²),
//!
//! zero exactly on the surface, smooth in c through 0 (no R = ∞), and |∇g| = 1 on the surface,
//! so residuals are distances to first order. ∇_p g = ẑ − c q, half on each vertex of the edge.
//!
//! Before the first step the flat plate is wrapped onto the surface ([`MidplaneSurface::wrap`](crate::midplane_surface::MidplaneSurface::wrap),
//! via `Constraint::initial_positions`), and core's Newton restoration then only removes the
//! noise. Plain Newton steps from the flat plate also converge, but for |c|·(half-width) ≳ 0.8
//! (e.g. the paper's (31, 35) plate at c = 1/20 on the sphere) they fold rim cells, because they
//! lift lateral edges vertically instead of tilting them along the normals. Set-up refuses a
//! bend beyond |c|·(half-diagonal) = 2.5 rad or |c|·h/2 = 0.5.

use std::marker::PhantomData;

use epivm_core::prelude::*;
use schemars::JsonSchema;
use serde::Deserialize;

use crate::plate_edges::{lateral_edges, plate_centre, LateralEdge, PlateEdges};

type V3 = Vector3<f64>;

/// Largest bending angle |c|·(in-plane distance from the origin) accepted (≈ 143°).
const MAX_ANGLE: f64 = 2.5;

/// The two surfaces.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Shape {
    Cylinder,
    Sphere,
}

/// A shape as a type, so that each registered surface is a plugin type of its own.
pub trait SurfaceShape: Send + Sync + 'static {
    /// The shape.
    const SHAPE: Shape;
}

/// The cylinder of `midplane_cylinder` (axis along y).
#[derive(Debug)]
pub struct Cylinder;

impl SurfaceShape for Cylinder {
    const SHAPE: Shape = Shape::Cylinder;
}

/// The sphere of `midplane_sphere`.
#[derive(Debug)]
pub struct Sphere;

impl SurfaceShape for Sphere {
    const SHAPE: Shape = Shape::Sphere;
}

/// Holds every lateral-edge centre on a cylinder or sphere `S` of curvature `curvature`.
#[derive(Debug)]
pub struct MidplaneSurface<S> {
    /// c = 1/R.
    pub curvature: f64,
    /// Largest residual accepted after a correction.
    pub tolerance: f64,
    origin: V3,
    edges: Vec<LateralEdge>,
    shape: PhantomData<S>,
}

/// The parameters of `midplane_cylinder` and `midplane_sphere`.
#[derive(Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SurfaceParams {
    /// c = 1/R of the mid-plane; > 0 bends towards +z (apical side concave), 0 is flat.
    #[schemars(example = 0.05)]
    pub curvature: f64,
    /// Largest distance from the surface accepted after correction.
    #[serde(default = "default_tolerance")]
    pub tolerance: f64,
}

fn default_tolerance() -> f64 {
    1e-12
}

impl<S: SurfaceShape> FromParams for MidplaneSurface<S> {
    type Params = SurfaceParams;
    fn from_params(p: SurfaceParams, at: &Params) -> Result<Self, ConfigError> {
        at.require_positive("tolerance", p.tolerance)?;
        if !p.curvature.is_finite() {
            return Err(at.error("curvature", format!("must be finite, got {}", p.curvature)));
        }
        Ok(Self::new(p.curvature, p.tolerance))
    }
}

impl<S: SurfaceShape> MidplaneSurface<S> {
    /// A surface of curvature `curvature`, set up later from the plate.
    pub fn new(curvature: f64, tolerance: f64) -> Self {
        Self {
            curvature,
            tolerance,
            origin: V3::zeros(),
            edges: Vec::new(),
            shape: PhantomData,
        }
    }

    /// The surface point P₀ touching the initial mid-plane.
    pub fn origin(&self) -> V3 {
        self.origin
    }

    /// The constrained lateral edges (every one of the mesh).
    pub fn edges(&self) -> &[LateralEdge] {
        &self.edges
    }

    /// q = p − P₀, without the axial (y) component for the cylinder.
    fn offset(&self, p: V3) -> V3 {
        let mut q = p - self.origin;
        if S::SHAPE == Shape::Cylinder {
            q.y = 0.0;
        }
        q
    }

    /// The image of a point of the flat plate on the bent one. A point at in-plane distance ρ
    /// from the origin (cylinder: ρ = |q_x|) and height ζ = q_z above the mid-plane goes to arc
    /// length ρ along the surface (angle θ = cρ) at distance ζ along its normal:
    /// ρ' = sin θ/c − ζ sin θ, z' = (1 − cos θ)/c + ζ cos θ. Mid-plane points land on the surface,
    /// lateral edges on its normals; the cylinder wrap is an isometry of the mid-plane, the sphere
    /// wrap (azimuthal equidistant) keeps radial lengths.
    pub fn wrap(&self, p: V3) -> V3 {
        let c = self.curvature;
        let q = self.offset(p);
        let rho = q.xy().norm();
        if c == 0.0 || rho == 0.0 {
            return p;
        }
        let (theta, zeta) = (c * rho, q.z);
        let radial = theta.sin() / c - zeta * theta.sin();
        let height = 2.0 * (0.5 * theta).sin().powi(2) / c + zeta * theta.cos();
        let planar = q.xy() * (radial / rho);
        // p − q is the origin, moved along the axis for the cylinder.
        p - q + V3::new(planar.x, planar.y, height)
    }

    /// Residual g and gradient ∂g/∂p at a centre p.
    pub fn residual(&self, p: V3) -> (f64, V3) {
        let q = self.offset(p);
        (
            q.z - 0.5 * self.curvature * q.norm_squared(),
            V3::z() - q * self.curvature,
        )
    }
}

impl<S: SurfaceShape> Constraint for MidplaneSurface<S>
where
    Self: Named,
{
    /// Only on monolayer meshes: it holds the midpoints of lateral edges.
    fn requires(&self) -> &'static [MeshShape] {
        MeshShape::MONOLAYER
    }

    fn setup(&mut self, _: &Population, index: &MeshIndex, x: &[V3]) -> Result<(), ConfigError> {
        self.edges = lateral_edges(index);
        if self.edges.is_empty() {
            return Err(ConfigError::new(
                format!("boundary_conditions.{}", self.name()),
                "the mesh has no lateral edges",
            ));
        }
        self.origin = plate_centre(x);
        // The wrapped plate must not reach round the cylinder or sphere, nor its apical
        // (concave) sheet past the centre of curvature.
        let (reach, thickness) = x.iter().fold((0.0f64, 0.0f64), |(r, t), p| {
            let q = self.offset(*p);
            (r.max(q.xy().norm()), t.max(q.z.abs()))
        });
        let c = self.curvature.abs();
        if c * reach >= MAX_ANGLE || c * thickness >= 0.5 {
            let what = PlateEdges::analyse(index, x)
                .map(|p| format!(" (L_x = {:.3}, L_y = {:.3})", p.length_x, p.length_y))
                .unwrap_or_default();
            return Err(ConfigError::new(
                format!("boundary_conditions.{}.curvature", self.name()),
                format!(
                    "the plate{what} reaches {reach:.3} from its centre and {thickness:.3} from its \
                     mid-plane, too far for radius {:.3}: use |curvature| < {:.4}",
                    1.0 / c,
                    (MAX_ANGLE / reach).min(0.5 / thickness)
                ),
            ));
        }
        Ok(())
    }

    /// Wraps the flat plate onto the surface without stretching its mid-plane along the bending
    /// direction(s), so that Newton steps only correct the noise: see [`MidplaneSurface::wrap`].
    fn initial_positions(&self, _: &MeshIndex, positions: &mut [V3]) {
        if self.curvature != 0.0 {
            for p in positions.iter_mut() {
                *p = self.wrap(*p);
            }
        }
    }

    fn evaluate(&self, config: &Configuration, rows: &mut ConstraintRows) {
        for e in &self.edges {
            let (g, d) = self.residual(e.centre(config.positions));
            rows.push(g, e.gradient(d));
        }
    }

    fn tolerance(&self) -> f64 {
        self.tolerance
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tests::support::plate;

    #[test]
    fn the_wrap_puts_an_unperturbed_plate_on_the_surface_with_edges_along_its_normals() {
        check_wrap::<Cylinder>();
        check_wrap::<Sphere>();
    }

    fn check_wrap<S: SurfaceShape>()
    where
        MidplaneSurface<S>: Constraint,
    {
        let shape = S::SHAPE;
        {
            for c in [0.3, -0.2, 1e-9] {
                let (population, index, mut x) = plate(4, 5, 0.0, 0);
                let mut surface = MidplaneSurface::<S>::new(c, 1e-12);
                surface.setup(&population, &index, &x).unwrap();
                let flat = x.clone();
                surface.initial_positions(&index, &mut x);
                for e in surface.edges() {
                    let (g, normal) = surface.residual(e.centre(&x));
                    assert!(g.abs() < 1e-13, "{shape:?} c = {c}: g = {g}");
                    assert!((normal.norm() - 1.0).abs() < 1e-12);
                    let edge = x[e.apical as usize] - x[e.basal as usize];
                    assert!(edge.cross(&normal).norm() < 1e-12 * edge.norm());
                    // The lateral edge keeps its length; the cylinder keeps arc length along x.
                    let flat_edge = flat[e.apical as usize] - flat[e.basal as usize];
                    assert!((edge.norm() - flat_edge.norm()).abs() < 1e-12);
                }
                let theta = |p: V3| {
                    let q = surface.offset(p);
                    (c * q.x).atan2(1.0 - c * q.z) / c
                };
                if shape == Shape::Cylinder {
                    for e in surface.edges() {
                        let (bent, before) = (e.centre(&x), e.centre(&flat) - surface.origin());
                        assert!(
                            (theta(bent) - before.x).abs() < 1e-9,
                            "{} vs {}",
                            theta(bent),
                            before.x
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn flat_curvature_leaves_the_plate_alone_and_too_strong_curvature_is_refused() {
        let (population, index, mut x) = plate(3, 3, 0.05, 1);
        let flat = x.clone();
        let mut surface = MidplaneSurface::<Sphere>::new(0.0, 1e-12);
        surface.setup(&population, &index, &x).unwrap();
        surface.initial_positions(&index, &mut x);
        assert_eq!(x, flat);
        let mut tight = MidplaneSurface::<Cylinder>::new(2.0, 1e-12);
        let error = tight.setup(&population, &index, &x).unwrap_err();
        assert!(error.to_string().contains("curvature"), "{error}");
    }
}
