//! Plate geometry and Timoshenko's linear buckling threshold.
//!
//! A VM plate of `(n_x, n_y)` hexagonal cells has side lengths
//! `L_x = √3 n_x s`, `L_y = 3/2 n_y s` (supplement Eq. (S47)). A simply
//! supported plate compressed along x buckles at (supplement Eq. (S56))
//! `σ_crit = π²κ/L_x² (m + L_x²/(m L_y²))²`, minimised over integer m ≥ 1.

use super::bending::bending_rigidity;
use super::reference::s_min;
use std::f64::consts::PI;

/// Side lengths of a rectangular VM plate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlateDimensions {
    /// Length along the loaded (x) direction.
    pub lx: f64,
    /// Length along the unloaded (y) direction.
    pub ly: f64,
}

impl PlateDimensions {
    /// `L_x = √3 n_x s`, `L_y = 3/2 n_y s` for edge length `s` (supplement Eq. (S47)).
    pub fn from_cells(nx: u32, ny: u32, s: f64) -> Self {
        Self {
            lx: 3f64.sqrt() * f64::from(nx) * s,
            ly: 1.5 * f64::from(ny) * s,
        }
    }

    /// Plate of reference cells, `s = s_min(G)` (supplement Eqs. (S4), (S47)).
    pub fn reference(nx: u32, ny: u32, g: f64) -> Self {
        Self::from_cells(nx, ny, s_min(g))
    }

    /// Half-lengths `(L̃_x, L̃_y) = (L_x/2, L_y/2)` of supplement Sec. VI
    /// (the printed `L̃_y = L_x/2` is a typo for `L_y/2`).
    pub fn half_lengths(&self) -> (f64, f64) {
        (0.5 * self.lx, 0.5 * self.ly)
    }
}

/// Critical stress of the mode with `m` half-waves along x (supplement Eq. (S56)).
pub fn timoshenko_stress_for_mode(kappa: f64, lx: f64, ly: f64, m: u32) -> f64 {
    let m = f64::from(m);
    PI * PI * kappa / (lx * lx) * (m + lx * lx / (m * ly * ly)).powi(2)
}

/// Lowest buckling stress and the mode number that attains it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CriticalStress {
    /// Critical compressive stress σ_crit (force per length).
    pub sigma: f64,
    /// Number of half-waves m along the loaded direction.
    pub mode: u32,
}

/// Timoshenko's σ_crit minimised over integer m ≥ 1 (supplement Eq. (S56)).
///
/// `m + r/m` (r = L_x²/L_y²) is convex in m with its real minimum at m = √r = L_x/L_y, so the
/// integer minimum is one of the two integers around it: O(1) whatever the sizes (a scan up
/// from m = 1 never ended when overflowing inputs made every σ NaN).
pub fn timoshenko_critical_stress(kappa: f64, lx: f64, ly: f64) -> CriticalStress {
    let ratio = lx / ly;
    let below = if ratio.is_finite() && ratio >= 1.0 {
        ratio.floor().min(f64::from(u32::MAX - 1)) as u32
    } else {
        1
    };
    let candidates = [below, below + 1].map(|mode| CriticalStress {
        sigma: timoshenko_stress_for_mode(kappa, lx, ly, mode),
        mode,
    });
    // The lower σ; the lower mode on a tie (and when σ is NaN).
    if candidates[1].sigma < candidates[0].sigma {
        candidates[1]
    } else {
        candidates[0]
    }
}

/// σ_crit of a reference VM plate `(n_x, n_y)` with κ(G, k_c) (supplement Eqs. (S41), (S56)).
pub fn plate_critical_stress(g: f64, k_c: f64, nx: u32, ny: u32) -> CriticalStress {
    let plate = PlateDimensions::reference(nx, ny, g);
    timoshenko_critical_stress(bending_rigidity(g, k_c), plate.lx, plate.ly)
}

#[cfg(test)]
mod tests {
    use super::super::{assert_rel, DEFAULT_K_C};
    use super::*;

    #[test]
    fn plate_dimensions() {
        let p = PlateDimensions::from_cells(27, 31, 0.5);
        assert_rel(p.lx, 27.0 * 0.5 * 3f64.sqrt(), 1e-15);
        assert_rel(p.ly, 46.5 * 0.5, 1e-15);
        assert_eq!(p.half_lengths(), (0.5 * p.lx, 0.5 * p.ly));
    }

    #[test]
    fn square_plate_has_classical_threshold() {
        // m = 1 and σ = 4π²κ/L² for a square plate (rounding only).
        let c = timoshenko_critical_stress(0.3, 20.0, 20.0);
        assert_eq!(c.mode, 1);
        assert_rel(c.sigma, 4.0 * PI * PI * 0.3 / 400.0, 1e-14);
    }

    #[test]
    fn mode_selection_matches_brute_force() {
        for ratio in [0.5, 1.0, 1.3, 2.0, 2.5, 3.0, 7.7, 11.3, 40.2] {
            let (lx, ly) = (ratio * 10.0, 10.0);
            let c = timoshenko_critical_stress(1.0, lx, ly);
            let brute = (1..100)
                .map(|m| timoshenko_stress_for_mode(1.0, lx, ly, m))
                .fold(f64::INFINITY, f64::min);
            assert_rel(c.sigma, brute, 1e-15);
        }
        // Aspect 2.5 lies between the m = 2 / m = 3 crossover (√6 ≈ 2.449) and √12.
        assert_eq!(timoshenko_critical_stress(1.0, 25.0, 10.0).mode, 3);
    }

    #[test]
    fn overflowing_inputs_end_the_mode_search() {
        // `epivm theory --gamma-apical 1e308 ...` never returned: every σ was NaN and the scan
        // over m waited for an increase that never came.
        for (kappa, lx, ly) in [
            (f64::INFINITY, 1e300, 1e-300),
            (f64::NAN, 1.0, 1.0),
            (1.0, f64::INFINITY, 1.0),
        ] {
            let c = timoshenko_critical_stress(kappa, lx, ly);
            assert!(!c.sigma.is_finite() || c.sigma == 0.0, "{c:?}");
        }
    }

    #[test]
    fn vm_plates_buckle_in_first_mode() {
        // Values from main-text Eq. (5) and Eq. (S47), hand-evaluated for Γ = 0.5
        // (G = 1): κ = 0.26002677, s = 0.60570686; 1e-7 covers the 8 digits.
        let c = plate_critical_stress(1.0, DEFAULT_K_C, 27, 31);
        assert_eq!(c.mode, 1);
        let (lx, ly) = (3f64.sqrt() * 27.0 * 0.605_706_864, 46.5 * 0.605_706_864);
        let expected = PI * PI * 0.260_026_771 / (lx * lx) * (1.0 + lx * lx / (ly * ly)).powi(2);
        assert_rel(c.sigma, expected, 1e-7);
        assert_eq!(plate_critical_stress(2.0, DEFAULT_K_C, 10, 10).mode, 1);
    }
}
