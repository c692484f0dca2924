//! `hex_plate`: an (nx, ny) plate of regular hexagonal prisms at the reference state.
//!
//! Edge length s_min = (2/(9(Γa+Γb)))^(1/3) and height h = 1/(ζ s²), ζ = 3√3/2, so every cell has
//! V = 1 (paper, supplement I). Hexagons point along ±y: rows are 3/2·s apart and odd rows are
//! shifted by √3/2·s, so L_x = √3·nx·s and L_y = 3/2·ny·s (supplement IV). The basal sheet is the
//! plane z = 0, the apical sheet z = h; the plate is centred on x = y = 0.
//!
//! `deflection` A₀ (in units of h) lifts both sheets by A₀·h·cos(πx/L_x)·cos(πy/L_y): the
//! half-wave mode of a simply supported plate (supplement VI), a deterministic seed for buckling
//! (the random `noise` is symmetric in ±z and does not reliably leave the flat saddle). A₀ > 0
//! bends the centre towards +z, the apical side.

use std::collections::HashMap;

use super::plate_defects::apply_defects;

use epivm_core::prelude::*;
use schemars::JsonSchema;
use serde::Deserialize;

use super::prism_layer::{build_prism_layer, perturb, validate_tensions, PolygonNetwork};

/// Most cells a plate may have: 4·10⁵ (about 0.8 GB for `epivm check`, ~2 KB a cell). The
/// per-axis limit alone let (2000, 2000), 4·10⁶ cells, through to abort at 7 GB.
const MAX_PLATE_CELLS: i64 = 400_000;

/// ζ = 3√3/2: area of a regular hexagon of unit edge.
pub const ZETA: f64 = 2.598_076_211_353_316;

#[derive(Debug, Clone, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct HexPlate {
    /// Cells along x (L_x = sqrt(3) nx s)
    #[schemars(example = 4)]
    pub nx: i64,
    /// Cells along y (L_y = 3/2 ny s)
    #[schemars(example = 4)]
    pub ny: i64,
    /// Apical tension Gamma_a.
    #[serde(default = "one")]
    pub gamma_apical: f64,
    /// Basal tension Gamma_b.
    #[serde(default = "one")]
    pub gamma_basal: f64,
    /// Lateral tension Gamma_l.
    #[serde(default = "one")]
    pub gamma_lateral: f64,
    /// Seeded random vertex displacement, in units of the edge length s.
    #[serde(default)]
    pub noise: f64,
    /// Initial mid-plane deflection A0 h cos(pi x/L_x) cos(pi y/L_y) about the centre, A0 in units of the cell height h (> 0: towards the apical side); a buckling seed.
    #[serde(default)]
    pub deflection: f64,
    /// Topological defects: T1 transitions on this many interior edges drawn with the seed (5-7-5-7 quartets, kept apart; see `plate_defects`).
    #[serde(default)]
    pub defects: usize,
}

fn one() -> f64 {
    1.0
}

impl HexPlate {
    /// An unperturbed plate with Γa = Γb = `gamma` and Γl = 1.
    pub fn new(nx: i64, ny: i64, gamma: f64) -> Self {
        Self {
            nx,
            ny,
            gamma_apical: gamma,
            gamma_basal: gamma,
            gamma_lateral: 1.0,
            noise: 0.0,
            deflection: 0.0,
            defects: 0,
        }
    }

    /// Reference edge length s_min for Γa + Γb (with Γl = 1, V = 1).
    pub fn reference_edge(&self) -> f64 {
        (2.0 * self.gamma_lateral / (9.0 * (self.gamma_apical + self.gamma_basal))).cbrt()
    }

    /// Plate extents (L_x, L_y).
    pub fn extents(&self) -> (f64, f64) {
        let s = self.reference_edge();
        (3f64.sqrt() * self.nx as f64 * s, 1.5 * self.ny as f64 * s)
    }

    fn validate(&self, params: &Params) -> Result<(), ConfigError> {
        for (name, n) in [("nx", self.nx), ("ny", self.ny)] {
            if n < 1 {
                return Err(params.error(name, format!("must be at least 1, got {n}")));
            }
            if n > 2000 {
                return Err(params.error(name, format!("{n} is larger than the supported 2000")));
            }
        }
        // Both are at most 2000 here, so the product cannot overflow.
        if self.nx * self.ny > MAX_PLATE_CELLS {
            return Err(params.error(
                "nx",
                format!(
                    "nx·ny = {} cells exceeds the supported {MAX_PLATE_CELLS}",
                    self.nx * self.ny
                ),
            ));
        }
        validate_tensions(
            params,
            [self.gamma_apical, self.gamma_basal, self.gamma_lateral],
        )?;
        params.require_non_negative("noise", self.noise)?;
        if self.noise >= 0.25 {
            return Err(params.error(
                "noise",
                format!("{} would fold cells; use less than 0.25", self.noise),
            ));
        }
        if !self.deflection.is_finite() || self.deflection.abs() > 2.0 {
            return Err(params.error(
                "deflection",
                format!(
                    "{} is outside [-2, 2] (units of the cell height)",
                    self.deflection
                ),
            ));
        }
        Ok(())
    }

    /// Lifts both sheets by the half-wave mode A₀ h cos(πx/L_x) cos(πy/L_y) (x, y from the centre).
    fn deflect(&self, network: &mut PolygonNetwork) {
        if self.deflection == 0.0 {
            return;
        }
        let s = self.reference_edge();
        let h = 1.0 / (ZETA * s * s);
        let (lx, ly) = self.extents();
        let w = |p: &Vector3<f64>| {
            let (kx, ky) = (std::f64::consts::PI / lx, std::f64::consts::PI / ly);
            self.deflection * h * (kx * p.x).cos() * (ky * p.y).cos()
        };
        for p in network.apical.iter_mut().chain(network.basal.iter_mut()) {
            p.z += w(p);
        }
    }

    /// The hexagon network: vertex positions on the sheet z = 0 and polygons (CCW from +z).
    fn network(&self) -> PolygonNetwork {
        let s = self.reference_edge();
        let h = 1.0 / (ZETA * s * s);
        let (half_w, half_s) = (3f64.sqrt() / 2.0 * s, s / 2.0);
        // Vertices sit on the integer lattice (x / (√3 s/2), y / (s/2)): exact de-duplication.
        let corners: [(i64, i64); 6] = [(1, -1), (1, 1), (0, 2), (-1, 1), (-1, -1), (0, -2)];
        let mut ids: HashMap<(i64, i64), u32> = HashMap::new();
        let mut planar: Vec<(i64, i64)> = Vec::new();
        let mut polygons = Vec::new();
        for j in 0..self.ny {
            for i in 0..self.nx {
                let (cx, cy) = (2 * i + (j % 2), 3 * j);
                let polygon = corners
                    .iter()
                    .map(|&(dx, dy)| {
                        let key = (cx + dx, cy + dy);
                        *ids.entry(key).or_insert_with(|| {
                            planar.push(key);
                            (planar.len() - 1) as u32
                        })
                    })
                    .collect();
                polygons.push(polygon);
            }
        }
        // Centre the bounding box of the vertices on x = y = 0.
        let bounds = |f: fn(&(i64, i64)) -> i64| {
            let (lo, hi) = planar
                .iter()
                .map(f)
                .fold((i64::MAX, i64::MIN), |(l, h), v| (l.min(v), h.max(v)));
            (lo + hi) as f64 / 2.0
        };
        let x0 = bounds(|p| p.0) * half_w;
        let y0 = bounds(|p| p.1) * half_s;
        let xy = |&(a, b): &(i64, i64)| (a as f64 * half_w - x0, b as f64 * half_s - y0);
        PolygonNetwork {
            apical: planar
                .iter()
                .map(|p| {
                    let (x, y) = xy(p);
                    Vector3::new(x, y, h)
                })
                .collect(),
            basal: planar
                .iter()
                .map(|p| {
                    let (x, y) = xy(p);
                    Vector3::new(x, y, 0.0)
                })
                .collect(),
            polygons,
        }
    }
}

impl Generator for HexPlate {
    fn generate(&self, seed: u64) -> Result<Population, ConfigError> {
        let mut network = self.network();
        self.deflect(&mut network);
        perturb(&mut network, self.noise * self.reference_edge(), seed);
        let layer = build_prism_layer(&network);
        let mut population =
            layer.into_population([self.gamma_apical, self.gamma_basal, self.gamma_lateral]);
        // The new edge of a defect is as long as the lattice's.
        apply_defects(&mut population, self.defects, self.reference_edge(), seed)
            .map_err(|e| ConfigError::new("generator.params.defects", e))?;
        Ok(population)
    }
}

impl FromParams for HexPlate {
    type Params = Self;
    fn from_params(p: Self, at: &Params) -> Result<Self, ConfigError> {
        p.validate(at)?;
        Ok(p)
    }
}

epivm_core::register!(Generator, HexPlate, "hex_plate", "flat (nx, ny) plate of regular hexagonal prisms at the reference edge s_min and height h = 1/(zeta s^2)");

#[cfg(test)]
mod tests {
    use super::*;

    fn positions(plate: &HexPlate, seed: u64) -> Vec<Vector3<f64>> {
        let population = plate.generate(seed).unwrap();
        let index = MeshIndex::build(&population.mesh);
        index.gather_positions(&population.mesh)
    }

    #[test]
    fn deflection_lifts_both_sheets_by_the_half_wave_mode() {
        let flat = HexPlate {
            noise: 0.02,
            ..HexPlate::new(6, 5, 0.7)
        };
        let bent = HexPlate {
            deflection: 0.3,
            ..flat.clone()
        };
        let (x0, x1) = (positions(&flat, 4), positions(&bent, 4));
        let s = flat.reference_edge();
        let h = 1.0 / (ZETA * s * s);
        let (lx, ly) = flat.extents();
        let pi = std::f64::consts::PI;
        for (a, b) in x0.iter().zip(&x1) {
            // The noise is the same draw; only z moves, by the mode at the unperturbed (x, y),
            // which is within noise·s = 0.02 s of the perturbed one (|∂w/∂x| ≤ 0.3 h π/L_x).
            assert_eq!((a.x, a.y), (b.x, b.y));
            let w = 0.3 * h * (pi * a.x / lx).cos() * (pi * a.y / ly).cos();
            let slope = 0.3 * h * pi * (1.0 / lx + 1.0 / ly);
            assert!(
                (b.z - a.z - w).abs() <= slope * 0.02 * s * 1.8,
                "{} vs {w}",
                b.z - a.z
            );
        }
        // The top of the arch is near the centre and worth ≈ A₀ h (the nearest vertex is within
        // s of it: cos(π s/L) ≥ 0.8 on this plate).
        let top = x1
            .iter()
            .zip(&x0)
            .map(|(b, a)| b.z - a.z)
            .fold(f64::MIN, f64::max);
        assert!(top <= 0.3 * h * 1.001 && top > 0.3 * h * 0.8, "{top}");
        // Zero keeps the generator bitwise unchanged.
        let zero = HexPlate {
            deflection: 0.0,
            ..flat.clone()
        };
        assert_eq!(positions(&zero, 4), x0);
    }

    #[test]
    fn a_deflection_beyond_two_heights_is_refused_naming_the_field() {
        let params = Params::empty("generator.params");
        for deflection in [2.5, -2.5, f64::NAN] {
            let plate = HexPlate {
                deflection,
                ..HexPlate::new(3, 3, 1.0)
            };
            let error = plate.validate(&params).expect_err("refused");
            assert!(error.to_string().contains("deflection"), "{error}");
        }
        let ok = HexPlate {
            deflection: -0.5,
            ..HexPlate::new(3, 3, 1.0)
        };
        assert!(ok.validate(&params).is_ok());
    }
}
