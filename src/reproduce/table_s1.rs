//! Table S1: pre- and post-buckling slopes of σxx(e) of the compressed plate and
//! k_Y = post/pre, from linear fits through the first three and the last four points of each Γ
//! (supplement, Fig. S3), against the paper's values. The sweep is [`super::buckling`]'s.

use std::io::Write;
use std::path::Path;

use epivm_core::error::EpivmError;

use super::buckling::{self, sigma_crit, Sweep, TABLE_S1};
use super::plots::{gamma_colour, padded_range, write_figure, Curve, Key, Line, Marks, Panel};
use super::{percent, Cell, Csv, Options};

/// Runs (or resumes) the sweep and writes table_s1.csv, table_s1.md, table_s1.png and the table.
pub fn reproduce(options: &Options) -> Result<(), EpivmError> {
    let sweep = buckling::run(options)?;
    let table = rows(&sweep);
    write_csv(&table, &options.out.join("table_s1.csv"))?;
    let markdown = markdown(&table);
    print!("{markdown}");
    let md = options.out.join("table_s1.md");
    epivm_writers::atomic::write_atomically(&md, |w| w.write_all(markdown.as_bytes()))
        .map_err(|e| EpivmError::io(&md, std::io::Error::other(e.to_string())))?;
    plot(&sweep, &options.out.join("table_s1.png"))
}

/// Γ, measured (pre, post, k_Y), the paper's (pre, post, k_Y) and Y = 3/2 (Γa + Γb).
struct TableRow {
    gamma: f64,
    measured: [f64; 3],
    paper: [f64; 3],
    young: f64,
}

fn rows(sweep: &Sweep) -> Vec<TableRow> {
    sweep
        .fits
        .iter()
        .map(|f| {
            let paper = TABLE_S1
                .iter()
                .find(|p| p.0 == f.plate.gamma)
                .map_or([f64::NAN; 3], |p| [p.1, p.2, p.3]);
            TableRow {
                gamma: f.plate.gamma,
                measured: [f.pre.1, f.post.1, f.k_y()],
                paper,
                young: f.young(),
            }
        })
        .collect()
}

fn write_csv(table: &[TableRow], path: &Path) -> Result<(), EpivmError> {
    let mut csv = Csv::new(&[
        "gamma",
        "pre_slope",
        "post_slope",
        "k_y",
        "paper_pre_slope",
        "paper_post_slope",
        "paper_k_y",
        "pre_deviation_percent",
        "post_deviation_percent",
        "k_y_deviation",
        "young_linear",
    ]);
    for r in table {
        let ([pre, post, k], [p_pre, p_post, p_k]) = (r.measured, r.paper);
        csv.push(
            [r.gamma, pre, post, k, p_pre, p_post, p_k]
                .into_iter()
                .chain([percent(pre, p_pre), percent(post, p_post), k - p_k, r.young])
                .map(Cell::Num)
                .collect(),
        );
    }
    csv.write(path)
}

fn markdown(table: &[TableRow]) -> String {
    let mut text = String::from(
        "Table S1: slopes of σxx(e) before and after buckling, k_Y = post/pre (paper in brackets)\n\n\
         | Γ | pre-buckling slope | post-buckling slope | k_Y | Y = 3/2 (Γa+Γb) |\n|---|---|---|---|---|\n",
    );
    for r in table {
        let ([pre, post, k], [p_pre, p_post, p_k]) = (r.measured, r.paper);
        text += &format!(
            "| {:.1} | {pre:.3} ({p_pre:.3}, {:+.1} %) | {post:.3} ({p_post:.3}, {:+.1} %) | {k:.3} ({p_k:.3}, {:+.3}) | {:.3} |\n",
            r.gamma,
            percent(pre, p_pre),
            percent(post, p_post),
            k - p_k,
            r.young
        );
    }
    text
}

fn plot(sweep: &Sweep, path: &Path) -> Result<(), EpivmError> {
    // Strain in percent: the shared axis formatter prints two decimals.
    let e_max = sweep
        .rows
        .iter()
        .map(|r| 100.0 * r.strain)
        .fold(0.0, f64::max)
        * 1.08;
    let y_range = padded_range(sweep.rows.iter().map(|r| r.sigma).chain([0.0]), 0.01);
    let (mut curves, mut marks, mut keys) = (Vec::new(), Vec::new(), Vec::new());
    for (i, fit) in sweep.fits.iter().enumerate() {
        let colour = gamma_colour(i);
        // Each fit line covers its side of the knee only: the pre-buckling line from e = 0 to
        // where the two lines cross, the post-buckling one from there to the largest strain
        // measured on this plate (never past the data).
        let data_max = sweep
            .rows
            .iter()
            .filter(|r| r.plate == fit.plate)
            .map(|r| 100.0 * r.strain)
            .fold(0.0, f64::max);
        let ((a0, b0), (a1, b1)) = (fit.pre, fit.post);
        let knee = (100.0 * (a1 - a0) / (b0 - b1)).clamp(0.0, data_max);
        for ((a, b), (from, to)) in [((a0, b0), (0.0, knee)), ((a1, b1), (knee, data_max))] {
            let line = vec![(from, a + b * from / 100.0), (to, a + b * to / 100.0)];
            curves.push(Curve {
                points: line,
                colour,
                line: Line::Dashed,
            });
        }
        let sc = sigma_crit(fit.plate);
        curves.push(Curve {
            points: vec![(0.0, sc), (e_max, sc)],
            colour,
            line: Line::Dotted,
        });
        let points = sweep
            .rows
            .iter()
            .filter(|r| r.plate == fit.plate)
            .map(|r| (100.0 * r.strain, r.sigma))
            .collect();
        marks.push(Marks {
            points,
            colour,
            marker: 0,
        });
        let label = format!(
            "Γ = {:.1}: slope pre {:.3}, post {:.3}",
            fit.plate.gamma, fit.pre.1, fit.post.1
        );
        keys.push((Key::Colour(colour), label));
    }
    keys.push((Key::Marker(0), "3D VM".into()));
    keys.push((
        Key::Line(Line::Dashed),
        "linear fits dσ/de before / after the knee".into(),
    ));
    keys.push((Key::Line(Line::Dotted), "σ_crit (Timoshenko)".into()));
    let panel = Panel {
        title: format!(
            "({}, {}) plate: stress–strain",
            sweep.setup.nx, sweep.setup.ny
        ),
        x_label: "compressive strain e = −εxx (%)".into(),
        y_label: "compression −σxx (scenes: σxx < 0)".into(),
        x_range: 0.0..e_max,
        y_range,
        curves,
        marks,
    };
    // One panel, 560 px: one column keeps the longer keys from running into each other.
    write_figure(path, &[panel], &keys, 1)
}
