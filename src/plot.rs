//! Figures as PNG and SVG (plotters, with a bundled font so no system fonts are needed).

use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// DejaVu Sans (Bitstream Vera licence, `assets/fonts/DejaVuSans-LICENSE.txt`).
static FONT: &[u8] = include_bytes!("../assets/fonts/DejaVuSans.ttf");

/// Registers the bundled font as "sans-serif".
///
/// Bitmap text sizes are kept even: plotters (0.3.7, ab_glyph) places each glyph at
/// `(size / 2 + top) as i32`, which truncates an odd size's half pixel in opposite
/// directions for tall glyphs and for the full stop, lifting the decimal point of
/// tick labels off the baseline ("1·5").
pub fn register_font() -> Result<(), String> {
    plotters::style::register_font("sans-serif", FontStyle::Normal, FONT)
        .map_err(|_| "the bundled font could not be read".to_string())
}

/// One curve of a line plot.
#[derive(Debug, Clone)]
pub struct Series {
    /// Legend text.
    pub label: String,
    /// Points (x, y); NaN points are skipped.
    pub points: Vec<(f64, f64)>,
}

/// A closed polyline drawing a diamond of half-widths (dx, dy) centred on (x, y): a
/// marker as a series (e.g. a paper's stated value on a simulated curve). A diamond,
/// not an ×: plotters joins wide polylines with miters, and the 180° turns of an ×
/// drawn as one polyline become long spikes.
pub fn diamond(x: f64, y: f64, dx: f64, dy: f64) -> Vec<(f64, f64)> {
    vec![(x - dx, y), (x, y + dy), (x + dx, y), (x, y - dy), (x - dx, y)]
}

/// A panel: title, axis labels and curves.
#[derive(Debug, Clone)]
pub struct Panel {
    /// Caption of the panel.
    pub title: String,
    /// x axis label.
    pub x_label: String,
    /// y axis label.
    pub y_label: String,
    /// Curves.
    pub series: Vec<Series>,
    /// Draw a circle of this radius around the origin and keep the axes square (loci plots).
    pub circle: Option<f64>,
}

const COLORS: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
];

fn bounds(p: &Panel) -> ((f64, f64), (f64, f64)) {
    if let Some(r) = p.circle {
        let m = 1.1 * r;
        return ((-m, m), (-m, m));
    }
    let pts = p
        .series
        .iter()
        .flat_map(|s| s.points.iter())
        .filter(|(x, y)| x.is_finite() && y.is_finite());
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for (x, y) in pts {
        x0 = x0.min(*x);
        x1 = x1.max(*x);
        y0 = y0.min(*y);
        y1 = y1.max(*y);
    }
    if x0 > x1 {
        return ((0.0, 1.0), (0.0, 1.0));
    }
    let pad = |a: f64, b: f64| {
        let d = if (b - a).abs() > 0.0 {
            0.06 * (b - a)
        } else {
            0.5 * a.abs().max(1.0)
        };
        (a - d, b + d)
    };
    (pad(x0, x1), pad(y0, y1))
}

/// A tick label: the shortest decimal that reads back as the tick (100, 1.5, 0.25),
/// rounded to 12 significant digits so float steps do not show (0.30000000000000004).
fn tick(v: f64) -> String {
    let r: f64 = format!("{v:.11e}").parse().unwrap_or(v);
    format!("{r}")
}

fn draw_panel<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, p: &Panel) -> Result<(), String> {
    let e = |x: DrawingAreaErrorKind<DB::ErrorType>| x.to_string();
    let ((x0, x1), (y0, y1)) = bounds(p);
    let mut chart = ChartBuilder::on(area)
        .caption(&p.title, ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(e)?;
    chart
        .configure_mesh()
        .x_desc(p.x_label.as_str())
        .y_desc(p.y_label.as_str())
        .label_style(("sans-serif", 14))
        .x_label_formatter(&|v| tick(*v))
        .y_label_formatter(&|v| tick(*v))
        .draw()
        .map_err(e)?;
    if let Some(r) = p.circle {
        let circle: Vec<(f64, f64)> = (0..=200)
            .map(|i| {
                let t = 2.0 * std::f64::consts::PI * i as f64 / 200.0;
                (r * t.cos(), r * t.sin())
            })
            .collect();
        chart
            .draw_series(LineSeries::new(circle, BLACK.stroke_width(2)))
            .map_err(e)?;
    }
    for (i, s) in p.series.iter().enumerate() {
        let color = COLORS[i % COLORS.len()];
        let pts: Vec<(f64, f64)> = s
            .points
            .iter()
            .cloned()
            .filter(|(x, y)| x.is_finite() && y.is_finite())
            .collect();
        chart
            .draw_series(LineSeries::new(pts.clone(), color.stroke_width(2)))
            .map_err(e)?
            .label(s.label.as_str())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(2)));
        if p.circle.is_some() {
            chart
                .draw_series(pts.iter().map(|&q| Circle::new(q, 3, color.filled())))
                .map_err(e)?;
        }
    }
    if p.series.len() > 1 || p.series.first().is_some_and(|s| !s.label.is_empty()) {
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperLeft)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 14))
            .draw()
            .map_err(e)?;
    }
    Ok(())
}

fn draw_all<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, panels: &[Panel], cols: usize) -> Result<(), String> {
    root.fill(&WHITE).map_err(|x| x.to_string())?;
    let rows = panels.len().div_ceil(cols);
    let areas = root.split_evenly((rows, cols));
    for (a, p) in areas.iter().zip(panels) {
        draw_panel(a, p)?;
    }
    root.present().map_err(|x| x.to_string())
}

/// Writes `panels` on a grid of `cols` columns to `<stem>.png` and `<stem>.svg`.
pub fn write_figure(stem: &Path, panels: &[Panel], cols: usize, size: (u32, u32)) -> Result<(), String> {
    register_font()?;
    let png = stem.with_extension("png");
    let svg = stem.with_extension("svg");
    draw_all(BitMapBackend::new(&png, size).into_drawing_area(), panels, cols)
        .map_err(|m| format!("{}: {m}", png.display()))?;
    draw_all(SVGBackend::new(&svg, size).into_drawing_area(), panels, cols)
        .map_err(|m| format!("{}: {m}", svg.display()))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    #[test]
    fn tick_labels_are_short() {
        assert_eq!(super::tick(100.0), "100");
        assert_eq!(super::tick(1.5), "1.5");
        assert_eq!(super::tick(0.1 + 0.2), "0.3");
        assert_eq!(super::tick(-0.25), "-0.25");
    }
}
