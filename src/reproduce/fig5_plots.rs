//! fig5.png: (a) α against k_ico·Y⟨R⟩²/κ on log–log axes, one colour per Γ (circles (h, 0),
//! triangles chiral), the reference model's curves (solid: largest size, dashed with shorter
//! dashes and lighter grey the smaller the size) and the literature threshold 154 (dotted);
//! (b) α against ΔΓ for the patterned (5, 0) shell (the paper's Fig. 5(d)). ⟨R⟩ and α from the
//! rows' cell centre (the paper's vertex means). A k_ico from fewer than
//! [`super::fig5_kico::MIN_FIT_POINTS`] points is not a fit: the title says so.

use std::path::Path;

use epivm_core::error::EpivmError;
use plotters::coord::Shift;
use plotters::prelude::*;

use super::fig5::{Row, Set, THRESHOLD};
use super::fig5_kico::{reference_sizes, KIco, MIN_FIT_POINTS};
use super::plots::gamma_colour;
use crate::plot::{ensure_font, tick};

type Result<T> = std::result::Result<T, Box<dyn std::error::Error>>;
type Area<'a> = DrawingArea<BitMapBackend<'a>, Shift>;

/// A dashed legend sample at `(x, y)`: three dashes of `dash` px with `gap` px between.
macro_rules! dashes {
    ($x:expr, $y:expr, $dash:expr, $gap:expr, $style:expr) => {{
        let (d, g) = ($dash, $gap);
        EmptyElement::at(($x, $y))
            + PathElement::new(vec![(0, 0), (d, 0)], $style)
            + PathElement::new(vec![(d + g, 0), (2 * d + g, 0)], $style)
            + PathElement::new(vec![(2 * (d + g), 0), (3 * d + 2 * g, 0)], $style)
    }};
}

/// Positive finite bounds of the values, widened by a factor `pad` on both sides.
fn log_range(values: impl Iterator<Item = f64>, pad: f64) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| v.is_finite() && *v > 0.0)
        .fold((f64::INFINITY, 0.0f64), |(l, h), v| (l.min(v), h.max(v)));
    if !lo.is_finite() {
        return (1e-6, 1.0);
    }
    (lo / pad, hi * pad)
}

fn panel_a(area: &Area, rows: &[Row], k_ico: &KIco) -> Result<()> {
    let k = if k_ico.value.is_finite() {
        k_ico.value
    } else {
        1.0
    };
    let vm = |r: &&Row| r.shell.set == Set::Faceting;
    let reference = |r: &&Row| r.shell.set == Set::Reference;
    let xs = rows
        .iter()
        .filter(vm)
        .map(|r| k * r.fvk())
        .chain(rows.iter().filter(reference).map(Row::fvk))
        .chain([THRESHOLD]);
    let ys = rows
        .iter()
        .filter(|r| vm(r) || reference(r))
        .map(Row::alpha);
    let ((x0, x1), (y0, y1)) = (log_range(xs, 1.3), log_range(ys, 2.0));
    let title = if !k_ico.value.is_finite() {
        "(a) faceting (no reference: k_ico = 1)".to_owned()
    } else if k_ico.points < MIN_FIT_POINTS {
        format!(
            "(a) faceting, k_ico = {:.2} from {} point(s): not a fit",
            k_ico.value, k_ico.points
        )
    } else {
        format!(
            "(a) faceting, k_ico = {:.2} ± {:.2}",
            k_ico.value, k_ico.bootstrap_sd
        )
    };
    let centre = rows.first().map_or("", |r| r.centre.label());
    let mut chart = ChartBuilder::on(area)
        .caption(title, ("sans-serif", 22))
        .margin(14)
        .x_label_area_size(50)
        .y_label_area_size(80)
        .build_cartesian_2d((x0..x1).log_scale(), (y0..y1).log_scale())?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc(format!("k_ico Y⟨R⟩²/κ (cell centres: {centre})"))
        .y_desc("asphericity α")
        .label_style(("sans-serif", 15))
        .axis_desc_style(("sans-serif", 18))
        .x_labels(6)
        .y_labels(6)
        .x_label_formatter(&|v| tick(*v))
        .y_label_formatter(&|v| tick(*v))
        .draw()?;
    let sizes = reference_sizes(rows);
    let n_sizes = sizes.len();
    for (i, &(h, kk)) in sizes.iter().enumerate() {
        let mut line: Vec<(f64, f64)> = rows
            .iter()
            .filter(reference)
            .filter(|r| (r.shell.h, r.shell.k) == (h, kk) && r.alpha() > 0.0)
            .map(|r| (r.fvk(), r.alpha()))
            .collect();
        line.sort_by(|a, b| a.0.total_cmp(&b.0));
        // Smaller sizes: lighter grey and shorter dashes, so each size has its own style.
        let smaller = n_sizes - 1 - i;
        let grey = (90 * smaller).min(180) as u8;
        let style = RGBColor(grey, grey, grey).stroke_width(2);
        // Legend samples are three dashes, at most ~20 px: the same pattern as the line.
        let (dash, gap) = ((5 / (smaller as u32).max(1)).max(2), 3);
        let label = format!("reference ({h},{kk})");
        if smaller == 0 {
            chart
                .draw_series(LineSeries::new(line, style))?
                .label(label)
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style));
        } else {
            chart
                .draw_series(DashedLineSeries::new(line, dash, gap, style))?
                .label(label)
                .legend(move |(x, y)| dashes!(x, y, dash as i32, gap as i32, style));
        }
    }
    let dotted = BLACK.stroke_width(1);
    chart
        .draw_series(DashedLineSeries::new(
            [(THRESHOLD, y0), (THRESHOLD, y1)],
            2,
            5,
            dotted,
        ))?
        .label("k_ico γ = 154")
        .legend(move |(x, y)| dashes!(x, y, 2, 5, dotted));
    let mut gammas: Vec<f64> = rows.iter().filter(vm).map(|r| r.shell.gamma).collect();
    gammas.sort_by(f64::total_cmp);
    gammas.dedup();
    for (i, &g) in gammas.iter().enumerate() {
        let colour = gamma_colour(i);
        let mine = |chiral: bool| {
            rows.iter()
                .filter(vm)
                .filter(move |r| r.shell.gamma == g && (r.shell.k > 0) == chiral)
                .map(|r| (k * r.fvk(), r.alpha()))
                .filter(|p| p.0 > 0.0 && p.1 > 0.0)
        };
        chart
            .draw_series(mine(false).map(|p| Circle::new(p, 4, colour.filled())))?
            .label(format!("Γ = {g:.1}"))
            .legend(move |(x, y)| Circle::new((x + 10, y), 4, colour.filled()));
        chart.draw_series(mine(true).map(|p| TriangleMarker::new(p, 6, colour.filled())))?;
    }
    if rows.iter().filter(vm).any(|r| r.shell.k > 0) {
        // Empty series: only its legend entry, for the triangles of every Γ.
        chart
            .draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())?
            .label("chiral (h,k), k > 0")
            .legend(|(x, y)| TriangleMarker::new((x + 10, y), 6, BLACK.filled()));
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::LowerRight)
        .label_font(("sans-serif", 15))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()?;
    Ok(())
}

fn panel_d(area: &Area, rows: &[Row]) -> Result<()> {
    let mut points: Vec<(f64, f64)> = rows
        .iter()
        .filter(|r| r.shell.set == Set::Patterning && r.alpha() > 0.0)
        .map(|r| (r.shell.delta_gamma, r.alpha()))
        .collect();
    points.sort_by(|a, b| a.0.total_cmp(&b.0));
    let (y0, y1) = log_range(points.iter().map(|p| p.1), 2.0);
    let x = points.iter().fold(0.1f64, |m, p| m.max(p.0.abs())) * 1.15;
    let mut chart = ChartBuilder::on(area)
        .caption(
            "(b) patterned (5,0), Γ = 1.1 (paper's 5d)",
            ("sans-serif", 22),
        )
        .margin(14)
        .x_label_area_size(50)
        .y_label_area_size(80)
        .build_cartesian_2d(-x..x, (y0..y1).log_scale())?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc("ΔΓ = Γa − Γb (defects + neighbours)")
        .y_desc("asphericity α")
        .label_style(("sans-serif", 15))
        .axis_desc_style(("sans-serif", 18))
        // No "-0.00": a value that rounds to zero is 0.
        .x_label_formatter(&|v| {
            if v.abs() < 5e-3 {
                "0".to_owned()
            } else {
                format!("{v:.2}")
            }
        })
        .y_label_formatter(&|v| tick(*v))
        .draw()?;
    let colour = gamma_colour(3);
    chart.draw_series(LineSeries::new(points.clone(), colour.stroke_width(1)))?;
    chart.draw_series(points.iter().map(|&p| Circle::new(p, 5, colour.filled())))?;
    Ok(())
}

/// Writes the two panels side by side.
pub(super) fn write(
    rows: &[Row],
    k_ico: &KIco,
    path: &Path,
) -> std::result::Result<(), EpivmError> {
    ensure_font().map_err(|e| EpivmError::io(path, e))?;
    let draw = || -> Result<()> {
        let root = BitMapBackend::new(path, (1200, 520)).into_drawing_area();
        root.fill(&WHITE)?;
        let panels = root.split_evenly((1, 2));
        panel_a(&panels[0], rows, k_ico)?;
        panel_d(&panels[1], rows)?;
        root.present()?;
        Ok(())
    };
    draw().map_err(|e| EpivmError::io(path, e))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn log_ranges_pad_and_skip_non_positive_values() {
        let (lo, hi) = log_range([1e-4, 0.0, -1.0, f64::NAN, 1e-2].into_iter(), 2.0);
        assert_eq!((lo, hi), (5e-5, 2e-2));
        assert_eq!(log_range(std::iter::empty(), 2.0), (1e-6, 1.0));
    }
}
