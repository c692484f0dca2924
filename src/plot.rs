//! PNG charts for the `bench` and `reproduce` commands: one or more (x, y) series on linear or
//! logarithmic axes, drawn with plotters' bitmap backend. Text is rendered by ab_glyph from a
//! TrueType font on disk (no fontconfig): `$EPIVM_FONT` if set, else DejaVu Sans from
//! `/usr/share/fonts/truetype/dejavu/` (Debian's `fonts-dejavu-core`, which `.ci/run` installs).
//!
//! ```ignore
//! let series = [Series::new("lbfgs", vec![(0.1, 1e-6), (0.3, 1e-9)])];
//! let chart = Chart { x_scale: Scale::Log, y_scale: Scale::Log, ..Chart::new("title", "x", "y") };
//! plot::write_png(Path::new("docs/bench/relax.png"), &chart, &series)?;
//! ```

use std::ops::Range;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use epivm_core::error::EpivmError;
use plotters::coord::ranged1d::{AsRangedCoord, ValueFormatter};
use plotters::prelude::*;

/// Environment variable naming a TTF/OTF file to draw text with.
pub const FONT_ENV: &str = "EPIVM_FONT";
/// Where Debian's `fonts-dejavu-core` puts DejaVu Sans.
pub const DEJAVU: &str = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";

/// One named series of points (x, y); points with a non-finite coordinate (or ≤ 0 on a log
/// axis) are left out.
#[derive(Clone, Debug)]
pub struct Series {
    pub label: String,
    pub points: Vec<(f64, f64)>,
    /// How its points are drawn.
    pub marker: Marker,
    /// The last states of this series' runs that a cap stopped: crosses in the series' colour,
    /// never joined by lines.
    pub capped: Vec<(f64, f64)>,
}

/// A point marker.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Marker {
    /// A filled circle in the series' colour.
    Circle,
    /// A black cross, never joined by lines (e.g. runs that hit a cap; with no points: a
    /// legend entry for the coloured crosses of [`Series::capped`]).
    Cross,
}

impl Series {
    pub fn new(label: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Self {
            label: label.into(),
            points,
            marker: Marker::Circle,
            capped: Vec::new(),
        }
    }
}

/// Axis scale.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Scale {
    Linear,
    Log,
}

/// Titles, axes and style of a chart.
#[derive(Clone, Debug)]
pub struct Chart {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub x_scale: Scale,
    pub y_scale: Scale,
    /// Join each series' points (in the order given) with lines; markers are always drawn.
    pub lines: bool,
    /// Image size in pixels.
    pub size: (u32, u32),
    /// Empty space above the data for the legend, as a fraction of the data's height (of its
    /// decades on a log axis), so the legend hides no point.
    pub legend_headroom: f64,
}

impl Chart {
    /// Linear axes, lines and markers, 1000 × 700 pixels.
    pub fn new(title: &str, x_label: &str, y_label: &str) -> Self {
        Self {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            x_scale: Scale::Linear,
            y_scale: Scale::Linear,
            lines: true,
            size: (1000, 700),
            legend_headroom: 0.0,
        }
    }
}

/// Registers the font once per process; the error says which files were tried.
pub fn ensure_font() -> Result<PathBuf, String> {
    static FONT: OnceLock<Result<PathBuf, String>> = OnceLock::new();
    FONT.get_or_init(|| {
        let path = std::env::var_os(FONT_ENV)
            .map(PathBuf::from)
            .unwrap_or_else(|| PathBuf::from(DEJAVU));
        let bytes = std::fs::read(&path).map_err(|e| {
            format!(
                "no font for the plot text: {}: {e} (install fonts-dejavu-core or set {FONT_ENV})",
                path.display()
            )
        })?;
        let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
        plotters::style::register_font("sans-serif", FontStyle::Normal, bytes)
            .map_err(|_| format!("{}: not a TrueType/OpenType font", path.display()))?;
        Ok(path)
    })
    .clone()
}

/// The data range of one coordinate, padded (multiplicatively on a log axis).
fn range(values: impl Iterator<Item = f64>, scale: Scale) -> Range<f64> {
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| {
        (l.min(v), h.max(v))
    });
    let (lo, hi) = if lo.is_finite() {
        (lo, hi)
    } else {
        (1.0, 10.0)
    };
    match scale {
        Scale::Log => {
            let (lo, hi) = if hi > lo {
                (lo, hi)
            } else {
                (lo / 2.0, hi * 2.0)
            };
            let pad = (hi / lo).powf(0.05);
            lo / pad..hi * pad
        }
        Scale::Linear => {
            let pad = if hi > lo { 0.05 * (hi - lo) } else { 0.5 };
            lo - pad..hi + pad
        }
    }
}

fn usable(p: &(f64, f64), chart: &Chart) -> bool {
    let ok = |v: f64, s: Scale| v.is_finite() && (s == Scale::Linear || v > 0.0);
    ok(p.0, chart.x_scale) && ok(p.1, chart.y_scale)
}

/// Writes `series` as a PNG chart at `path` (its folder is created).
pub fn write_png(path: &Path, chart: &Chart, series: &[Series]) -> Result<(), EpivmError> {
    ensure_font().map_err(|e| EpivmError::io(path, e))?;
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| EpivmError::io(dir, e))?;
    }
    let kept: Vec<Series> = series
        .iter()
        .map(|s| {
            let usable = |points: &[(f64, f64)]| {
                let kept = points.iter().copied().filter(|p| usable(p, chart));
                kept.collect::<Vec<_>>()
            };
            Series {
                points: usable(&s.points),
                capped: usable(&s.capped),
                ..s.clone()
            }
        })
        .collect();
    let all = || kept.iter().flat_map(|s| s.points.iter().chain(&s.capped));
    let xs = range(all().map(|p| p.0), chart.x_scale);
    let mut ys = range(all().map(|p| p.1), chart.y_scale);
    ys.end = match chart.y_scale {
        Scale::Log => ys.end * (ys.end / ys.start).powf(chart.legend_headroom),
        Scale::Linear => ys.end + (ys.end - ys.start) * chart.legend_headroom,
    };
    let result = match (chart.x_scale, chart.y_scale) {
        (Scale::Linear, Scale::Linear) => draw(path, chart, &kept, xs, ys),
        (Scale::Log, Scale::Linear) => draw(path, chart, &kept, xs.log_scale(), ys),
        (Scale::Linear, Scale::Log) => draw(path, chart, &kept, xs, ys.log_scale()),
        (Scale::Log, Scale::Log) => draw(path, chart, &kept, xs.log_scale(), ys.log_scale()),
    };
    result.map_err(|e| EpivmError::io(path, e))
}

/// A short tick label: plain decimals from 0.01 to 10⁴, else scientific with one digit.
pub fn tick(v: f64) -> String {
    if v == 0.0 || (1e-2..1e4).contains(&v.abs()) {
        let text = format!("{v:.3}");
        text.trim_end_matches('0').trim_end_matches('.').to_owned()
    } else {
        format!("{v:.0e}")
    }
}

/// A distinguishable colour per series.
pub fn colour(i: usize) -> RGBColor {
    const PALETTE: [RGBColor; 8] = [
        RGBColor(31, 119, 180),
        RGBColor(214, 39, 40),
        RGBColor(44, 160, 44),
        RGBColor(255, 127, 14),
        RGBColor(148, 103, 189),
        RGBColor(140, 86, 75),
        RGBColor(227, 119, 194),
        RGBColor(23, 190, 207),
    ];
    PALETTE[i % PALETTE.len()]
}

fn draw<X, Y>(
    path: &Path,
    chart: &Chart,
    series: &[Series],
    xs: X,
    ys: Y,
) -> Result<(), Box<dyn std::error::Error>>
where
    X: AsRangedCoord<Value = f64>,
    Y: AsRangedCoord<Value = f64>,
    X::CoordDescType: ValueFormatter<f64>,
    Y::CoordDescType: ValueFormatter<f64>,
{
    let root = BitMapBackend::new(path, chart.size).into_drawing_area();
    root.fill(&WHITE)?;
    let mut ctx = ChartBuilder::on(&root)
        .caption(&chart.title, ("sans-serif", 26))
        .margin(20)
        .x_label_area_size(55)
        .y_label_area_size(85)
        .build_cartesian_2d(xs, ys)?;
    ctx.configure_mesh()
        .x_desc(chart.x_label.as_str())
        .y_desc(chart.y_label.as_str())
        .label_style(("sans-serif", 16))
        .axis_desc_style(("sans-serif", 18))
        .x_labels(8)
        .y_labels(10)
        .x_label_formatter(&|v| tick(*v))
        .y_label_formatter(&|v| tick(*v))
        .draw()?;
    for (i, s) in series.iter().enumerate() {
        if s.marker == Marker::Cross {
            ctx.draw_series(
                s.points
                    .iter()
                    .map(|&p| Cross::new(p, 7, BLACK.stroke_width(2))),
            )?
            .label(&s.label)
            .legend(|(x, y)| Cross::new((x + 10, y), 7, BLACK.stroke_width(2)));
            continue;
        }
        let style = colour(i).stroke_width(2);
        if chart.lines {
            ctx.draw_series(LineSeries::new(s.points.iter().copied(), style))?;
        }
        ctx.draw_series(
            s.points
                .iter()
                .map(|&p| Circle::new(p, 5, colour(i).filled())),
        )?
        .label(&s.label)
        .legend(move |(x, y)| Circle::new((x + 10, y), 5, colour(i).filled()));
        let cross = |&p| Cross::new(p, 7, colour(i).stroke_width(2));
        ctx.draw_series(s.capped.iter().map(cross))?;
    }
    ctx.configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .label_font(("sans-serif", 16))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()?;
    root.present()?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_short() {
        assert_eq!(tick(0.25), "0.25");
        assert_eq!(tick(100.0), "100");
        assert_eq!(tick(3e-7), "3e-7");
        assert_eq!(tick(0.0), "0");
    }

    #[test]
    fn ranges_pad_linear_and_log_axes_and_survive_single_points() {
        let r = range([1.0, 3.0].into_iter(), Scale::Linear);
        assert!((r.start - 0.9).abs() < 1e-12 && (r.end - 3.1).abs() < 1e-12);
        let r = range([1e-8, 1e-4].into_iter(), Scale::Log);
        assert!(r.start < 1e-8 && r.end > 1e-4 && r.start > 0.0);
        let r = range([2.0].into_iter(), Scale::Log);
        assert!(r.start < 2.0 && r.end > 2.0);
        let r = range(std::iter::empty(), Scale::Log);
        assert!(r.start > 0.0 && r.end > r.start);
    }

    #[test]
    fn a_log_log_chart_is_written_as_png_when_a_font_is_available() {
        if ensure_font().is_err() {
            eprintln!("skipped: no font ({DEJAVU})");
            return;
        }
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("sub/chart.png");
        let series = [
            Series::new("a", vec![(0.1, 1e-3), (1.0, 1e-6), (f64::NAN, 1.0)]),
            Series::new("b", vec![(0.5, 1e-8), (-1.0, 1.0)]),
        ];
        let chart = Chart {
            x_scale: Scale::Log,
            y_scale: Scale::Log,
            ..Chart::new("test", "wall time [s]", "error")
        };
        write_png(&path, &chart, &series).unwrap();
        let bytes = std::fs::read(&path).unwrap();
        assert_eq!(&bytes[1..4], b"PNG");
    }
}
