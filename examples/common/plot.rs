//! PNG plots for the examples (plotters, bitmap backend, the DejaVu Sans font shipped in
//! `assets/fonts`, so no system font is needed).

use plotters::prelude::*;
use std::path::Path;

/// One named series of (x, y) points.
pub struct Series<'a> {
    /// Legend label.
    pub label: &'a str,
    /// The points.
    pub points: Vec<(f64, f64)>,
    /// Drawn as a line (true) or as dots (false).
    pub line: bool,
}

const COLORS: [RGBColor; 12] = [
    RGBColor(0, 0, 0),
    RGBColor(214, 39, 40),
    RGBColor(31, 119, 180),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
    RGBColor(100, 100, 255),
];

fn register_font() {
    static FONT: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");
    // Registering twice is harmless; an invalid font would only lose the labels.
    let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
}

fn range(series: &[Series<'_>], axis: fn(&(f64, f64)) -> f64, log: bool) -> (f64, f64) {
    let values = series
        .iter()
        .flat_map(|s| s.points.iter().map(axis))
        .filter(|v| v.is_finite() && (!log || *v > 0.0));
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
        (a.min(v), b.max(v))
    });
    if !lo.is_finite() {
        return (if log { 0.1 } else { 0.0 }, 1.0);
    }
    if log {
        (lo / 1.5, hi * 1.5)
    } else {
        let pad = 0.05 * (hi - lo).max(1e-12);
        (lo - pad, hi + pad)
    }
}

/// Draws the series on linear axes into a 900 × 500 PNG at `path`.
#[allow(dead_code)]
pub fn lines(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series<'_>],
) -> Result<(), Box<dyn std::error::Error>> {
    let y = range(series, |p| p.1, false);
    lines_within(path, title, x_label, y_label, y, series)
}

/// [`lines`] with the y axis spanning `y` (a side view from the floor, say), not the
/// data's own range.
#[allow(dead_code)]
pub fn lines_within(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    (y0, y1): (f64, f64),
    series: &[Series<'_>],
) -> Result<(), Box<dyn std::error::Error>> {
    register_font();
    let root = BitMapBackend::new(path, (900, 500)).into_drawing_area();
    root.fill(&WHITE)?;
    let (x0, x1) = range(series, |p| p.0, false);
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 22))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(x0..x1, y0..y1)?;
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc(y_label)
        .label_style(("sans-serif", 15))
        .draw()?;
    for (k, s) in series.iter().enumerate() {
        let color = COLORS[k % COLORS.len()];
        if s.line {
            chart
                .draw_series(LineSeries::new(
                    s.points.iter().copied(),
                    color.stroke_width(2),
                ))?
                .label(s.label)
                .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], color));
        } else {
            chart
                .draw_series(s.points.iter().map(|&p| Circle::new(p, 2, color.filled())))?
                .label(s.label)
                .legend(move |(x, y)| Circle::new((x + 10, y), 3, color.filled()));
        }
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 15))
        .draw()?;
    root.present()?;
    Ok(())
}

/// Draws the series as labelled points on log–log axes into a 900 × 600 PNG at `path`
/// (for error-against-cost plots).
#[allow(dead_code)]
pub fn log_log(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series<'_>],
) -> Result<(), Box<dyn std::error::Error>> {
    draw_log_log(path, title, x_label, y_label, series, None)
}

/// Like [`log_log`], with each point annotated by its text in `notes` (one vector per
/// series, one text per point, e.g. its l₀) and the Pareto front of all the points (those
/// that no other point beats in both coordinates) drawn as a thick grey line.
#[allow(dead_code)]
pub fn pareto(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series<'_>],
    notes: &[Vec<String>],
) -> Result<(), Box<dyn std::error::Error>> {
    draw_log_log(path, title, x_label, y_label, series, Some(notes))
}

/// The points of `series` that no other point beats in both coordinates, by x.
fn front(series: &[Series<'_>]) -> Vec<(f64, f64)> {
    let mut all: Vec<(f64, f64)> = series
        .iter()
        .flat_map(|s| s.points.iter().copied())
        .filter(|p| p.0 > 0.0 && p.1 > 0.0 && p.0.is_finite() && p.1.is_finite())
        .collect();
    all.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    let mut out: Vec<(f64, f64)> = Vec::new();
    for p in all {
        if out.last().is_none_or(|q| p.1 < q.1) {
            out.push(p);
        }
    }
    out
}

fn draw_log_log(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series<'_>],
    notes: Option<&[Vec<String>]>,
) -> Result<(), Box<dyn std::error::Error>> {
    register_font();
    let root = BitMapBackend::new(path, (900, 600)).into_drawing_area();
    root.fill(&WHITE)?;
    let (x0, x1) = range(series, |p| p.0, true);
    let (y0, y1) = range(series, |p| p.1, true);
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 22))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d((x0..x1).log_scale(), (y0..y1).log_scale())?;
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc(y_label)
        .label_style(("sans-serif", 15))
        .draw()?;
    if notes.is_some() {
        chart
            .draw_series(LineSeries::new(
                front(series),
                RGBColor(160, 160, 160).stroke_width(6),
            ))?
            .label("Pareto front")
            .legend(|(x, y)| {
                PathElement::new(
                    [(x, y), (x + 20, y)],
                    RGBColor(160, 160, 160).stroke_width(6),
                )
            });
    }
    for (k, s) in series.iter().enumerate() {
        let color = COLORS[k % COLORS.len()];
        let kept: Vec<usize> = (0..s.points.len())
            .filter(|&i| s.points[i].0 > 0.0 && s.points[i].1 > 0.0)
            .collect();
        let points: Vec<(f64, f64)> = kept.iter().map(|&i| s.points[i]).collect();
        if s.line {
            chart.draw_series(LineSeries::new(
                points.iter().copied(),
                color.stroke_width(1),
            ))?;
        }
        chart
            .draw_series(points.iter().map(|&p| Circle::new(p, 4, color.filled())))?
            .label(s.label)
            .legend(move |(x, y)| Circle::new((x + 10, y), 4, color.filled()));
        if let Some(text) = notes.and_then(|n| n.get(k)) {
            chart.draw_series(kept.iter().filter_map(|&i| {
                text.get(i).map(|t| {
                    Text::new(
                        t.clone(),
                        s.points[i],
                        ("sans-serif", 12).into_font().color(&color),
                    )
                })
            }))?;
        }
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 14))
        .draw()?;
    root.present()?;
    Ok(())
}
