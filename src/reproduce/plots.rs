//! Multi-panel PNG figures in the style of the paper's Figs. 2 and 3: symbols are simulations
//! (colour = Γ, marker = plate size), lines are theory (solid, dashed, dotted), with a legend
//! strip under the panels. Text uses the font [`crate::plot::ensure_font`] registers.

use std::ops::Range;
use std::path::Path;

use epivm_core::error::EpivmError;
use plotters::coord::Shift;
use plotters::prelude::*;

/// Colours of Γ = 0.7, 1.0, 1.3 (then further ones).
pub fn gamma_colour(i: usize) -> RGBColor {
    [
        RGBColor(31, 119, 180),
        RGBColor(44, 160, 44),
        RGBColor(214, 39, 40),
        RGBColor(148, 103, 189),
    ][i % 4]
}

/// Line styles of the theory curves.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Line {
    Solid,
    Dashed,
    Dotted,
    /// A wide pale band drawn beneath every other curve: a curve that runs on top of another
    /// one (within a line width) stays visible as the band's edges around it.
    Band,
}

/// A theory curve.
pub struct Curve {
    pub points: Vec<(f64, f64)>,
    pub colour: RGBColor,
    pub line: Line,
}

/// Simulation points of one Γ and plate size; `marker` 0 circle, 1 triangle, 2 square, 3 cross.
pub struct Marks {
    pub points: Vec<(f64, f64)>,
    pub colour: RGBColor,
    pub marker: usize,
}

/// One panel: axes, curves and points.
pub struct Panel {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub x_range: Range<f64>,
    pub y_range: Range<f64>,
    pub curves: Vec<Curve>,
    pub marks: Vec<Marks>,
}

/// A legend entry: a colour swatch, a marker, or a line style, with its text.
pub enum Key {
    Colour(RGBColor),
    Marker(usize),
    Line(Line),
}

/// y range of the finite values, padded by 8 % (at least ±`min_half_width` around the middle).
pub fn padded_range(values: impl Iterator<Item = f64>, min_half_width: f64) -> Range<f64> {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| {
            (l.min(v), h.max(v))
        });
    if !lo.is_finite() {
        return -1.0..1.0;
    }
    let (mid, half) = (
        0.5 * (lo + hi),
        (0.5 * (hi - lo) * 1.08).max(min_half_width),
    );
    mid - half..mid + half
}

type Area<'a> = DrawingArea<BitMapBackend<'a>, Shift>;
type Result<T> = std::result::Result<T, Box<dyn std::error::Error>>;

fn draw_marker<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    at: (i32, i32),
    marker: usize,
    colour: RGBColor,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let style = colour.filled();
    match marker % 4 {
        0 => area.draw(&Circle::new(at, 5, style))?,
        1 => area.draw(&TriangleMarker::new(at, 7, style))?,
        2 => area.draw(&Rectangle::new(
            [(at.0 - 5, at.1 - 5), (at.0 + 5, at.1 + 5)],
            style,
        ))?,
        _ => area.draw(&Cross::new(at, 6, colour.stroke_width(2)))?,
    }
    Ok(())
}

fn line_style(colour: RGBColor) -> ShapeStyle {
    colour.stroke_width(2)
}

fn band_style(colour: RGBColor) -> ShapeStyle {
    colour.mix(0.3).stroke_width(9)
}

fn draw_panel(area: &Area, panel: &Panel) -> Result<()> {
    let mut chart = ChartBuilder::on(area)
        .caption(&panel.title, ("sans-serif", 22))
        .margin(14)
        .x_label_area_size(50)
        .y_label_area_size(70)
        .build_cartesian_2d(panel.x_range.clone(), panel.y_range.clone())?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc(panel.x_label.as_str())
        .y_desc(panel.y_label.as_str())
        .label_style(("sans-serif", 15))
        .axis_desc_style(("sans-serif", 18))
        .x_label_formatter(&|v| format!("{v:.2}"))
        .y_label_formatter(&|v| format!("{v:.2}"))
        .draw()?;
    // Bands first: they lie beneath the lines and the points.
    let (bands, lines): (Vec<&Curve>, Vec<&Curve>) =
        panel.curves.iter().partition(|c| c.line == Line::Band);
    for curve in bands.into_iter().chain(lines) {
        let points = curve.points.iter().copied().filter(|p| p.1.is_finite());
        let style = line_style(curve.colour);
        match curve.line {
            Line::Band => chart
                .draw_series(LineSeries::new(points, band_style(curve.colour)))
                .map(|_| ())?,
            Line::Solid => chart
                .draw_series(LineSeries::new(points, style))
                .map(|_| ())?,
            Line::Dashed => chart
                .draw_series(DashedLineSeries::new(points, 9, 6, style))
                .map(|_| ())?,
            Line::Dotted => chart
                .draw_series(DashedLineSeries::new(points, 2, 5, style))
                .map(|_| ())?,
        }
    }
    for marks in &panel.marks {
        let inside = |p: &&(f64, f64)| panel.x_range.contains(&p.0) && panel.y_range.contains(&p.1);
        let points = marks.points.iter().filter(inside).copied();
        let style = marks.colour.filled();
        match marks.marker % 4 {
            0 => chart.draw_series(points.map(|p| Circle::new(p, 5, style)))?,
            1 => chart.draw_series(points.map(|p| TriangleMarker::new(p, 7, style)))?,
            2 => chart.draw_series(
                points.map(|p| EmptyElement::at(p) + Rectangle::new([(-5, -5), (5, 5)], style)),
            )?,
            _ => {
                chart.draw_series(points.map(|p| Cross::new(p, 6, marks.colour.stroke_width(2))))?
            }
        };
    }
    Ok(())
}

fn draw_legend(area: &Area, keys: &[(Key, String)], columns: usize, panels: usize) -> Result<()> {
    let (width, _) = area.dim_in_pixel();
    let column_width = (width as usize / columns.max(1)) as i32;
    let font = ("sans-serif", 16).into_font().color(&BLACK);
    // A rule and a heading: the legend is every panel's, not the one above it.
    area.draw(&PathElement::new(
        vec![(10, 2), (width as i32 - 10, 2)],
        BLACK.stroke_width(1),
    ))?;
    let heading = if panels > 1 {
        "key (all panels):"
    } else {
        "key:"
    };
    area.draw(&Text::new(heading, (20, 8), font.clone()))?;
    for (i, (key, text)) in keys.iter().enumerate() {
        let (x, y) = (
            20 + column_width * (i % columns) as i32,
            42 + 26 * (i / columns) as i32,
        );
        match key {
            Key::Colour(c) => {
                area.draw(&Rectangle::new([(x, y - 6), (x + 28, y + 6)], c.filled()))?
            }
            Key::Marker(m) => draw_marker(area, (x + 14, y), *m, BLACK)?,
            Key::Line(Line::Band) => area.draw(&PathElement::new(
                vec![(x, y), (x + 30, y)],
                band_style(BLACK),
            ))?,
            Key::Line(l) => {
                let segments: Vec<(i32, i32)> = match l {
                    Line::Solid => vec![(0, 30)],
                    Line::Dashed => vec![(0, 9), (15, 24)],
                    Line::Dotted => vec![(0, 2), (7, 9), (14, 16), (21, 23), (28, 30)],
                    Line::Band => unreachable!("drawn above"),
                };
                for (a, b) in segments {
                    area.draw(&PathElement::new(
                        vec![(x + a, y), (x + b, y)],
                        line_style(BLACK),
                    ))?;
                }
            }
        }
        area.draw(&Text::new(text.as_str(), (x + 38, y - 9), font.clone()))?;
    }
    Ok(())
}

/// Writes the panels side by side with the legend (in `columns` columns) below them.
pub fn write_figure(
    path: &Path,
    panels: &[Panel],
    keys: &[(Key, String)],
    columns: usize,
) -> std::result::Result<(), EpivmError> {
    crate::plot::ensure_font().map_err(|e| EpivmError::io(path, e))?;
    let rows = keys.len().div_ceil(columns.max(1)) as u32;
    let (panel_w, panel_h, legend_h) = (560u32, 480u32, 46 + 26 * rows);
    let size = (panel_w * panels.len().max(1) as u32, panel_h + legend_h);
    let draw = || -> Result<()> {
        let root = BitMapBackend::new(path, size).into_drawing_area();
        root.fill(&WHITE)?;
        let (top, bottom) = root.split_vertically(panel_h);
        for (area, panel) in top
            .split_evenly((1, panels.len().max(1)))
            .iter()
            .zip(panels)
        {
            draw_panel(area, panel)?;
        }
        draw_legend(&bottom, keys, columns, panels.len())?;
        root.present()?;
        Ok(())
    };
    draw().map_err(|e| EpivmError::io(path, e))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_two_panel_figure_is_a_png() {
        assert_eq!(padded_range([1.0, 1.0].into_iter(), 0.5), 0.5..1.5);
        if crate::plot::ensure_font().is_err() {
            eprintln!("skipped: no font");
            return;
        }
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("f.png");
        let panel = |line| Panel {
            title: "t".into(),
            x_label: "x".into(),
            y_label: "y".into(),
            x_range: 0.0..1.0,
            y_range: 0.0..2.0,
            curves: vec![Curve {
                points: vec![(0.0, 1.0), (1.0, 1.5)],
                colour: gamma_colour(0),
                line,
            }],
            marks: vec![Marks {
                points: vec![(0.5, 1.2), (f64::NAN, 1.0), (3.0, 1.0)],
                colour: gamma_colour(1),
                marker: 1,
            }],
        };
        let keys = [
            (Key::Colour(gamma_colour(0)), "Γ = 0.7".to_owned()),
            (Key::Marker(2), "(10, 10)".to_owned()),
            (Key::Line(Line::Dotted), "theory".to_owned()),
        ];
        write_figure(&path, &[panel(Line::Dashed), panel(Line::Dotted)], &keys, 2).unwrap();
        assert_eq!(&std::fs::read(&path).unwrap()[1..4], b"PNG");
    }
}
