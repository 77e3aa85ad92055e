//! Figures as SVG, styled like the paper's: (a) failure rate against cumulative steps on log-log
//! axes, one colour per L, a circle at each L's best point, markers at the threshold step counts;
//! (b) time-thresholded failure rates per L with SEM error bars and significance markers,
//! detrimental points in red; the comparison with the paper's Table 3 as a grid of cells
//! coloured by agreement. The SVG backend needs no system fonts.

use crate::conclusions::Learned;
use crate::paper::{Agreement, PaperComparison, ours_text, paper_text};
use crate::table_order::first_appearance;
use feedfreq_stats::MeanCurve;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::Path;

/// One L's mean curve on a figure.
#[derive(Debug)]
pub struct CurveSeries<'a> {
    /// The L (or schedule) label, for the legend.
    pub label: &'a str,
    /// Its mean curve.
    pub curve: &'a MeanCurve,
}

/// One threshold's points on a thresholded figure: per L, mean ± SEM (fractions) and, for every
/// L but the baseline, the p-value and whether it is detrimental.
#[derive(Debug)]
pub struct ThresholdSeries {
    /// The threshold's label.
    pub label: String,
    /// Per L, the mean thresholded failure rate.
    pub mean: Vec<f64>,
    /// Per L, its standard error.
    pub sem: Vec<f64>,
    /// `None` for the baseline.
    pub significance: Vec<Option<(f64, bool)>>,
}

type PlotResult = Result<(), String>;

/// 1, 2 and 5 times each power of ten from `low` up to 1: labels in every decade of a log axis.
fn log_ticks(low: f64) -> Vec<f64> {
    let mut ticks = Vec::new();
    let mut decade = 10f64.powi(low.log10().floor() as i32);
    while decade <= 1.0 {
        for m in [1.0, 2.0, 5.0] {
            let v: f64 = format!("{:.2e}", m * decade).parse().expect("a number");
            if (low..=1.0).contains(&v) {
                ticks.push(v);
            }
        }
        decade *= 10.0;
    }
    ticks
}

/// A log-axis tick to three significant digits, without the float noise of the tick positions
/// (`0.6`, not `0.6000000000000001`).
fn tick_label(y: f64) -> String {
    let rounded: f64 = format!("{y:.2e}").parse().unwrap_or(y);
    format!("{rounded}")
}

/// Label of a categorical x axis at integer positions 0, 1, …; nothing between them.
fn category_label(labels: &[String], x: f64) -> String {
    let i = x.round();
    if (x - i).abs() < 1e-6 && i >= 0.0 && (i as usize) < labels.len() {
        labels[i as usize].clone()
    } else {
        String::new()
    }
}

fn err<E: std::fmt::Display>(path: &Path) -> impl Fn(E) -> String + '_ {
    move |e| format!("{}: {e}", path.display())
}

/// The legend box every figure uses.
fn legend<'a: 'b, 'b, X: Ranged, Y: Ranged>(
    chart: &mut ChartContext<'b, SVGBackend<'a>, Cartesian2d<X, Y>>,
    position: SeriesLabelPosition,
) -> Result<(), DrawingAreaErrorKind<std::io::Error>> {
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(position)
        .draw()
}

/// Width of the legend column beside a thresholded figure's plot (pixels).
const LEGEND_COLUMN: u32 = 110;

/// A legend drawn in its own column beside the plot, one line and label per series, so that
/// it can never cover a point (the thresholded figure's points and stars reach every corner
/// of the plot: KUKA 7 DoF's high L sit at the upper right, its low L at the lower left).
fn legend_column(
    area: &DrawingArea<SVGBackend<'_>, plotters::coord::Shift>,
    entries: &[(String, RGBAColor)],
    top: i32,
) -> Result<(), DrawingAreaErrorKind<std::io::Error>> {
    let font =
        TextStyle::from(("sans-serif", 14).into_font()).pos(Pos::new(HPos::Left, VPos::Center));
    for (i, (label, c)) in entries.iter().enumerate() {
        let y = top + 22 * i as i32;
        area.draw(&PathElement::new(vec![(8, y), (32, y)], c.stroke_width(2)))?;
        area.draw(&Text::new(label.clone(), (40, y), font.clone()))?;
    }
    Ok(())
}

/// Colours of the schedules that are not a fixed L, in the order they appear: none of them on
/// the blue-to-red colour bar of the fixed L.
const SCHEDULE_COLOURS: [RGBColor; 5] = [
    RGBColor(0, 0, 0),
    RGBColor(0, 150, 60),
    RGBColor(230, 140, 0),
    RGBColor(0, 160, 190),
    RGBColor(200, 0, 200),
];

/// Whether a curve's label is a fixed L (`0.5`) rather than a named schedule.
fn is_fixed_l(label: &str) -> bool {
    label.parse::<f64>().is_ok()
}

/// Lowest failure rate shown on log axes; a zero failure rate is drawn at the axis bottom.
const FLOOR: f64 = 1e-3;

fn colour(i: usize, n: usize) -> RGBColor {
    // Blue (low L) to red (high L), as the paper's colour bar.
    let t = if n > 1 {
        i as f64 / (n - 1) as f64
    } else {
        0.0
    };
    let lerp = |a: f64, b: f64| (a + (b - a) * t).round() as u8;
    RGBColor(lerp(30.0, 220.0), lerp(80.0, 40.0), lerp(200.0, 40.0))
}

/// (a) Failure-rate evolution, log-log; `markers` are threshold step counts (drawn as arrows
/// down from the top of the plot, as in the paper's figures).
pub fn evolution(
    path: &Path,
    title: &str,
    x_title: &str,
    series: &[CurveSeries<'_>],
    markers: &[(String, f64)],
) -> PlotResult {
    let e = err(path);
    let root = SVGBackend::new(path, (900, 600)).into_drawing_area();
    root.fill(&WHITE).map_err(&e)?;
    let xs = series
        .iter()
        .flat_map(|s| s.curve.steps.iter().copied())
        .filter(|x| *x > 0.0);
    let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);
    for x in xs {
        lo = lo.min(x);
        hi = hi.max(x);
    }
    if !lo.is_finite() {
        return Err(format!("{}: no points to plot", path.display()));
    }
    let lowest = series
        .iter()
        .flat_map(|s| s.curve.mean.iter().copied())
        .fold(1.0f64, f64::min);
    let y_lo = (lowest * 0.5).clamp(FLOOR, 0.5);
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 22))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(60)
        .build_cartesian_2d(
            (lo * 0.8..hi * 1.25).log_scale(),
            (y_lo..1.0).log_scale().with_key_points(log_ticks(y_lo)),
        )
        .map_err(&e)?;
    chart
        .configure_mesh()
        .x_desc(x_title)
        .y_desc("failure rate (test set)")
        .x_labels(6)
        .x_label_formatter(&|x| format!("{x:.0}"))
        .y_label_formatter(&|y| tick_label(*y))
        .draw()
        .map_err(&e)?;
    // Fixed L take the paper's colour bar (the same colours as in a grid of fixed L only);
    // named schedules (adaptive, proficiency, ...) stand apart in colours of their own, drawn
    // thicker, labelled by name.
    let fixed = series.iter().filter(|s| is_fixed_l(s.label)).count();
    let (mut next_fixed, mut next_named) = (0, 0);
    for s in series {
        let (c, width, label) = if is_fixed_l(s.label) {
            next_fixed += 1;
            (
                colour(next_fixed - 1, fixed).to_rgba(),
                2,
                format!("L = {}", s.label),
            )
        } else {
            next_named += 1;
            let c = SCHEDULE_COLOURS[(next_named - 1) % SCHEDULE_COLOURS.len()];
            (c.to_rgba(), 3, s.label.to_owned())
        };
        let points: Vec<(f64, f64)> = s
            .curve
            .steps
            .iter()
            .zip(&s.curve.mean)
            .filter(|(x, _)| **x > 0.0)
            .map(|(&x, &y)| (x, y.max(y_lo)))
            .collect();
        chart
            .draw_series(LineSeries::new(
                points.iter().copied(),
                c.stroke_width(width),
            ))
            .map_err(&e)?
            .label(label)
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(width))
            });
        if let Some(best) = points.iter().copied().min_by(|a, b| a.1.total_cmp(&b.1)) {
            chart
                .draw_series(std::iter::once(Circle::new(best, 6, c.stroke_width(2))))
                .map_err(&e)?;
        }
    }
    for (label, x) in markers {
        if *x <= 0.0 {
            continue;
        }
        // An arrow down from the top edge, its label beside the tip.
        chart
            .draw_series(std::iter::once(PathElement::new(
                vec![(*x, 1.0), (*x, 0.6)],
                BLACK.stroke_width(2),
            )))
            .map_err(&e)?;
        chart
            .draw_series(std::iter::once(
                EmptyElement::at((*x, 0.6))
                    + Polygon::new(vec![(-5, -10), (5, -10), (0, 0)], BLACK.filled())
                    + Text::new(format!("{label}%"), (7, -12), ("sans-serif", 13)),
            ))
            .map_err(&e)?;
    }
    legend(&mut chart, SeriesLabelPosition::LowerLeft).map_err(&e)?;
    root.present().map_err(&e)
}

/// (b) Time-thresholded failure rates (percent) per L, one line per threshold, SEM error bars,
/// ◆ p < 0.05 and ★ p < 0.001 against the baseline, detrimental markers in red.
pub fn thresholded(
    path: &Path,
    title: &str,
    labels: &[String],
    series: &[ThresholdSeries],
) -> PlotResult {
    let e = err(path);
    let root = SVGBackend::new(path, (900 + LEGEND_COLUMN, 600)).into_drawing_area();
    root.fill(&WHITE).map_err(&e)?;
    let (plot_area, legend_area) = root.split_horizontally(900);
    let top = series
        .iter()
        .flat_map(|s| s.mean.iter().zip(&s.sem).map(|(m, e)| m + e))
        .fold(0.0f64, f64::max)
        * 100.0;
    let n = labels.len();
    let mut chart = ChartBuilder::on(&plot_area)
        .caption(title, ("sans-serif", 22))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(60)
        .build_cartesian_2d(-0.5f64..n as f64 - 0.5, 0.0f64..(top * 1.15).max(1.0))
        .map_err(&e)?;
    chart
        .configure_mesh()
        .x_desc("ask likelihood L")
        .y_desc("best failure rate up to the threshold's step count (%)")
        .x_labels(n)
        .x_label_formatter(&|x| category_label(labels, *x))
        .draw()
        .map_err(&e)?;
    let k = series.len();
    let mut entries = Vec::with_capacity(k);
    for (j, s) in series.iter().enumerate() {
        let c = Palette99::pick(j).to_rgba();
        let pts: Vec<(f64, f64)> = s
            .mean
            .iter()
            .enumerate()
            .map(|(i, m)| (i as f64, m * 100.0))
            .collect();
        chart
            .draw_series(LineSeries::new(pts.iter().copied(), c.stroke_width(2)))
            .map_err(&e)?;
        let label = if s.label == "best" {
            "best".to_owned()
        } else {
            format!("{} %", s.label)
        };
        entries.push((label, c));
        chart
            .draw_series(s.mean.iter().zip(&s.sem).enumerate().map(|(i, (m, se))| {
                ErrorBar::new_vertical(
                    i as f64,
                    (m - se) * 100.0,
                    m * 100.0,
                    (m + se) * 100.0,
                    c.stroke_width(1),
                    8,
                )
            }))
            .map_err(&e)?;
        for (i, sig) in s.significance.iter().enumerate() {
            if let Some((p, detrimental)) = *sig
                && p < 0.05
            {
                let glyph = if p < 0.001 { "★" } else { "◆" };
                let colour = if detrimental { RED } else { BLACK };
                let dx = (j as f64 - (k as f64 - 1.0) / 2.0) * 0.06;
                let y = (s.mean[i] + s.sem[i]) * 100.0 + top * 0.03;
                chart
                    .draw_series(std::iter::once(Text::new(
                        glyph.to_string(),
                        (i as f64 + dx, y),
                        ("sans-serif", 14).into_font().color(&colour),
                    )))
                    .map_err(&e)?;
            }
        }
    }
    legend_column(&legend_area, &entries, 60).map_err(&e)?;
    root.present().map_err(&e)
}

/// One condition's line on the task-complexity figure.
#[derive(Debug)]
pub struct ComplexitySeries {
    /// The condition.
    pub condition: String,
    /// Failure rate relative to L = 0, per L.
    pub relative: Vec<f64>,
    /// Index of the condition's best L in the learning experiments (filled circle).
    pub best: Option<usize>,
    /// Indices of its significantly detrimental L (red crosses).
    pub detrimental: Vec<usize>,
}

/// Relative task complexity against L, one line per condition.
pub fn complexity(path: &Path, labels: &[String], series: &[ComplexitySeries]) -> PlotResult {
    let e = err(path);
    let root = SVGBackend::new(path, (900, 600)).into_drawing_area();
    root.fill(&WHITE).map_err(&e)?;
    let n = labels.len();
    let top = series
        .iter()
        .flat_map(|s| s.relative.iter().copied())
        .fold(1.0f64, f64::max);
    let mut chart = ChartBuilder::on(&root)
        .caption(
            "Relative task complexity (untrained agents, no updates)",
            ("sans-serif", 22),
        )
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(60)
        .build_cartesian_2d(-0.5f64..n as f64 - 0.5, 0.0f64..top * 1.1)
        .map_err(&e)?;
    chart
        .configure_mesh()
        .x_desc("ask likelihood L")
        .y_desc("training-set failure rate relative to L = 0")
        .x_labels(n)
        .x_label_formatter(&|x| category_label(labels, *x))
        .draw()
        .map_err(&e)?;
    for (j, s) in series.iter().enumerate() {
        let c = Palette99::pick(j).to_rgba();
        let pts: Vec<(f64, f64)> = s
            .relative
            .iter()
            .enumerate()
            .map(|(i, &v)| (i as f64, v))
            .collect();
        chart
            .draw_series(LineSeries::new(pts.iter().copied(), c.stroke_width(2)))
            .map_err(&e)?
            .label(s.condition.clone())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2)));
        if let Some(b) = s.best {
            chart
                .draw_series(std::iter::once(Circle::new(pts[b], 7, c.filled())))
                .map_err(&e)?;
        }
        chart
            .draw_series(
                s.detrimental
                    .iter()
                    .map(|&d| Cross::new(pts[d], 7, RED.stroke_width(3))),
            )
            .map_err(&e)?;
    }
    legend(&mut chart, SeriesLabelPosition::LowerLeft).map_err(&e)?;
    root.present().map_err(&e)
}

/// One condition's points on a scatter across hyperparameter sets.
#[derive(Debug)]
pub struct ScatterSeries {
    /// The condition, for the legend.
    pub label: String,
    /// `(x, y)` per set.
    pub points: Vec<(f64, f64)>,
    /// Indices into `points` drawn as filled (e.g. sets with a diverged agent).
    pub marked: Vec<usize>,
}

/// A scatter, one colour per series, marked points filled, the others hollow; linear axes
/// from 0 (or the lowest value) to a little above the highest.
pub fn scatter(
    path: &Path,
    title: &str,
    x_desc: &str,
    y_desc: &str,
    marked_desc: &str,
    series: &[ScatterSeries],
) -> PlotResult {
    let e = err(path);
    let root = SVGBackend::new(path, (900, 600)).into_drawing_area();
    root.fill(&WHITE).map_err(&e)?;
    let all = || series.iter().flat_map(|s| s.points.iter().copied());
    let span = |v: &mut dyn Iterator<Item = f64>| {
        let (lo, hi) = v.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
            (a.min(x), b.max(x))
        });
        let (lo, hi) = if lo.is_finite() {
            (lo.min(0.0), hi)
        } else {
            (0.0, 1.0)
        };
        (
            lo,
            if hi > lo {
                hi + 0.05 * (hi - lo)
            } else {
                lo + 1.0
            },
        )
    };
    let (x0, x1) = span(&mut all().map(|p| p.0));
    let (y0, y1) = span(&mut all().map(|p| p.1));
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 20))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(60)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(&e)?;
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc(y_desc)
        .draw()
        .map_err(&e)?;
    for (j, s) in series.iter().enumerate() {
        let c = Palette99::pick(j).to_rgba();
        chart
            .draw_series(s.points.iter().enumerate().map(|(i, &p)| {
                let style = if s.marked.contains(&i) {
                    c.filled()
                } else {
                    c.stroke_width(2)
                };
                Circle::new(p, 5, style)
            }))
            .map_err(&e)?
            .label(format!("{} (filled: {marked_desc})", s.label))
            .legend(move |(x, y)| Circle::new((x + 10, y), 5, c.filled()));
    }
    legend(&mut chart, SeriesLabelPosition::UpperRight).map_err(&e)?;
    root.present().map_err(&e)
}

fn agreement_colour(a: Agreement) -> RGBColor {
    match a {
        Agreement::SameSign => RGBColor(76, 175, 80),
        Agreement::NeitherSignificant => RGBColor(200, 230, 201),
        Agreement::OnlyPaper => RGBColor(255, 204, 128),
        Agreement::OnlyOurs => RGBColor(144, 202, 249),
        Agreement::OppositeSign => RGBColor(229, 57, 53),
        Agreement::NotReached => RGBColor(210, 210, 210),
    }
}

/// The comparison with the paper's Table 3 as a grid: one row per condition and threshold, one
/// column per L, each cell coloured by its [`Agreement`] and holding our effect (top) and the
/// paper's (bottom), as in `<spec>-vs-paper.md`.
pub fn agreement(path: &Path, title: &str, comparison: &PaperComparison) -> PlotResult {
    const LABEL_W: i32 = 130;
    const CELL_W: i32 = 92;
    const CELL_H: i32 = 38;
    const TOP: i32 = 70;
    const LEGEND_H: i32 = 60;
    const GAP: i32 = 8; // between conditions
    let columns: Vec<&str> = comparison.rows[0]
        .cells
        .iter()
        .map(|c| c.label.as_str())
        .collect();
    let conditions = comparison.counts().len() as i32;
    let n_rows = comparison.rows.len() as i32;
    // Wide enough for the subtitle and the legend when only a few L are compared.
    let width = (20 + LABEL_W + CELL_W * columns.len() as i32).max(800);
    let height = TOP + n_rows * CELL_H + (conditions - 1) * GAP + LEGEND_H;
    let e = err(path);
    let root = SVGBackend::new(path, (width as u32, height as u32)).into_drawing_area();
    root.fill(&WHITE).map_err(&e)?;
    let centred = |size: u32| {
        TextStyle::from(("sans-serif", size).into_font()).pos(Pos::new(HPos::Center, VPos::Center))
    };
    let left = |size: u32| {
        TextStyle::from(("sans-serif", size).into_font()).pos(Pos::new(HPos::Left, VPos::Center))
    };
    root.draw(&Text::new(title.to_owned(), (width / 2, 16), centred(18)))
        .map_err(&e)?;
    root.draw(&Text::new(
        "each cell: ours (top) / the paper's (bottom), difference of means against L = 0 in points; ◆ p < 0.05, ★ p < 0.001".to_owned(),
        (width / 2, 36),
        centred(12),
    ))
    .map_err(&e)?;
    let x0 = 10 + LABEL_W;
    for (j, c) in columns.iter().enumerate() {
        let x = x0 + j as i32 * CELL_W + CELL_W / 2;
        root.draw(&Text::new(format!("L = {c}"), (x, TOP - 12), centred(13)))
            .map_err(&e)?;
    }
    let mut y = TOP;
    let mut previous: Option<&str> = None;
    for row in &comparison.rows {
        if previous.is_some_and(|p| p != row.condition) {
            y += GAP;
        }
        previous = Some(&row.condition);
        let threshold = match row.threshold.label().as_str() {
            "best" => "best".to_owned(),
            t => format!("{t} %"),
        };
        root.draw(&Text::new(
            format!("{}  {threshold}", row.condition),
            (10, y + CELL_H / 2),
            left(14),
        ))
        .map_err(&e)?;
        for (j, cell) in row.cells.iter().enumerate() {
            let x = x0 + j as i32 * CELL_W;
            root.draw(&Rectangle::new(
                [(x, y), (x + CELL_W, y + CELL_H)],
                agreement_colour(cell.agreement).filled(),
            ))
            .map_err(&e)?;
            root.draw(&Rectangle::new(
                [(x, y), (x + CELL_W, y + CELL_H)],
                WHITE.stroke_width(1),
            ))
            .map_err(&e)?;
            let ours = cell.ours.as_ref().map_or("not reached".into(), ours_text);
            root.draw(&Text::new(ours, (x + CELL_W / 2, y + 12), centred(12)))
                .map_err(&e)?;
            root.draw(&Text::new(
                paper_text(cell.paper),
                (x + CELL_W / 2, y + CELL_H - 11),
                centred(12),
            ))
            .map_err(&e)?;
        }
        y += CELL_H;
    }
    agreement_legend(&root, y + 14, width).map_err(&e)?;
    root.present().map_err(&e)
}

/// The six [`Agreement`] categories as swatches, three per line, from `top`.
fn agreement_legend(
    root: &DrawingArea<SVGBackend<'_>, plotters::coord::Shift>,
    top: i32,
    width: i32,
) -> Result<(), DrawingAreaErrorKind<std::io::Error>> {
    let font =
        TextStyle::from(("sans-serif", 12).into_font()).pos(Pos::new(HPos::Left, VPos::Center));
    for (k, a) in Agreement::ALL.iter().enumerate() {
        let x = 10 + (k as i32 % 3) * ((width - 20) / 3);
        let ly = top + (k as i32 / 3) * 22;
        root.draw(&Rectangle::new(
            [(x, ly - 7), (x + 14, ly + 7)],
            agreement_colour(*a).filled(),
        ))?;
        root.draw(&Text::new(a.title().to_owned(), (x + 20, ly), font.clone()))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn agreement_grid_has_a_coloured_cell_per_compared_cell() {
        use crate::paper::{ComparedCell, ComparedRow, PaperCell};
        use feedfreq_stats::effect_table::Cell;
        use feedfreq_stats::threshold::Threshold;
        let ours = |effect_pp: f64, p_value: f64| Cell {
            label: "0.5".into(),
            effect_pp,
            p_value,
        };
        let compared = |ours: Option<Cell>, paper: Option<f64>| {
            let paper = paper.map(|effect_pp| PaperCell {
                effect_pp,
                level: crate::paper::Level::Highly,
            });
            ComparedCell {
                label: "0.5".into(),
                agreement: Agreement::of(ours.as_ref(), paper),
                ours,
                paper,
            }
        };
        let comparison = PaperComparison {
            rows: vec![
                ComparedRow {
                    condition: "nao2".into(),
                    threshold: Threshold::Rate(0.1),
                    cells: vec![compared(Some(ours(-20.0, 1e-4)), Some(-21.43))],
                },
                ComparedRow {
                    condition: "kuka2".into(),
                    threshold: Threshold::Best,
                    cells: vec![compared(Some(ours(2.5, 1e-4)), Some(-4.0))],
                },
                ComparedRow {
                    condition: "kuka2".into(),
                    threshold: Threshold::Rate(0.2),
                    cells: vec![compared(None, None)],
                },
            ],
        };
        let path =
            std::env::temp_dir().join(format!("feedfreq-agreement-{}.svg", std::process::id()));
        agreement(&path, "test", &comparison).unwrap();
        let svg = std::fs::read_to_string(&path).unwrap();
        std::fs::remove_file(&path).unwrap();
        // Background, a fill and a border per cell, a swatch per agreement category.
        assert_eq!(
            svg.matches("<rect").count(),
            1 + 2 * 3 + Agreement::ALL.len()
        );
        let fill = |a: Agreement| {
            let RGBColor(r, g, b) = agreement_colour(a);
            format!("fill=\"#{r:02X}{g:02X}{b:02X}\"")
        };
        // Each category's colour appears once in the legend, and once more per cell of it.
        assert_eq!(svg.matches(&fill(Agreement::SameSign)).count(), 2);
        assert_eq!(svg.matches(&fill(Agreement::OppositeSign)).count(), 2);
        assert_eq!(svg.matches(&fill(Agreement::NotReached)).count(), 2);
        assert_eq!(svg.matches(&fill(Agreement::OnlyOurs)).count(), 1);
        for text in [
            "nao2  10 %",
            "kuka2  best",
            "kuka2  20 %",
            "-20.00★",
            "+2.50★",
            "-4.00★",
            "not reached",
        ] {
            assert!(svg.contains(text), "{text} missing");
        }
    }

    #[test]
    fn sets_overview_has_a_bar_per_category_and_the_learners_counts() {
        // (agents, stuck, diverged after learning)
        let d = |agents: usize, stuck, diverged| SetDivergence {
            learned: Learned {
                agents: agents - stuck,
                diverged,
            },
            stuck,
        };
        let rows = [
            SetOverview {
                condition: "kuka2".into(),
                label: "kuka2@trial50".into(),
                agreement: Some([3, 15, 12, 11, 9, 0]),
                baseline: d(20, 2, 8),
                highest: d(20, 14, 0),
            },
            SetOverview {
                condition: "nao2".into(),
                label: "nao2@s2-trial40".into(),
                agreement: None,
                baseline: d(20, 0, 15),
                highest: d(20, 19, 1),
            },
        ];
        let path =
            std::env::temp_dir().join(format!("feedfreq-overview-{}.svg", std::process::id()));
        sets_overview(&path, "test", "0", "0.99", &rows).unwrap();
        let svg = std::fs::read_to_string(&path).unwrap();
        std::fs::remove_file(&path).unwrap();
        // Background; five non-empty categories; per set two share bars on their grey ground;
        // the legend's six swatches.
        assert_eq!(svg.matches("<rect").count(), 1 + 5 + 2 * 2 * 2 + 6);
        for text in [
            "kuka2@trial50",
            "8 of 18 (2 stuck)",
            "0 of 6 (14 stuck)",
            "15 of 20",
            "1 of 1 (19 stuck)",
            "not compared",
            "L = 0.99 (light)",
        ] {
            assert!(svg.contains(text), "{text} missing");
        }
        // The 15 cells neither significant take 15 of 50 of the bar's 420 pixels.
        assert!(svg.contains("width=\"126\""), "{svg}");
    }

    #[test]
    fn thresholded_legend_sits_beside_the_plot() {
        // Points in every corner, as KUKA 7 DoF has them: no legend position inside the plot
        // would be free, so the labels must lie right of the plot's 900 pixels.
        let labels: Vec<String> = ["0", "0.5", "0.99"].map(String::from).into();
        let series = ["50", "10", "best"].map(|label| ThresholdSeries {
            label: label.into(),
            mean: vec![0.05, 0.5, 0.9],
            sem: vec![0.01, 0.02, 0.05],
            significance: vec![None, Some((1e-4, false)), Some((0.01, true))],
        });
        let path =
            std::env::temp_dir().join(format!("feedfreq-thresholded-{}.svg", std::process::id()));
        thresholded(&path, "test", &labels, &series).unwrap();
        let svg = std::fs::read_to_string(&path).unwrap();
        std::fs::remove_file(&path).unwrap();
        for label in ["50 %", "10 %", "best"] {
            let x = text_x(&svg, label);
            assert!(x > 900.0, "{label} at x = {x}, inside the plot");
        }
    }

    /// The x coordinate of the SVG text element that reads `label`.
    fn text_x(svg: &str, label: &str) -> f64 {
        let tags = text_tags(svg, label);
        attr(
            tags.first().unwrap_or_else(|| panic!("{label} missing")),
            "x",
        )
    }

    #[test]
    fn teacher_labels_have_room_and_the_legend_sits_beside_the_plot() {
        // A budget sweep: nine labels of up to 20 characters.
        let teachers: Vec<String> =
            ["ideal".to_owned()]
                .into_iter()
                .chain(["corrections", "consultations"].iter().flat_map(|kind| {
                    ["100", "1000", "10000", "100000"].map(|b| format!("{kind}-{b}"))
                }))
                .collect();
        let series: Vec<TeacherSeries> = ["0.5", "0.99"]
            .map(|label| TeacherSeries {
                label: label.into(),
                points: (0..teachers.len())
                    .map(|i| Some((i as f64 - 4.0, i % 2 == 0)))
                    .collect(),
            })
            .into();
        let path =
            std::env::temp_dir().join(format!("feedfreq-teachers-{}.svg", std::process::id()));
        effect_by_teacher(&path, "test", &teachers, &series).unwrap();
        let svg = std::fs::read_to_string(&path).unwrap();
        std::fs::remove_file(&path).unwrap();
        // Neighbouring labels are centred at least 6.5 pixels per character of the longer
        // one apart (about what a 12-pixel sans-serif character takes, plus a gap).
        let xs: Vec<f64> = teachers.iter().map(|t| text_x(&svg, t)).collect();
        for (w, pair) in xs.windows(2).zip(teachers.windows(2)) {
            let room = 6.5 * pair[0].len().max(pair[1].len()) as f64;
            assert!(w[1] - w[0] >= room, "{pair:?} at {w:?}");
        }
        let right = xs.last().unwrap() + 6.5 * teachers.last().unwrap().len() as f64 / 2.0;
        for label in ["L = 0.5", "L = 0.99"] {
            let x = text_x(&svg, label);
            assert!(
                x > right,
                "{label} at x = {x}, inside the plot (labels end at {right})"
            );
        }
    }

    #[test]
    fn named_schedules_stand_apart_from_the_fixed_l() {
        let curve = |rate: f64| MeanCurve {
            steps: vec![100.0, 1000.0, 10000.0],
            mean: vec![0.9, rate, rate / 2.0],
            sem: vec![0.0; 3],
        };
        let (c0, c99, adaptive, proficiency) = (curve(0.5), curve(0.3), curve(0.2), curve(0.1));
        let series = [
            CurveSeries {
                label: "0",
                curve: &c0,
            },
            CurveSeries {
                label: "0.99",
                curve: &c99,
            },
            CurveSeries {
                label: "adaptive",
                curve: &adaptive,
            },
            CurveSeries {
                label: "proficiency",
                curve: &proficiency,
            },
        ];
        let path =
            std::env::temp_dir().join(format!("feedfreq-schedules-{}.svg", std::process::id()));
        evolution(&path, "test", "steps", &series, &[]).unwrap();
        let svg = std::fs::read_to_string(&path).unwrap();
        std::fs::remove_file(&path).unwrap();
        let stroke = |c: RGBColor, width: u32| {
            format!(
                "stroke=\"#{:02X}{:02X}{:02X}\" stroke-width=\"{width}\"",
                c.0, c.1, c.2
            )
        };
        // The fixed L keep the colour bar's ends, as in a figure of fixed L only.
        assert!(svg.contains(&stroke(colour(0, 2), 2)), "{svg}");
        assert!(svg.contains(&stroke(colour(1, 2), 2)), "{svg}");
        // The schedules: their own colours, thicker, labelled by name.
        assert!(svg.contains(&stroke(SCHEDULE_COLOURS[0], 3)), "{svg}");
        assert!(svg.contains(&stroke(SCHEDULE_COLOURS[1], 3)), "{svg}");
        assert!(svg.contains(">\nadaptive\n</text>") && svg.contains(">\nL = 0.99\n</text>"));
        assert!(!svg.contains("L = adaptive"));
    }

    /// The opening tags of every SVG text element that reads `label`.
    fn text_tags<'s>(svg: &'s str, label: &str) -> Vec<&'s str> {
        let needle = format!(">\n{label}\n</text>");
        svg.match_indices(&needle)
            .map(|(at, _)| &svg[svg[..at].rfind("<text").unwrap()..at])
            .collect()
    }

    fn attr(tag: &str, name: &str) -> f64 {
        tag.split(&format!(" {name}=\""))
            .nth(1)
            .unwrap()
            .split('"')
            .next()
            .unwrap()
            .parse()
            .unwrap()
    }

    #[test]
    fn task_names_read_downwards_below_the_axis_and_the_legend_sits_beside_the_plot() {
        use crate::tasks::{Origin, TaskResult, TasksAnalysis};
        let l = |v| feedfreq_teacher::AskLikelihood::new(v).unwrap();
        let task = |name: &str, origin, hit| TaskResult {
            task: name.into(),
            origin,
            early: 0.5,
            best: (l(0.5), 0.3, 0.85),
            best_in_band: true,
            detrimental: vec![(l(0.99), 0.4)],
            heuristic: (l(0.3), 0.88, origin == Origin::Family),
            heuristic_vs_best: (if hit { 1.0 } else { 20.0 }, 0.5),
            hit,
            not_worse: vec![l(0.5)],
            baseline_hit: 1.0 / 7.0,
            best_by_threshold: vec![],
            divergence: [(0, 60), (0, 40)],
            sweep_steps: 1e6,
            stopped: (0, 220),
        };
        let analysis = TasksAnalysis {
            tasks: vec![
                task("nao2", Origin::Paper, true),
                task("kuka7", Origin::Paper, false),
                task("panda2-gzr100", Origin::Family, true),
                task("iiwa2-wrist-long-name", Origin::Family, false),
            ],
        };
        let labels: Vec<String> = analysis.tasks.iter().map(|t| t.task.clone()).collect();
        type Figure = fn(&Path, &[String], &TasksAnalysis) -> PlotResult;
        for (name, figure, legend) in [
            (
                "complexity",
                tasks_complexity as Figure,
                "best early L, in the band",
            ),
            ("prediction", tasks_prediction, "heuristic: hit (1)"),
        ] {
            let path = std::env::temp_dir()
                .join(format!("feedfreq-tasks-{name}-{}.svg", std::process::id()));
            figure(&path, &labels, &analysis).unwrap();
            let svg = std::fs::read_to_string(&path).unwrap();
            std::fs::remove_file(&path).unwrap();
            // The lowest panel's bottom tick label sits at its horizontal axis.
            let axis = attr(text_tags(&svg, "0.0").last().unwrap(), "y");
            let legend_x = attr(text_tags(&svg, legend)[0], "x");
            for label in &labels {
                let tags = text_tags(&svg, label);
                assert_eq!(tags.len(), 1, "{name}: {label}");
                let tag = tags[0];
                assert!(
                    attr(tag, "y") > axis + 4.0,
                    "{name}: {label} reaches the plot"
                );
                assert!(
                    tag.contains("text-anchor=\"start\"") && tag.contains("rotate(90,"),
                    "{name}: {label} does not read downwards from its anchor: {tag}"
                );
                // 13-pixel text turned upright is about 13 pixels wide.
                assert!(
                    attr(tag, "x") + 13.0 < legend_x,
                    "{name}: {label} under the legend"
                );
            }
            // The divider names both groups.
            assert_eq!(
                text_tags(&svg, "paper conditions (post hoc)").len(),
                1,
                "{name}"
            );
        }
    }

    #[test]
    fn log_axes_have_ticks_in_every_decade() {
        assert_eq!(log_ticks(0.013), [0.02, 0.05, 0.1, 0.2, 0.5, 1.0]);
        assert_eq!(log_ticks(0.5), [0.5, 1.0]);
    }

    #[test]
    fn log_ticks_have_no_float_noise() {
        assert_eq!(tick_label(0.600_000_000_000_000_1), "0.6");
        assert_eq!(tick_label(0.300_000_000_000_000_04), "0.3");
        assert_eq!(tick_label(0.05), "0.05");
        assert_eq!(tick_label(1.0), "1");
        assert_eq!(tick_label(0.001_234_9), "0.00123");
    }
}

/// Late divergence of one group of a set, for [`sets_overview`]: its agents that learned and
/// diverged, and its stuck ones.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct SetDivergence {
    /// The group's agents that learned, and how many of them diverged.
    pub learned: Learned,
    /// The group's agents that did not learn (best at or above `STUCK_BEST`).
    pub stuck: usize,
}

impl SetDivergence {
    /// Read off one group's late divergence.
    pub fn of(g: &feedfreq_stats::divergence::GroupDivergence) -> Self {
        SetDivergence {
            learned: Learned::of(g),
            stuck: g.stuck,
        }
    }
}

/// One hyperparameter set's row on [`sets_overview`].
#[derive(Debug)]
pub struct SetOverview {
    /// The condition.
    pub condition: String,
    /// The set's label.
    pub label: String,
    /// Its Table 3 cells per [`Agreement`] (in [`Agreement::ALL`]'s order), if compared.
    pub agreement: Option<[usize; 6]>,
    /// Late divergence at L = 0.
    pub baseline: SetDivergence,
    /// Late divergence at the highest L.
    pub highest: SetDivergence,
}

/// Across hyperparameter sets, one row per set, grouped by condition: left, its Table 3 cells
/// as one bar split by [`Agreement`] (the colours of [`agreement`]); right, the share of the
/// agents that learned which diverged, at L = 0 (dark) and at the highest L (light), with the
/// counts and the stuck agents beside each bar.
pub fn sets_overview(
    path: &Path,
    title: &str,
    baseline: &str,
    highest: &str,
    rows: &[SetOverview],
) -> PlotResult {
    const LABEL_W: i32 = 150;
    const BAR_W: i32 = 420;
    const SHARE_W: i32 = 200;
    const ROW_H: i32 = 32;
    const TOP: i32 = 80;
    const GAP: i32 = 12;
    const LEGEND_H: i32 = 70;
    let conditions = first_appearance(rows.iter().map(|r| r.condition.as_str())).len() as i32;
    let width = 10 + LABEL_W + BAR_W + 30 + SHARE_W + 190;
    let height = TOP + ROW_H * rows.len() as i32 + GAP * (conditions - 1).max(0) + LEGEND_H;
    let e = err(path);
    let root = SVGBackend::new(path, (width as u32, height as u32)).into_drawing_area();
    root.fill(&WHITE).map_err(&e)?;
    let font = |size: u32, h: HPos| {
        TextStyle::from(("sans-serif", size).into_font()).pos(Pos::new(h, VPos::Center))
    };
    root.draw(&Text::new(
        title.to_owned(),
        (width / 2, 16),
        font(18, HPos::Center),
    ))
    .map_err(&e)?;
    let bar_x = 10 + LABEL_W;
    let share_x = bar_x + BAR_W + 30;
    root.draw(&Text::new(
        "Table 3 cells by agreement with the paper".to_owned(),
        (bar_x + BAR_W / 2, TOP - 20),
        font(13, HPos::Center),
    ))
    .map_err(&e)?;
    root.draw(&Text::new(
        format!("diverged of the agents that learn: L = {baseline} (dark), L = {highest} (light)"),
        (share_x, TOP - 20),
        font(13, HPos::Left),
    ))
    .map_err(&e)?;
    let dark = RGBColor(55, 71, 79);
    let light = RGBColor(144, 164, 174);
    let mut y = TOP;
    let mut previous: Option<&str> = None;
    for r in rows {
        if previous.is_some_and(|p| p != r.condition) {
            y += GAP;
        }
        previous = Some(&r.condition);
        root.draw(&Text::new(
            r.label.clone(),
            (10, y + ROW_H / 2),
            font(13, HPos::Left),
        ))
        .map_err(&e)?;
        match r.agreement {
            Some(counts) => {
                let total: usize = counts.iter().sum();
                // Ends rounded from the running count, so the segments fill the bar exactly.
                let end = |cum: usize| {
                    bar_x + (BAR_W as f64 * cum as f64 / total.max(1) as f64).round() as i32
                };
                let mut cum = 0;
                for (a, &n) in Agreement::ALL.iter().zip(&counts) {
                    let x = end(cum);
                    cum += n;
                    if n == 0 {
                        continue;
                    }
                    let w = end(cum) - x;
                    root.draw(&Rectangle::new(
                        [(x, y + 4), (x + w, y + ROW_H - 4)],
                        agreement_colour(*a).filled(),
                    ))
                    .map_err(&e)?;
                    if w >= 16 {
                        root.draw(&Text::new(
                            n.to_string(),
                            (x + w / 2, y + ROW_H / 2),
                            font(11, HPos::Center),
                        ))
                        .map_err(&e)?;
                    }
                }
            }
            None => {
                root.draw(&Text::new(
                    "not compared".to_owned(),
                    (bar_x, y + ROW_H / 2),
                    font(12, HPos::Left),
                ))
                .map_err(&e)?;
            }
        }
        for (k, (d, c)) in [(r.baseline, dark), (r.highest, light)].iter().enumerate() {
            let learned = d.learned.agents;
            let by = y + 4 + k as i32 * 12;
            let w = if learned > 0 {
                (SHARE_W as f64 * d.learned.diverged as f64 / learned as f64).round() as i32
            } else {
                0
            };
            // The whole width is every agent that learned.
            root.draw(&Rectangle::new(
                [(share_x, by), (share_x + SHARE_W, by + 10)],
                RGBColor(236, 239, 241).filled(),
            ))
            .map_err(&e)?;
            root.draw(&Rectangle::new(
                [(share_x, by), (share_x + w, by + 10)],
                c.filled(),
            ))
            .map_err(&e)?;
            let stuck = if d.stuck > 0 {
                format!(" ({} stuck)", d.stuck)
            } else {
                String::new()
            };
            root.draw(&Text::new(
                format!("{} of {}{stuck}", d.learned.diverged, learned),
                (share_x + SHARE_W + 6, by + 5),
                font(10, HPos::Left),
            ))
            .map_err(&e)?;
        }
        root.draw(&PathElement::new(
            vec![(share_x, y + 2), (share_x, y + ROW_H - 2)],
            BLACK.stroke_width(1),
        ))
        .map_err(&e)?;
        y += ROW_H;
    }
    agreement_legend(&root, y + 16, width).map_err(&e)?;
    root.present().map_err(&e)
}

/// One threshold's probabilities of improvement over L = 0 on the PoI figure.
#[derive(Debug)]
pub struct PoiSeries {
    /// `10` (percent) or `best`.
    pub threshold: String,
    /// Per L of the figure's rows: (estimate, low, high), `None` where the row has no cell.
    pub intervals: Vec<Option<(f64, f64, f64)>>,
}

/// The probability of improvement over L = 0 in the style of rliable's plot: one row per L,
/// one horizontal 95 % interval per threshold, the point estimate on it; the dashed line at 0.5
/// is "no better, no worse"; right of it the L helps.
pub fn probability_of_improvement(
    path: &Path,
    title: &str,
    labels: &[String],
    series: &[PoiSeries],
) -> PlotResult {
    let e = err(path);
    let rows = labels.len();
    let root = SVGBackend::new(path, (900, 120 + 45 * rows as u32)).into_drawing_area();
    root.fill(&WHITE).map_err(&e)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 22))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0f64..1.0, -0.5f64..rows as f64 - 0.5)
        .map_err(&e)?;
    chart
        .configure_mesh()
        .x_desc("P(an agent at L fails less than one at L = 0)")
        .y_desc("ask likelihood L")
        .y_labels(rows)
        .y_label_formatter(&|y| category_label(labels, *y))
        .draw()
        .map_err(&e)?;
    chart
        .draw_series(std::iter::once(PathElement::new(
            vec![(0.5, -0.5), (0.5, rows as f64 - 0.5)],
            BLACK.mix(0.5).stroke_width(1),
        )))
        .map_err(&e)?;
    let k = series.len();
    for (j, s) in series.iter().enumerate() {
        let c = Palette99::pick(j).to_rgba();
        let dy = if k > 1 {
            (j as f64 / (k - 1) as f64 - 0.5) * 0.6
        } else {
            0.0
        };
        let points: Vec<(f64, f64, f64, f64)> = s
            .intervals
            .iter()
            .enumerate()
            .filter_map(|(i, v)| v.map(|(m, lo, hi)| (i as f64 + dy, m, lo, hi)))
            .collect();
        chart
            .draw_series(points.iter().map(|&(y, m, lo, hi)| {
                ErrorBar::new_horizontal(y, lo, m, hi, c.stroke_width(2), 6)
            }))
            .map_err(&e)?
            .label(if s.threshold == "best" {
                "best".to_owned()
            } else {
                format!("{} %", s.threshold)
            })
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2)));
        chart
            .draw_series(
                points
                    .iter()
                    .map(|&(y, m, _, _)| Circle::new((m, y), 3, c.filled())),
            )
            .map_err(&e)?;
    }
    legend(&mut chart, SeriesLabelPosition::LowerRight).map_err(&e)?;
    root.present().map_err(&e)
}

/// One L's line across the teachers of a sweep: per teacher its difference of means against
/// L = 0 (percentage points) and whether it is significant (`None`: threshold not reached).
#[derive(Debug)]
pub struct TeacherSeries {
    /// The L label.
    pub label: String,
    /// Per teacher, the effect (percentage points) and whether it is significant; `None` where the
    /// threshold is not reached.
    pub points: Vec<Option<(f64, bool)>>,
}

/// Effects against L = 0 across a sweep of teachers (categorical x axis in spec order), one
/// line per L coloured as the paper's colour bar; filled circles: significant (p < 0.05).
pub fn effect_by_teacher(
    path: &Path,
    title: &str,
    teachers: &[String],
    series: &[TeacherSeries],
) -> PlotResult {
    let e = err(path);
    let n = teachers.len();
    // Each teacher's label gets its own width: a budget sweep's nine labels of up to 20
    // characters ran into each other at 900 pixels.
    let longest = teachers
        .iter()
        .map(|t| t.chars().count())
        .max()
        .unwrap_or(0);
    let width = 900.max(100 + n as u32 * (6 * longest as u32 + 20));
    let root = SVGBackend::new(path, (width + LEGEND_COLUMN, 600)).into_drawing_area();
    root.fill(&WHITE).map_err(&e)?;
    let (plot_area, legend_area) = root.split_horizontally(width);
    let values = series
        .iter()
        .flat_map(|s| s.points.iter().flatten().map(|p| p.0));
    let (low, high) = values.fold((0.0f64, 0.0f64), |(l, h), v| (l.min(v), h.max(v)));
    let pad = ((high - low) * 0.08).max(0.5);
    let mut chart = ChartBuilder::on(&plot_area)
        .caption(title, ("sans-serif", 22))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(60)
        .build_cartesian_2d(-0.5f64..n as f64 - 0.5, (low - pad)..(high + pad))
        .map_err(&e)?;
    chart
        .configure_mesh()
        .x_desc("teacher")
        .y_desc("difference of means against L = 0 (points; > 0: worse)")
        .x_labels(n)
        .x_label_formatter(&|x| category_label(teachers, *x))
        .draw()
        .map_err(&e)?;
    chart
        .draw_series(LineSeries::new(
            [(-0.5, 0.0), (n as f64 - 0.5, 0.0)],
            BLACK.stroke_width(1),
        ))
        .map_err(&e)?;
    let mut entries = Vec::with_capacity(series.len());
    for (j, s) in series.iter().enumerate() {
        let c = colour(j, series.len());
        let pts: Vec<(f64, f64, bool)> = s
            .points
            .iter()
            .enumerate()
            .filter_map(|(i, p)| p.map(|(v, sig)| (i as f64, v, sig)))
            .collect();
        chart
            .draw_series(LineSeries::new(
                pts.iter().map(|&(x, y, _)| (x, y)),
                c.stroke_width(2),
            ))
            .map_err(&e)?;
        entries.push((format!("L = {}", s.label), c.to_rgba()));
        chart
            .draw_series(pts.iter().map(|&(x, y, sig)| {
                let style = if sig { c.filled() } else { c.stroke_width(1) };
                Circle::new((x, y), 5, style)
            }))
            .map_err(&e)?;
    }
    legend_column(&legend_area, &entries, 60).map_err(&e)?;
    root.present().map_err(&e)
}

/// Height of the area below a chart across tasks that holds the task names, turned upright.
const TASK_LABELS_H: u32 = 110;

/// A chart with one column per task and `y` on the vertical axis, drawn on `area` with its
/// mesh: the frame both figures across tasks share. The task names are not drawn here (see
/// [`task_labels`]); `label_room` is the height kept below the plot for them.
fn tasks_chart<'a, 'b>(
    area: &'a DrawingArea<SVGBackend<'b>, plotters::coord::Shift>,
    caption: Option<&str>,
    n: usize,
    y: std::ops::Range<f64>,
    y_desc: &str,
    label_room: u32,
) -> Result<
    ChartContext<
        'a,
        SVGBackend<'b>,
        Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
    >,
    String,
> {
    let e = |x: DrawingAreaErrorKind<std::io::Error>| x.to_string();
    let n = n.max(1);
    let mut builder = ChartBuilder::on(area);
    if let Some(caption) = caption {
        builder.caption(caption, ("sans-serif", 18));
    }
    let mut chart = builder
        .margin(15)
        .margin_right(TASKS_LEGEND_W + 15)
        .x_label_area_size(label_room)
        .y_label_area_size(60)
        .build_cartesian_2d(-0.5f64..n as f64 - 0.5, y)
        .map_err(e)?;
    chart
        .configure_mesh()
        .y_desc(y_desc)
        .x_labels(n)
        .x_label_formatter(&|_| String::new())
        .draw()
        .map_err(e)?;
    Ok(chart)
}

/// Width kept right of a chart across tasks for its legend.
const TASKS_LEGEND_W: u32 = 210;

/// The task names under `chart`'s columns, turned upright and reading downwards from just
/// below the axis, so that a long name can never reach into the plot.
fn task_labels(
    area: &DrawingArea<SVGBackend<'_>, plotters::coord::Shift>,
    chart: &ChartContext<
        '_,
        SVGBackend<'_>,
        Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
    >,
    labels: &[String],
    bottom: f64,
) -> Result<(), DrawingAreaErrorKind<std::io::Error>> {
    let font = TextStyle::from(
        ("sans-serif", 13)
            .into_font()
            .transform(FontTransform::Rotate90),
    )
    .pos(Pos::new(HPos::Left, VPos::Center));
    let (bx, by) = area.get_base_pixel();
    for (i, label) in labels.iter().enumerate() {
        let (x, y) = chart.backend_coord(&(i as f64, bottom));
        area.draw(&Text::new(
            label.clone(),
            (x - bx, y - by + 12),
            font.clone(),
        ))?;
    }
    Ok(())
}

/// Where the paper's conditions end and the family begins: a dashed line between the two
/// groups of columns, each group named at the plot's top when `named`.
fn origin_divider(
    chart: &mut ChartContext<
        '_,
        SVGBackend<'_>,
        Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
    >,
    analysis: &crate::tasks::TasksAnalysis,
    y: std::ops::Range<f64>,
    named: bool,
) -> Result<(), DrawingAreaErrorKind<std::io::Error>> {
    let paper = analysis
        .tasks
        .iter()
        .take_while(|t| t.origin == crate::tasks::Origin::Paper)
        .count();
    if paper == 0 || paper == analysis.tasks.len() {
        return Ok(());
    }
    let x = paper as f64 - 0.5;
    chart.draw_series(DashedLineSeries::new(
        [(x, y.start), (x, y.end)],
        6,
        4,
        BLACK.stroke_width(1),
    ))?;
    if !named {
        return Ok(());
    }
    let font = |h| TextStyle::from(("sans-serif", 13).into_font()).pos(Pos::new(h, VPos::Top));
    let top = y.end - (y.end - y.start) * 0.01;
    chart.draw_series([
        Text::new(
            "paper conditions (post hoc)",
            (x - 0.1, top),
            font(HPos::Right),
        ),
        Text::new(
            "family tasks (pre-registered)",
            (x + 0.1, top),
            font(HPos::Left),
        ),
    ])?;
    Ok(())
}

/// A legend in the column right of a chart across tasks: one marker and label per entry,
/// `marker` drawing entry `i`'s marker centred at a point.
fn tasks_legend<'b>(
    area: &DrawingArea<SVGBackend<'b>, plotters::coord::Shift>,
    labels: &[&str],
    top: i32,
    marker: impl Fn(
        &DrawingArea<SVGBackend<'b>, plotters::coord::Shift>,
        usize,
        (i32, i32),
    ) -> Result<(), DrawingAreaErrorKind<std::io::Error>>,
) -> Result<(), DrawingAreaErrorKind<std::io::Error>> {
    let (w, _) = area.dim_in_pixel();
    let x = w as i32 - TASKS_LEGEND_W as i32 + 10;
    let font =
        TextStyle::from(("sans-serif", 13).into_font()).pos(Pos::new(HPos::Left, VPos::Center));
    for (i, label) in labels.iter().enumerate() {
        let y = top + 24 * i as i32;
        marker(area, i, (x + 10, y))?;
        area.draw(&Text::new(label.to_string(), (x + 26, y), font.clone()))?;
    }
    Ok(())
}

/// Across tasks (the paper's Figure 10 over every task): per task, the relative task complexity
/// of its best early L (filled circle: inside the complexity band, open: outside) and of each L
/// significantly detrimental there (red crosses), over the band (shaded).
pub fn tasks_complexity(
    path: &Path,
    labels: &[String],
    analysis: &crate::tasks::TasksAnalysis,
) -> PlotResult {
    let e = err(path);
    let root = SVGBackend::new(path, (1100, 600)).into_drawing_area();
    root.fill(&WHITE).map_err(&e)?;
    let n = labels.len().max(1);
    let [lo, hi] = crate::paper::COMPLEXITY_BAND;
    let y = 0.0..1.1;
    let mut chart = tasks_chart(
        &root,
        Some("Relative task complexity of the best early L and of the detrimental L"),
        n,
        y.clone(),
        "training-set failure rate relative to L = 0",
        TASK_LABELS_H,
    )
    .map_err(|m| format!("{}: {m}", path.display()))?;
    let band = RGBColor(200, 200, 200).mix(0.5);
    chart
        .draw_series(std::iter::once(Rectangle::new(
            [(-0.5, lo), (n as f64 - 0.5, hi)],
            band.filled(),
        )))
        .map_err(&e)?;
    for (i, t) in analysis.tasks.iter().enumerate() {
        let x = i as f64;
        let style = if t.best_in_band {
            BLACK.filled()
        } else {
            BLACK.stroke_width(2)
        };
        chart
            .draw_series(std::iter::once(Circle::new((x, t.best.2), 7, style)))
            .map_err(&e)?;
        chart
            .draw_series(
                t.detrimental
                    .iter()
                    .map(|&(_, r)| Cross::new((x, r), 6, RED.stroke_width(2))),
            )
            .map_err(&e)?;
    }
    origin_divider(&mut chart, analysis, y.clone(), true).map_err(&e)?;
    task_labels(&root, &chart, labels, y.start).map_err(&e)?;
    let band_label = format!("band {lo}–{hi}");
    tasks_legend(
        &root,
        &[
            "best early L, in the band",
            "best early L, outside it",
            "L worse than L = 0 (p < 0.05)",
            &band_label,
        ],
        80,
        move |a, i, c| match i {
            0 => a.draw(&Circle::new(c, 7, BLACK.filled())),
            1 => a.draw(&Circle::new(c, 7, BLACK.stroke_width(2))),
            2 => a.draw(&Cross::new(c, 6, RED.stroke_width(2))),
            _ => a.draw(&Rectangle::new(
                [(c.0 - 10, c.1 - 6), (c.0 + 10, c.1 + 6)],
                band.filled(),
            )),
        },
    )
    .map_err(&e)?;
    root.present().map_err(&e)
}

/// The prediction test per task, in three panels over the same columns. Top: the L
/// themselves, the group not significantly worse than the best (grey squares), the best early
/// L (black ring) and the heuristic's L (green: a hit, inside the group; red: a miss), so that
/// which way a miss errs can be seen. Middle: the heuristic's L minus the best early L in
/// thresholded failure rate (percentage points; 0 where it is the best). Bottom: the naive
/// baseline's hit probability (grey bars) beside the heuristic's hit (1) or miss (0).
pub fn tasks_prediction(
    path: &Path,
    labels: &[String],
    analysis: &crate::tasks::TasksAnalysis,
) -> PlotResult {
    let e = err(path);
    let root = SVGBackend::new(path, (1100, 1000)).into_drawing_area();
    root.fill(&WHITE).map_err(&e)?;
    let (title, body) = root.split_vertically(40);
    let (ls, body) = body.split_vertically(300);
    title
        .draw(&Text::new(
            "The heuristic's L against the best early L and the naive baseline",
            (550, 20),
            TextStyle::from(("sans-serif", 18).into_font())
                .pos(Pos::new(HPos::Center, VPos::Center)),
        ))
        .map_err(&e)?;
    let (upper, lower) = body.split_vertically(260);
    let n = labels.len();
    let top = analysis
        .tasks
        .iter()
        .map(|t| t.heuristic_vs_best.0)
        .fold(5.0f64, f64::max)
        * 1.15;
    let green = RGBColor(0, 150, 0);
    let grey = RGBColor(170, 170, 170);
    let mut l_chart = tasks_chart(&ls, None, n, -0.05..1.1, "ask likelihood L", 20)
        .map_err(|m| format!("{}: {m}", path.display()))?;
    for (i, t) in analysis.tasks.iter().enumerate() {
        let x = i as f64;
        l_chart
            .draw_series(t.not_worse.iter().map(|l| {
                let (cx, cy) = (x, l.value());
                Rectangle::new(
                    [(cx - 0.18, cy - 0.022), (cx + 0.18, cy + 0.022)],
                    grey.filled(),
                )
            }))
            .map_err(&e)?;
        l_chart
            .draw_series(std::iter::once(Circle::new(
                (x, t.best.0.value()),
                9,
                BLACK.stroke_width(2),
            )))
            .map_err(&e)?;
        let colour = if t.hit { green } else { RED };
        l_chart
            .draw_series(std::iter::once(Circle::new(
                (x, t.heuristic.0.value()),
                5,
                colour.filled(),
            )))
            .map_err(&e)?;
    }
    origin_divider(&mut l_chart, analysis, -0.05..1.1, true).map_err(&e)?;
    tasks_legend(
        &ls,
        &[
            "not worse than the best",
            "the best early L",
            "heuristic's L: a hit",
            "heuristic's L: a miss",
        ],
        30,
        move |a, i, c| match i {
            0 => a.draw(&Rectangle::new(
                [(c.0 - 8, c.1 - 5), (c.0 + 8, c.1 + 5)],
                grey.filled(),
            )),
            1 => a.draw(&Circle::new(c, 9, BLACK.stroke_width(2))),
            2 => a.draw(&Circle::new(c, 5, green.filled())),
            _ => a.draw(&Circle::new(c, 5, RED.filled())),
        },
    )
    .map_err(&e)?;
    let mut diff = tasks_chart(&upper, None, n, 0.0..top, "heuristic − best (pp)", 20)
        .map_err(|m| format!("{}: {m}", path.display()))?;
    for (i, t) in analysis.tasks.iter().enumerate() {
        let colour = if t.hit { green } else { RED };
        diff.draw_series(std::iter::once(Circle::new(
            (i as f64, t.heuristic_vs_best.0.max(0.0)),
            6,
            colour.filled(),
        )))
        .map_err(&e)?;
    }
    origin_divider(&mut diff, analysis, 0.0..top, false).map_err(&e)?;
    let y = 0.0..1.1;
    let mut hits = tasks_chart(&lower, None, n, y.clone(), "hit probability", TASK_LABELS_H)
        .map_err(|m| format!("{}: {m}", path.display()))?;
    for (i, t) in analysis.tasks.iter().enumerate() {
        let x = i as f64;
        hits.draw_series(std::iter::once(Rectangle::new(
            [(x - 0.3, 0.0), (x + 0.3, t.baseline_hit)],
            grey.filled(),
        )))
        .map_err(&e)?;
        let (h, colour) = if t.hit { (1.0, green) } else { (0.0, RED) };
        hits.draw_series(std::iter::once(TriangleMarker::new(
            (x, h),
            7,
            colour.filled(),
        )))
        .map_err(&e)?;
    }
    task_labels(&lower, &hits, labels, y.start).map_err(&e)?;
    tasks_legend(
        &upper,
        &[
            "heuristic's L is a hit",
            "heuristic's L is a miss",
            "(hit: not worse than the",
            " best, rank-sum p ≥ 0.05)",
        ],
        30,
        move |a, i, c| match i {
            0 => a.draw(&Circle::new(c, 6, green.filled())),
            1 => a.draw(&Circle::new(c, 6, RED.filled())),
            _ => Ok(()),
        },
    )
    .map_err(&e)?;
    tasks_legend(
        &lower,
        &[
            "naive baseline (L from",
            " 0.2–0.8): hit probability",
            "heuristic: hit (1)",
            "heuristic: miss (0)",
        ],
        30,
        move |a, i, c| match i {
            0 => a.draw(&Rectangle::new(
                [(c.0 - 6, c.1 - 8), (c.0 + 6, c.1 + 8)],
                grey.filled(),
            )),
            1 => Ok(()),
            2 => a.draw(&TriangleMarker::new(c, 7, green.filled())),
            _ => a.draw(&TriangleMarker::new(c, 7, RED.filled())),
        },
    )
    .map_err(&e)?;
    root.present().map_err(&e)
}
