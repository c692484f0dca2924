//! The bulk value of a plate measurement: finite plates add a free-edge term.
//!
//! A measured modulus of a plate of mid-plane area A is the bulk modulus plus an edge share
//! ∝ perimeter/area, which at a fixed aspect ratio is ∝ 1/√A: boundary cells (a free lateral
//! face, edge forces on their nodes, the `orthogonal_boundary` rows) respond differently from
//! bulk ones. A line in 1/√A through several plate sizes, evaluated at 1/√A = 0, removes that
//! share; the theory's closed forms are bulk moduli. With three sizes or more the largest
//! residual of the line tells whether the 1/√A law holds. Where a second correction is of
//! order (h/L)² (a buckling threshold of a plate a few cells thick), [`extrapolate_quadratic`]
//! adds a 1/A term.

use super::fit_line;

/// A line y = bulk + slope/√A through the sizes of one measurement.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EdgeFit {
    /// The value at 1/√A = 0 (an infinite plate).
    pub bulk: f64,
    /// The edge coefficient: y − bulk = slope/√A (+ quadratic/A).
    pub slope: f64,
    /// The 1/A coefficient (0 for a line).
    pub quadratic: f64,
    /// Largest |y − line| over the sizes (0 by construction for two).
    pub max_residual: f64,
    /// Plate sizes in the fit.
    pub sizes: usize,
}

/// Fits (area, value) pairs; None below two sizes or with a non-finite entry.
pub fn extrapolate(points: &[(f64, f64)]) -> Option<EdgeFit> {
    let finite = |(a, y): &(f64, f64)| a.is_finite() && *a > 0.0 && y.is_finite();
    if points.len() < 2 || !points.iter().all(finite) {
        return None;
    }
    let line: Vec<(f64, f64)> = points.iter().map(|&(a, y)| (1.0 / a.sqrt(), y)).collect();
    let (bulk, slope) = fit_line(&line);
    let max_residual = line
        .iter()
        .map(|&(x, y)| (y - bulk - slope * x).abs())
        .fold(0.0, f64::max);
    Some(EdgeFit {
        bulk,
        slope,
        quadratic: 0.0,
        max_residual,
        sizes: points.len(),
    })
}

/// Fits y = bulk + slope/√A + quadratic/A by least squares; None below three sizes, with a
/// non-finite entry, or for coincident sizes.
pub fn extrapolate_quadratic(points: &[(f64, f64)]) -> Option<EdgeFit> {
    let finite = |(a, y): &(f64, f64)| a.is_finite() && *a > 0.0 && y.is_finite();
    if points.len() < 3 || !points.iter().all(finite) {
        return None;
    }
    let rows: Vec<(nalgebra::Vector3<f64>, f64)> = points
        .iter()
        .map(|&(a, y)| (nalgebra::Vector3::new(1.0, 1.0 / a.sqrt(), 1.0 / a), y))
        .collect();
    let normal: nalgebra::Matrix3<f64> = rows.iter().map(|(r, _)| r * r.transpose()).sum();
    let rhs: nalgebra::Vector3<f64> = rows.iter().map(|(r, y)| r * *y).sum();
    let c = normal.lu().solve(&rhs)?;
    let max_residual = rows
        .iter()
        .map(|(r, y)| (y - r.dot(&c)).abs())
        .fold(0.0, f64::max);
    max_residual.is_finite().then_some(EdgeFit {
        bulk: c[0],
        slope: c[1],
        quadratic: c[2],
        max_residual,
        sizes: points.len(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_exact_edge_law_is_removed_and_a_deviation_from_it_is_reported() {
        let law = |a: f64| 0.154 - 0.44 / a.sqrt();
        let areas = [60.0, 173.0, 403.0, 651.0];
        let points: Vec<(f64, f64)> = areas.iter().map(|&a| (a, law(a))).collect();
        let fit = extrapolate(&points).unwrap();
        assert!((fit.bulk - 0.154).abs() < 1e-12 && (fit.slope + 0.44).abs() < 1e-12);
        assert!(fit.max_residual < 1e-12 && fit.sizes == 4);
        // A 1/A term the line cannot follow shows up as a residual.
        let bent: Vec<(f64, f64)> = areas.iter().map(|&a| (a, law(a) + 5.0 / a)).collect();
        assert!(extrapolate(&bent).unwrap().max_residual > 1e-3);
    }

    #[test]
    fn a_quadratic_law_is_recovered_where_a_line_misses_its_limit() {
        let law = |a: f64| 0.002 + 2.3 / a.sqrt() + 40.0 / a;
        let areas = [93.0, 276.0, 503.0, 1105.0];
        let points: Vec<(f64, f64)> = areas.iter().map(|&a| (a, law(a))).collect();
        let fit = extrapolate_quadratic(&points).unwrap();
        assert!((fit.bulk - 0.002).abs() < 1e-10, "{fit:?}");
        assert!((fit.slope - 2.3).abs() < 1e-8 && (fit.quadratic - 40.0).abs() < 1e-6);
        assert!(fit.max_residual < 1e-10);
        assert!((extrapolate(&points).unwrap().bulk - 0.002).abs() > 0.01);
        assert_eq!(extrapolate_quadratic(&points[..2]), None);
    }

    #[test]
    fn one_size_or_a_missing_value_gives_no_fit() {
        assert_eq!(extrapolate(&[(100.0, 1.0)]), None);
        assert_eq!(extrapolate(&[(100.0, 1.0), (200.0, f64::NAN)]), None);
    }
}
