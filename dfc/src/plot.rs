//! SVG plots of time histories (plotters' SVG backend): stacked panels,
//! one per variable, each comparing any number of runs.

use std::path::Path;

use plotters::prelude::*;

use master::cosim::{nearest, Recording};

/// One line on a panel.
#[derive(Debug, Clone)]
pub struct Series {
    /// Legend text.
    pub label: String,
    /// `(time, value)` points.
    pub points: Vec<(f64, f64)>,
}

/// One panel: a y axis shared by its series.
#[derive(Debug, Clone)]
pub struct Panel {
    /// Panel title (also the y axis label).
    pub title: String,
    /// The lines.
    pub series: Vec<Series>,
}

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

fn range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    if !lo.is_finite() {
        return (-1.0, 1.0);
    }
    // A flat line still gets a visible band around it.
    let pad = ((hi - lo) * 0.05)
        .max(1e-12 * lo.abs().max(hi.abs()))
        .max(1e-300);
    if hi - lo < 1e-300 {
        (lo - 1.0, hi + 1.0)
    } else {
        (lo - pad, hi + pad)
    }
}

/// Writes the panels, stacked, to an SVG file.
pub fn write_svg(path: &Path, title: &str, x_label: &str, panels: &[Panel]) -> Result<(), String> {
    if panels.is_empty() {
        return Err("nothing to plot".to_string());
    }
    let height = 60 + 260 * panels.len() as u32;
    let draw = || -> Result<(), Box<dyn std::error::Error>> {
        let root = SVGBackend::new(path, (960, height)).into_drawing_area();
        root.fill(&WHITE)?;
        let root = root.titled(title, ("sans-serif", 22))?;
        let areas = root.split_evenly((panels.len(), 1));
        for (panel, area) in panels.iter().zip(areas) {
            let (x0, x1) = range(
                panel
                    .series
                    .iter()
                    .flat_map(|s| s.points.iter().map(|p| p.0)),
            );
            let (y0, y1) = range(
                panel
                    .series
                    .iter()
                    .flat_map(|s| s.points.iter().map(|p| p.1)),
            );
            let mut chart = ChartBuilder::on(&area)
                .margin(10)
                .x_label_area_size(35)
                .y_label_area_size(80)
                .caption(&panel.title, ("sans-serif", 16))
                .build_cartesian_2d(x0..x1, y0..y1)?;
            chart
                .configure_mesh()
                .x_desc(x_label)
                .y_desc(&panel.title)
                .light_line_style(WHITE.mix(0.0))
                .draw()?;
            // A series without a label continues the previous one (the
            // branches of one root locus): same colour, no legend entry.
            let mut k = 0usize;
            for (i, s) in panel.series.iter().enumerate() {
                if i > 0 && !s.label.is_empty() {
                    k += 1;
                }
                let color = PALETTE[k % PALETTE.len()];
                let drawn = chart.draw_series(LineSeries::new(
                    s.points.iter().copied(),
                    color.stroke_width(1),
                ))?;
                if !s.label.is_empty() {
                    drawn.label(&s.label).legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
                    });
                }
            }
            if panel.series.len() > 1 || !panel.series[0].label.is_empty() {
                chart
                    .configure_series_labels()
                    .background_style(WHITE.mix(0.85))
                    .border_style(BLACK)
                    .position(SeriesLabelPosition::UpperRight)
                    .draw()?;
            }
        }
        root.present()?;
        Ok(())
    };
    draw().map_err(|e| format!("{}: {e}", path.display()))
}

/// One panel per variable of `vars` (all columns when empty) from several
/// recordings, labelled `labels`.
pub fn panels(recordings: &[(&str, &Recording)], vars: &[String]) -> Result<Vec<Panel>, String> {
    let Some((_, first)) = recordings.first() else {
        return Err("nothing to plot".to_string());
    };
    let vars: Vec<String> = if vars.is_empty() {
        // Every numeric column: a String column has no curve.
        (0..first.columns.len())
            .filter(|k| !first.text_columns.contains(k))
            .map(|k| first.columns[k].clone())
            .collect()
    } else {
        vars.to_vec()
    };
    let mut out = Vec::new();
    for v in &vars {
        let mut series = Vec::new();
        for (label, rec) in recordings {
            let col = rec.column(v).ok_or_else(|| {
                if rec.text_column(v).is_some() {
                    format!("the column '{v}' holds text; only numbers can be plotted")
                } else {
                    format!(
                        "no column '{v}' (nearest: {})",
                        nearest(v, rec.columns.iter().map(String::as_str))
                    )
                }
            })?;
            series.push(Series {
                label: label.to_string(),
                points: rec.rows.iter().map(|r| r[0]).zip(col).collect(),
            });
        }
        out.push(Panel {
            title: v.clone(),
            series,
        });
    }
    Ok(out)
}

/// A metric against a factor, one dot per case (a sweep's plot).
pub fn scatter(
    path: &Path,
    y_label: &str,
    x_label: &str,
    points: &[(f64, f64)],
) -> Result<(), String> {
    let draw = || -> Result<(), Box<dyn std::error::Error>> {
        let root = SVGBackend::new(path, (800, 500)).into_drawing_area();
        root.fill(&WHITE)?;
        let (x0, x1) = range(points.iter().map(|p| p.0));
        let (y0, y1) = range(points.iter().map(|p| p.1));
        let mut chart = ChartBuilder::on(&root)
            .margin(15)
            .x_label_area_size(40)
            .y_label_area_size(90)
            .caption(format!("{y_label} against {x_label}"), ("sans-serif", 18))
            .build_cartesian_2d(x0..x1, y0..y1)?;
        chart
            .configure_mesh()
            .x_desc(x_label)
            .y_desc(y_label)
            .light_line_style(WHITE.mix(0.0))
            .draw()?;
        chart.draw_series(
            points
                .iter()
                .map(|&p| Circle::new(p, 3, PALETTE[0].filled())),
        )?;
        root.present()?;
        Ok(())
    };
    draw().map_err(|e| format!("{}: {e}", path.display()))
}

/// A metric over two factors: one cell per pair of levels, coloured from
/// blue (smallest) to red (largest), the value written in the cell.
pub fn heat_map(
    path: &Path,
    title: &str,
    (x_label, y_label): (&str, &str),
    cells: &[(f64, f64, f64)],
) -> Result<(), String> {
    let sorted = |k: fn(&(f64, f64, f64)) -> f64| {
        let mut v: Vec<f64> = cells.iter().map(k).collect();
        v.sort_by(f64::total_cmp);
        v.dedup();
        v
    };
    let xs = sorted(|c| c.0);
    let ys = sorted(|c| c.1);
    let (lo, hi) = cells
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), c| {
            (a.min(c.2), b.max(c.2))
        });
    let draw = || -> Result<(), Box<dyn std::error::Error>> {
        let root = SVGBackend::new(path, (800, 600)).into_drawing_area();
        root.fill(&WHITE)?;
        let mut chart = ChartBuilder::on(&root)
            .margin(15)
            .x_label_area_size(40)
            .y_label_area_size(90)
            .caption(
                format!("{title} over {x_label} and {y_label}"),
                ("sans-serif", 18),
            )
            .build_cartesian_2d(-0.5..xs.len() as f64 - 0.5, -0.5..ys.len() as f64 - 0.5)?;
        let (xs2, ys2) = (xs.clone(), ys.clone());
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc(x_label)
            .y_desc(y_label)
            .x_labels(xs.len() * 2 + 1)
            .y_labels(ys.len() * 2 + 1)
            .x_label_formatter(&move |v| level_label(&xs2, *v))
            .y_label_formatter(&move |v| level_label(&ys2, *v))
            .draw()?;
        for &(x, y, v) in cells {
            let i = xs.partition_point(|&a| a < x) as f64;
            let j = ys.partition_point(|&a| a < y) as f64;
            let t = if hi > lo { (v - lo) / (hi - lo) } else { 0.5 };
            let color = RGBColor((40.0 + 200.0 * t) as u8, 60, (240.0 - 200.0 * t) as u8);
            chart.draw_series(std::iter::once(Rectangle::new(
                [(i - 0.5, j - 0.5), (i + 0.5, j + 0.5)],
                color.filled(),
            )))?;
            chart.draw_series(std::iter::once(Text::new(
                format!("{v:.3e}"),
                (i - 0.4, j + 0.05),
                ("sans-serif", 12).into_font().color(&WHITE),
            )))?;
        }
        root.present()?;
        Ok(())
    };
    draw().map_err(|e| format!("{}: {e}", path.display()))
}

/// The level a cell centre stands for: cell `i` spans `i - 0.5 .. i + 0.5`,
/// so axis labels fall on the integers.
fn level_label(levels: &[f64], at: f64) -> String {
    let i = at.round();
    if (at - i).abs() > 1e-6 || i < 0.0 {
        return String::new();
    }
    levels
        .get(i as usize)
        .map_or(String::new(), |v| format!("{v}"))
}
