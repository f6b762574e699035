//! PNG plots with an embedded font (DejaVu Sans), so no system fonts are needed.

use plotters::prelude::*;
use plotters::style::FontStyle;
use std::path::Path;
use std::sync::Once;

fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // Failure only means missing text; the plot itself still renders.
        let _ = plotters::style::register_font(
            "sans-serif",
            FontStyle::Normal,
            dejavu::sans::regular(),
        );
    });
}

/// A tick label for `v` on an axis spanning `span`: no rounding noise ("0", not "-1.388e-17"),
/// no needless decimals ("1000", not "1000.0" or "1.000e3"), and a short mantissa for very
/// small or large values ("1.5e-7").
pub fn tick(v: f64, span: f64) -> String {
    let span = span.abs();
    if !v.is_finite() {
        return String::new();
    }
    if v.abs() <= 1e-9 * span || v == 0.0 {
        return "0".into();
    }
    let trim = |s: String| -> String {
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    };
    if (1e-3..1e6).contains(&span) && v.abs() >= 1e-3 {
        // Enough decimals to tell ticks a tenth of the span apart.
        let decimals = (2.0 - (span.log10()).floor()).clamp(0.0, 6.0) as usize;
        return trim(format!("{v:.decimals$}"));
    }
    let s = format!("{v:.2e}");
    match s.split_once('e') {
        Some((m, e)) => format!("{}e{e}", trim(m.to_string())),
        None => s,
    }
}

fn err(path: &Path, e: impl std::fmt::Display) -> String {
    format!("cannot draw `{}`: {e}", path.display())
}

/// A curve `y(x)` with dashed vertical markers at `marks` (label, x), as the seed's figure 5.
pub struct LinePlot<'a> {
    pub title: &'a str,
    pub x_label: &'a str,
    pub y_label: &'a str,
    pub x: &'a [f64],
    pub y: &'a [f64],
    pub marks: &'a [(String, f64)],
}

pub fn line_plot(path: &Path, p: &LinePlot) -> Result<(), String> {
    register_font();
    super::prepare_output(path)?;
    let root = BitMapBackend::new(path, (1000, 600)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(path, e))?;
    let (x0, x1) = bounds(p.x);
    let (y0, y1) = bounds(p.y);
    let pad = 0.05 * (y1 - y0).max(1e-12);
    let mut chart = ChartBuilder::on(&root)
        .caption(p.title, ("sans-serif", 24))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(70)
        .build_cartesian_2d(x0..x1, (y0 - pad)..(y1 + pad))
        .map_err(|e| err(path, e))?;
    chart
        .configure_mesh()
        .x_desc(p.x_label)
        .y_desc(p.y_label)
        .x_label_formatter(&|v| tick(*v, x1 - x0))
        .y_label_formatter(&|v| tick(*v, y1 - y0))
        .label_style(("sans-serif", 15))
        .draw()
        .map_err(|e| err(path, e))?;
    chart
        .draw_series(LineSeries::new(
            p.x.iter().copied().zip(p.y.iter().copied()),
            BLUE.stroke_width(2),
        ))
        .map_err(|e| err(path, e))?;
    for (label, xm) in p.marks {
        let line = vec![(*xm, y0 - pad), (*xm, y1 + pad)];
        chart
            .draw_series(DashedLineSeries::new(line, 8, 6, RED.stroke_width(1)))
            .map_err(|e| err(path, e))?;
        chart
            .draw_series(std::iter::once(Text::new(
                label.clone(),
                (*xm, y1),
                ("sans-serif", 14).into_font().color(&RED),
            )))
            .map_err(|e| err(path, e))?;
    }
    root.present().map_err(|e| err(path, e))
}

/// Histogram of `values` in `bins` equal bins, with dashed markers (figure 6).
pub fn histogram(
    path: &Path,
    title: &str,
    x_label: &str,
    values: &[f64],
    bins: usize,
    marks: &[(String, f64)],
) -> Result<(), String> {
    register_font();
    super::prepare_output(path)?;
    let (x0, x1) = bounds(values);
    let width = (x1 - x0).max(1e-12) / bins as f64;
    let mut counts = vec![0u32; bins];
    for v in values {
        let b = (((v - x0) / width) as usize).min(bins - 1);
        counts[b] += 1;
    }
    let top = f64::from(*counts.iter().max().unwrap_or(&1)) * 1.1;
    let root = BitMapBackend::new(path, (1000, 600)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(path, e))?;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 24))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(70)
        .build_cartesian_2d(x0..x1, 0.0..top)
        .map_err(|e| err(path, e))?;
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc("samples")
        .x_label_formatter(&|v| tick(*v, x1 - x0))
        .y_label_formatter(&|v| tick(*v, top))
        .label_style(("sans-serif", 15))
        .draw()
        .map_err(|e| err(path, e))?;
    chart
        .draw_series(counts.iter().enumerate().map(|(i, &c)| {
            let a = x0 + i as f64 * width;
            Rectangle::new(
                [(a, 0.0), (a + width, f64::from(c))],
                BLUE.mix(0.6).filled(),
            )
        }))
        .map_err(|e| err(path, e))?;
    for (label, xm) in marks {
        chart
            .draw_series(DashedLineSeries::new(
                vec![(*xm, 0.0), (*xm, top)],
                8,
                6,
                RED.stroke_width(2),
            ))
            .map_err(|e| err(path, e))?;
        chart
            .draw_series(std::iter::once(Text::new(
                label.clone(),
                (*xm, top * 0.97),
                ("sans-serif", 14).into_font().color(&RED),
            )))
            .map_err(|e| err(path, e))?;
    }
    root.present().map_err(|e| err(path, e))
}

fn bounds(v: &[f64]) -> (f64, f64) {
    let lo = v
        .iter()
        .copied()
        .filter(|x| x.is_finite())
        .fold(f64::INFINITY, f64::min);
    let hi = v
        .iter()
        .copied()
        .filter(|x| x.is_finite())
        .fold(f64::NEG_INFINITY, f64::max);
    if lo.is_finite() && hi > lo {
        (lo, hi)
    } else {
        (0.0, 1.0)
    }
}

/// One panel of a stacked time-history plot.
pub struct Panel<'a> {
    pub y_label: &'a str,
    pub y: &'a [f64],
}

/// Panels sharing one x axis, stacked vertically (transient time histories).
pub fn stacked_plot(
    path: &Path,
    title: &str,
    x_label: &str,
    x: &[f64],
    panels: &[Panel],
) -> Result<(), String> {
    register_font();
    super::prepare_output(path)?;
    let height = 80 + 260 * panels.len() as u32;
    let root = BitMapBackend::new(path, (1100, height)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(path, e))?;
    let root = root
        .titled(title, ("sans-serif", 24))
        .map_err(|e| err(path, e))?;
    let areas = root.split_evenly((panels.len().max(1), 1));
    let (x0, x1) = bounds(x);
    for (area, p) in areas.iter().zip(panels) {
        let (y0, y1) = bounds(p.y);
        let pad = 0.05 * (y1 - y0).max(1e-30);
        let mut chart = ChartBuilder::on(area)
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(90)
            .build_cartesian_2d(x0..x1, (y0 - pad)..(y1 + pad))
            .map_err(|e| err(path, e))?;
        chart
            .configure_mesh()
            .x_desc(x_label)
            .y_desc(p.y_label)
            .x_label_formatter(&|v| tick(*v, x1 - x0))
            .y_label_formatter(&|v| tick(*v, y1 - y0))
            .label_style(("sans-serif", 14))
            .draw()
            .map_err(|e| err(path, e))?;
        chart
            .draw_series(LineSeries::new(
                x.iter().copied().zip(p.y.iter().copied()),
                BLUE.stroke_width(1),
            ))
            .map_err(|e| err(path, e))?;
    }
    root.present().map_err(|e| err(path, e))
}

/// A colour map `z[i][j]` over `x[i]` (columns) and `y[j]` (rows): order maps and
/// spectrograms. Values are clipped to `[z_max - range, z_max]`; a colour bar beside it, and
/// labelled lines `y = slope x` over it (orders).
pub struct HeatMap<'a> {
    pub title: &'a str,
    pub x_label: &'a str,
    pub y_label: &'a str,
    /// The colour bar's label (the quantity and unit of `z`).
    pub z_label: &'a str,
    pub x: &'a [f64],
    pub y: &'a [f64],
    pub z: &'a [Vec<f64>],
    pub range: f64,
    /// (label, slope): order lines.
    pub lines: &'a [(String, f64)],
}

/// The colour of the fraction `s` (0 to 1) of a heat map's range: dark blue to yellow.
fn heat_colour(s: f64) -> HSLColor {
    HSLColor(0.7 * (1.0 - s), 0.9, 0.15 + 0.5 * s)
}

pub fn heat_map(path: &Path, h: &HeatMap) -> Result<(), String> {
    register_font();
    super::prepare_output(path)?;
    let canvas = BitMapBackend::new(path, (1200, 700)).into_drawing_area();
    canvas.fill(&WHITE).map_err(|e| err(path, e))?;
    let (root, bar) = canvas.split_horizontally(1080);
    let (x0, x1) = bounds(h.x);
    let (y0, y1) = bounds(h.y);
    let mut chart = ChartBuilder::on(&root)
        .caption(h.title, ("sans-serif", 24))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(80)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(|e| err(path, e))?;
    chart
        .configure_mesh()
        .x_desc(h.x_label)
        .y_desc(h.y_label)
        .x_label_formatter(&|v| tick(*v, x1 - x0))
        .y_label_formatter(&|v| tick(*v, y1 - y0))
        .label_style(("sans-serif", 15))
        .disable_mesh()
        .draw()
        .map_err(|e| err(path, e))?;
    let z_max =
        h.z.iter()
            .flatten()
            .copied()
            .filter(|v| v.is_finite())
            .fold(f64::NEG_INFINITY, f64::max);
    let dx = (x1 - x0) / h.x.len().max(1) as f64;
    let dy = (y1 - y0) / h.y.len().max(1) as f64;
    let cells = h.x.iter().enumerate().flat_map(|(i, &xi)| {
        h.y.iter().enumerate().map(move |(j, &yj)| {
            let v = h.z[i][j];
            let s = ((v - (z_max - h.range)) / h.range).clamp(0.0, 1.0);
            let color = heat_colour(s);
            Rectangle::new(
                [
                    (xi - 0.55 * dx, yj - 0.55 * dy),
                    (xi + 0.55 * dx, yj + 0.55 * dy),
                ],
                color.filled(),
            )
        })
    });
    chart.draw_series(cells).map_err(|e| err(path, e))?;
    for (label, slope) in h.lines {
        let end = x1.min(y1 / slope);
        chart
            .draw_series(DashedLineSeries::new(
                vec![(x0, x0 * slope), (end, end * slope)],
                8,
                5,
                WHITE.stroke_width(1),
            ))
            .map_err(|e| err(path, e))?;
        chart
            .draw_series(std::iter::once(Text::new(
                label.clone(),
                (0.9 * end, 0.96 * end * slope),
                ("sans-serif", 14).into_font().color(&WHITE),
            )))
            .map_err(|e| err(path, e))?;
    }
    colour_bar(path, &bar, z_max - h.range, z_max, h.z_label)?;
    canvas.present().map_err(|e| err(path, e))
}

/// A vertical colour bar from `lo` to `hi` with its tick labels and `label`.
fn colour_bar(
    path: &Path,
    area: &DrawingArea<BitMapBackend, plotters::coord::Shift>,
    lo: f64,
    hi: f64,
    label: &str,
) -> Result<(), String> {
    let mut chart = ChartBuilder::on(area)
        .margin_top(60)
        .margin_bottom(60)
        .margin_right(10)
        .y_label_area_size(0)
        .right_y_label_area_size(55)
        .build_cartesian_2d(0.0..1.0, lo..hi)
        .map_err(|e| err(path, e))?
        .set_secondary_coord(0.0..1.0, lo..hi);
    chart
        .configure_secondary_axes()
        .y_desc(label)
        .y_label_formatter(&|v| tick(*v, hi - lo))
        .label_style(("sans-serif", 13))
        .draw()
        .map_err(|e| err(path, e))?;
    let steps = 120;
    chart
        .draw_series((0..steps).map(|k| {
            let (a, b) = (k as f64 / steps as f64, (k + 1) as f64 / steps as f64);
            Rectangle::new(
                [(0.0, lo + a * (hi - lo)), (1.0, lo + b * (hi - lo))],
                heat_colour(0.5 * (a + b)).filled(),
            )
        }))
        .map_err(|e| err(path, e))?;
    Ok(())
}

/// A Campbell diagram: natural frequencies (horizontal, labelled by mode), order lines through
/// the origin (labelled at their end) and circles at the crossings.
pub struct CampbellPlot<'a> {
    pub title: &'a str,
    pub rpm: (f64, f64),
    pub f_max: f64,
    pub modes: &'a [f64],
    /// (label, Hz per rpm)
    pub orders: &'a [(String, f64)],
    /// (rpm, Hz)
    pub crossings: &'a [(f64, f64)],
}

pub fn campbell_plot(path: &Path, p: &CampbellPlot) -> Result<(), String> {
    register_font();
    super::prepare_output(path)?;
    let root = BitMapBackend::new(path, (1100, 750)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(path, e))?;
    let (r0, r1) = p.rpm;
    let mut chart = ChartBuilder::on(&root)
        .caption(p.title, ("sans-serif", 24))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(70)
        .build_cartesian_2d(r0..r1, 0.0..p.f_max)
        .map_err(|e| err(path, e))?;
    chart
        .configure_mesh()
        .x_desc("input speed [rpm]")
        .y_desc("frequency [Hz]")
        .x_label_formatter(&|v| format!("{v:.0}"))
        .y_label_formatter(&|v| format!("{v:.0}"))
        .label_style(("sans-serif", 15))
        .draw()
        .map_err(|e| err(path, e))?;
    let grey = RGBColor(110, 110, 110);
    for (k, &f) in p.modes.iter().enumerate().filter(|(_, f)| **f < p.f_max) {
        chart
            .draw_series(DashedLineSeries::new(
                vec![(r0, f), (r1, f)],
                6,
                4,
                grey.stroke_width(1),
            ))
            .map_err(|e| err(path, e))?;
        chart
            .draw_series(std::iter::once(Text::new(
                format!("mode {}: {f:.1} Hz", k + 1),
                (r0 + 0.01 * (r1 - r0), f),
                ("sans-serif", 13).into_font().color(&grey),
            )))
            .map_err(|e| err(path, e))?;
    }
    for (i, (label, slope)) in p.orders.iter().enumerate() {
        // Dark colours, readable as text on white.
        const DARK: [RGBColor; 6] = [
            RGBColor(31, 119, 180),
            RGBColor(214, 39, 40),
            RGBColor(44, 140, 44),
            RGBColor(148, 103, 189),
            RGBColor(140, 86, 75),
            RGBColor(227, 119, 194),
        ];
        let colour = DARK[i % DARK.len()];
        // The line to where it leaves the plot, labelled there; sidebands thin and unlabelled
        // (they lie beside their mesh order).
        let end = r1.min(p.f_max / slope);
        let sideband = label.contains(" GMF + ") || label.contains(" GMF - ");
        chart
            .draw_series(LineSeries::new(
                vec![(r0, r0 * slope), (end, end * slope)],
                colour.stroke_width(if sideband { 1 } else { 2 }),
            ))
            .map_err(|e| err(path, e))?;
        if sideband {
            continue;
        }
        chart
            .draw_series(std::iter::once(Text::new(
                label.clone(),
                (0.93 * end, 0.97 * end * slope),
                ("sans-serif", 13).into_font().color(&colour),
            )))
            .map_err(|e| err(path, e))?;
    }
    chart
        .draw_series(
            p.crossings
                .iter()
                .filter(|(_, f)| *f < p.f_max)
                .map(|&(r, f)| Circle::new((r, f), 5, BLACK.stroke_width(2))),
        )
        .map_err(|e| err(path, e))?;
    root.present().map_err(|e| err(path, e))
}

/// A labelled curve of a [`series_plot`].
pub struct Series {
    pub label: String,
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    pub dashed: bool,
}

/// Several curves on one pair of axes with a legend (order cuts). A dashed curve takes the
/// colour of the solid one before it (the same quantity by another method).
pub fn series_plot(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series],
) -> Result<(), String> {
    register_font();
    super::prepare_output(path)?;
    let root = BitMapBackend::new(path, (1100, 650)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(path, e))?;
    let xs: Vec<f64> = series.iter().flat_map(|s| s.x.iter().copied()).collect();
    let ys: Vec<f64> = series
        .iter()
        .flat_map(|s| s.y.iter().copied())
        .filter(|y| y.is_finite())
        .collect();
    let (x0, x1) = bounds(&xs);
    let (y0, y1) = bounds(&ys);
    let pad = 0.05 * (y1 - y0).max(1e-12);
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 24))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(70)
        .build_cartesian_2d(x0..x1, (y0 - pad)..(y1 + pad))
        .map_err(|e| err(path, e))?;
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc(y_label)
        .x_label_formatter(&|v| format!("{v:.0}"))
        .y_label_formatter(&|v| format!("{v:.0}"))
        .label_style(("sans-serif", 15))
        .draw()
        .map_err(|e| err(path, e))?;
    const COLOURS: [RGBColor; 5] = [
        RGBColor(31, 119, 180),
        RGBColor(214, 39, 40),
        RGBColor(44, 140, 44),
        RGBColor(60, 60, 60),
        RGBColor(148, 103, 189),
    ];
    // Solid curves take the next colour, dashed ones the last.
    let mut solid = 0usize;
    for s in series {
        solid += usize::from(!s.dashed);
        let colour = COLOURS[solid.saturating_sub(1) % COLOURS.len()];
        let points: Vec<(f64, f64)> =
            s.x.iter()
                .copied()
                .zip(s.y.iter().copied())
                .filter(|(_, y)| y.is_finite())
                .collect();
        let drawn = if s.dashed {
            chart
                .draw_series(DashedLineSeries::new(points, 8, 5, colour.stroke_width(1)))
                .map_err(|e| err(path, e))?
        } else {
            chart
                .draw_series(LineSeries::new(points, colour.stroke_width(2)))
                .map_err(|e| err(path, e))?
        };
        drawn.label(s.label.clone()).legend(move |(x, y)| {
            PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2))
        });
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 14))
        .position(SeriesLabelPosition::LowerRight)
        .draw()
        .map_err(|e| err(path, e))?;
    root.present().map_err(|e| err(path, e))
}

#[cfg(test)]
mod tests {
    use super::tick;

    #[test]
    fn tick_labels_have_no_artefacts() {
        // The artefacts users saw: "1000.0", "-1.388e-17", "6.000e3".
        assert_eq!(tick(1000.0, 5000.0), "1000");
        assert_eq!(tick(-1.388e-17, 2e-7), "0");
        assert_eq!(tick(6000.0, 6000.0), "6000");
        assert_eq!(tick(1.5e-7, 4e-7), "1.5e-7");
        assert_eq!(tick(-2.0e-7, 4e-7), "-2e-7");
        assert_eq!(tick(0.25, 1.0), "0.25");
        assert_eq!(tick(71.5, 40.0), "71.5");
        assert_eq!(tick(0.0, 1.0), "0");
    }
}
