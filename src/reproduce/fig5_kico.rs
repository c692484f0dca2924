//! Fig. 5(a)'s k_ico: which faceting rows enter the fit, the fit to all Γ at once and per Γ,
//! against each reference size, and how it moves as more of the small shells are left out.

use super::fig5::{Row, Set};
use super::fig5_fit::{bootstrap_sd, fit_k, rms_log_residual, LogCurve};
use super::Cell;

/// Smallest shells left out of the fit (the paper's finite-size deviation): T below this.
pub const FIT_MIN_T: u32 = 25;
/// Asphericities below this are the round shells' lattice floor, not faceting: left out.
pub const FIT_MIN_ALPHA: f64 = 1e-4;
/// Fewer points than this give a k_ico but no fit (one point fixes k exactly, its bootstrap
/// spread is 0): reports say so instead of printing it as a result.
pub const MIN_FIT_POINTS: usize = 3;
/// Smallest T of the further fits that leave out more of the small shells.
pub const SIZE_CUTS: [u32; 3] = [64, 144, 225];

/// Fit rule: a converged faceting point with T ≥ [`FIT_MIN_T`] and α ≥ [`FIT_MIN_ALPHA`].
pub(super) fn in_fit(row: &Row) -> bool {
    in_fit_above(row, FIT_MIN_T)
}

/// [`in_fit`] with another smallest T.
fn in_fit_above(row: &Row, min_t: u32) -> bool {
    row.shell.set == Set::Faceting
        && row.shell.t() >= min_t
        && row.alpha() >= FIT_MIN_ALPHA
        && row.get("converged") == 1.0
}

/// A fit with only shells of T ≥ `min_t`.
pub(super) struct SizeCut {
    pub(super) min_t: u32,
    /// Fitted to all Γ at once.
    pub(super) all: f64,
    /// (Γ, k_ico) fitted to each Γ alone.
    pub(super) per_gamma: Vec<(f64, f64)>,
}

/// The fitted k_ico and its spread.
pub(super) struct KIco {
    /// Fitted to all Γ at once against the largest reference size (NaN without a reference).
    pub(super) value: f64,
    pub(super) bootstrap_sd: f64,
    pub(super) rms: f64,
    pub(super) points: usize,
    pub(super) per_gamma: Vec<(f64, f64)>,
    /// Fitted against each reference size: (h, k, k_ico).
    pub(super) per_reference: Vec<(u32, u32, f64)>,
    /// With only shells of T ≥ t, for each t of [`SIZE_CUTS`].
    pub(super) per_size_cut: Vec<SizeCut>,
}

fn reference_curve(rows: &[Row], h: u32, k: u32) -> Option<LogCurve> {
    let points: Vec<(f64, f64)> = rows
        .iter()
        .filter(|r| r.shell.set == Set::Reference && (r.shell.h, r.shell.k) == (h, k))
        .filter(|r| r.get("converged") == 1.0)
        .map(|r| (r.fvk(), r.alpha()))
        .collect();
    LogCurve::new(&points)
}

/// Reference sizes, smallest first.
pub(super) fn reference_sizes(rows: &[Row]) -> Vec<(u32, u32)> {
    let mut sizes: Vec<(u32, u32)> = rows
        .iter()
        .filter(|r| r.shell.set == Set::Reference)
        .map(|r| (r.shell.h, r.shell.k))
        .collect();
    sizes.sort_by_key(|&(h, k)| h * h + h * k + k * k);
    sizes.dedup();
    sizes
}

/// (γ_VM, α) of the rows that pass `keep`, with their Γ.
fn fit_data(rows: &[Row], keep: impl Fn(&Row) -> bool) -> Vec<(f64, f64, f64)> {
    rows.iter()
        .filter(|r| keep(r))
        .map(|r| (r.shell.gamma, r.fvk(), r.alpha()))
        .collect()
}

/// k_ico fitted to all Γ at once and to each Γ alone.
fn fit_all_and_each(curve: &LogCurve, data: &[(f64, f64, f64)]) -> (f64, Vec<(f64, f64)>) {
    let pairs: Vec<(f64, f64)> = data.iter().map(|d| (d.1, d.2)).collect();
    let mut gammas: Vec<f64> = data.iter().map(|d| d.0).collect();
    gammas.sort_by(f64::total_cmp);
    gammas.dedup();
    let per_gamma = gammas
        .iter()
        .map(|&g| {
            let mine: Vec<(f64, f64)> = data
                .iter()
                .filter(|d| d.0 == g)
                .map(|d| (d.1, d.2))
                .collect();
            (g, fit_k(curve, &mine).unwrap_or(f64::NAN))
        })
        .collect();
    (fit_k(curve, &pairs).unwrap_or(f64::NAN), per_gamma)
}

pub(super) fn fit(rows: &[Row]) -> KIco {
    let sizes = reference_sizes(rows);
    let data = fit_data(rows, in_fit);
    let pairs: Vec<(f64, f64)> = data.iter().map(|d| (d.1, d.2)).collect();
    let nan = KIco {
        value: f64::NAN,
        bootstrap_sd: f64::NAN,
        rms: f64::NAN,
        points: pairs.len(),
        per_gamma: Vec::new(),
        per_reference: Vec::new(),
        per_size_cut: Vec::new(),
    };
    let Some(curve) = sizes.last().and_then(|&(h, k)| reference_curve(rows, h, k)) else {
        return nan;
    };
    let Some(value) = fit_k(&curve, &pairs) else {
        return nan;
    };
    let (_, per_gamma) = fit_all_and_each(&curve, &data);
    let per_reference = sizes
        .iter()
        .map(|&(h, k)| {
            let c = reference_curve(rows, h, k);
            (h, k, c.and_then(|c| fit_k(&c, &pairs)).unwrap_or(f64::NAN))
        })
        .collect();
    let per_size_cut = SIZE_CUTS
        .iter()
        .map(|&t| {
            let data = fit_data(rows, |r| in_fit_above(r, t));
            let (all, per_gamma) = fit_all_and_each(&curve, &data);
            SizeCut {
                min_t: t,
                all,
                per_gamma,
            }
        })
        .collect();
    KIco {
        value,
        bootstrap_sd: bootstrap_sd(&curve, &pairs, 400),
        rms: rms_log_residual(&curve, &pairs, value),
        points: pairs.len(),
        per_gamma,
        per_reference,
        per_size_cut,
    }
}

impl KIco {
    /// The columns of [`KIco::csv_rows`].
    pub(super) const HEADER: [&'static str; 8] = [
        "gammas",
        "min_t",
        "reference_h",
        "reference_k",
        "points",
        "k_ico",
        "bootstrap_sd",
        "rms_log_residual",
    ];

    /// fig5_kico.csv's rows of this fit: one per fit — `gammas` "all" or one Γ, `min_t` the
    /// smallest T in it, `reference_h`, `reference_k` the reference size it is laid onto,
    /// `points` (all-Γ main fit only), `k_ico`, `bootstrap_sd` and `rms_log_residual` (main fit
    /// only, else empty).
    pub(super) fn csv_rows(&self, reference: Option<(u32, u32)>) -> Vec<Vec<Cell>> {
        let nan = f64::NAN;
        let largest = reference.map_or([nan; 2], |(h, k)| [h.into(), k.into()]);
        // (Γ or "all", smallest T, reference (h, k), k_ico); the main fit's spread goes on its row.
        let mut fits: Vec<(String, u32, [f64; 2], f64)> =
            vec![("all".into(), FIT_MIN_T, largest, self.value)];
        fits.extend(
            self.per_gamma
                .iter()
                .map(|&(g, k)| (format!("{g}"), FIT_MIN_T, largest, k)),
        );
        fits.extend(
            self.per_reference
                .iter()
                .map(|&(h, kk, k)| ("all".into(), FIT_MIN_T, [h.into(), kk.into()], k)),
        );
        for cut in &self.per_size_cut {
            fits.push(("all".into(), cut.min_t, largest, cut.all));
            fits.extend(
                cut.per_gamma
                    .iter()
                    .map(|&(g, k)| (format!("{g}"), cut.min_t, largest, k)),
            );
        }
        let mut rows = Vec::new();
        for (i, (gammas, min_t, [h, k], value)) in fits.into_iter().enumerate() {
            let main = i == 0;
            let only_main = |v: f64| Cell::Num(if main { v } else { nan });
            rows.push(vec![
                Cell::Text(gammas),
                Cell::Num(min_t.into()),
                Cell::Num(h),
                Cell::Num(k),
                only_main(self.points as f64),
                Cell::Num(value),
                only_main(self.bootstrap_sd),
                only_main(self.rms),
            ]);
        }
        rows
    }
}
