//! Line charts as PNG (Fig. 5, Fig. 6, loss curves), with an embedded font so nothing depends on
//! the system's fonts.

use std::path::Path;
use std::sync::Once;

use plotters::coord::Shift;
use plotters::prelude::*;

/// DejaVu Sans (Bitstream Vera licence, see `assets/DejaVu-LICENSE`).
const FONT: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");

/// Errors of drawing a chart.
#[derive(Debug, thiserror::Error)]
#[error("{path}: cannot draw chart: {reason}")]
pub struct PlotError {
    /// Output file.
    pub path: String,
    /// What failed.
    pub reason: String,
}

const COLORS: [RGBColor; 8] = [
    RGBColor(60, 170, 80),
    RGBColor(60, 110, 210),
    RGBColor(235, 140, 40),
    RGBColor(200, 60, 190),
    RGBColor(120, 120, 120),
    RGBColor(200, 40, 40),
    RGBColor(20, 20, 20),
    RGBColor(40, 180, 190),
];

fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // Registration only fails for fonts ab_glyph cannot parse; the embedded one parses.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

/// Draws named series of (x, y) points as lines on one chart (y from 0 to 100 when all values fit).
pub fn line_chart(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[(String, Vec<(f64, f64)>)],
) -> Result<(), PlotError> {
    draw_lines(path, title, x_label, y_label, series, true)
}

/// Like [`line_chart`] but y always spans 0 to just above the largest value (losses, times).
pub fn line_chart_fitted(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[(String, Vec<(f64, f64)>)],
) -> Result<(), PlotError> {
    draw_lines(path, title, x_label, y_label, series, false)
}

fn draw_lines(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[(String, Vec<(f64, f64)>)],
    percent_axis: bool,
) -> Result<(), PlotError> {
    register_font();
    let err = |e: &dyn std::fmt::Display| plot_error(path, e);
    let finite = || {
        series
            .iter()
            .flat_map(|(_, s)| s.iter())
            .filter(|(x, y)| x.is_finite() && y.is_finite())
    };
    let (x0, x1) = finite().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), (x, _)| {
        (a.min(*x), b.max(*x))
    });
    let y1 = finite().fold(0.0f64, |m, (_, y)| m.max(*y));
    let (x0, x1) = if x0.is_finite() && x1 > x0 {
        (x0, x1)
    } else {
        (0.0, 1.0)
    };
    let y1 = if percent_axis && y1 <= 100.0 {
        100.0
    } else if y1 > 0.0 {
        y1 * 1.05
    } else {
        1.0
    };
    draw_png(path, (900, 600), |root| {
        let mut chart = ChartBuilder::on(root)
            .caption(title, ("sans-serif", 22))
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(60)
            .build_cartesian_2d(x0..x1, 0.0..y1)
            .map_err(|e| err(&e))?;
        chart
            .configure_mesh()
            .x_desc(x_label)
            .y_desc(y_label)
            .label_style(("sans-serif", 15))
            .draw()
            .map_err(|e| err(&e))?;
        for (k, (name, points)) in series.iter().enumerate() {
            let color = COLORS[k % COLORS.len()];
            chart
                .draw_series(LineSeries::new(
                    points
                        .iter()
                        .copied()
                        .filter(|(x, y)| x.is_finite() && y.is_finite()),
                    color.stroke_width(3),
                ))
                .map_err(|e| err(&e))?
                .label(name.clone())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(3))
                });
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .label_font(("sans-serif", 15))
            .position(SeriesLabelPosition::LowerRight)
            .draw()
            .map_err(|e| err(&e))?;
        Ok(())
    })
}

/// Draws `values` (row-major, `rows × cols`, in [0, 1]) as a heat map with a colour bar: the
/// ranking over the base grid (paper Fig. 7b). Row 0 is drawn at the bottom (nearest the object
/// when rows count outward).
pub fn heat_map(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    rows: usize,
    cols: usize,
    values: &[f64],
) -> Result<(), PlotError> {
    register_font();
    let err = |e: &dyn std::fmt::Display| plot_error(path, e);
    if values.len() != rows * cols {
        return Err(err(&format!(
            "expected {} values, got {}",
            rows * cols,
            values.len()
        )));
    }
    draw_png(path, (760, 560), |root| {
        let mut chart = ChartBuilder::on(root)
            .caption(title, ("sans-serif", 20))
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(55)
            .build_cartesian_2d(0..cols as i32, 0..rows as i32)
            .map_err(|e| err(&e))?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc(x_label)
            .y_desc(y_label)
            .label_style(("sans-serif", 14))
            .draw()
            .map_err(|e| err(&e))?;
        chart
            .draw_series((0..rows).flat_map(|r| {
                (0..cols).map(move |c| {
                    let v = values[r * cols + c].clamp(0.0, 1.0);
                    let color = viridis(v);
                    Rectangle::new(
                        [(c as i32, r as i32), (c as i32 + 1, r as i32 + 1)],
                        color.filled(),
                    )
                })
            }))
            .map_err(|e| err(&e))?;
        Ok(())
    })
}

/// The error of drawing the chart at `path`.
fn plot_error(path: &Path, reason: &dyn std::fmt::Display) -> PlotError {
    PlotError {
        path: path.display().to_string(),
        reason: reason.to_string(),
    }
}

/// Draws with `draw` on a white canvas of `size` in memory and writes it to `path` as PNG with
/// `image`'s encoder (plotters' own encoder would build a second, older version of `image`).
fn draw_png(
    path: &Path,
    size: (u32, u32),
    draw: impl FnOnce(&DrawingArea<BitMapBackend<'_>, Shift>) -> Result<(), PlotError>,
) -> Result<(), PlotError> {
    let err = |e: &dyn std::fmt::Display| plot_error(path, e);
    let mut canvas = image::RgbImage::new(size.0, size.1);
    {
        let root = BitMapBackend::with_buffer(canvas.as_mut(), size).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(&e))?;
        draw(&root)?;
        root.present().map_err(|e| err(&e))?;
    }
    canvas
        .save_with_format(path, image::ImageFormat::Png)
        .map_err(|e| err(&e))
}

/// A five-stop approximation of matplotlib's viridis colour map (`v` in [0, 1]).
fn viridis(v: f64) -> RGBColor {
    const STOPS: [[f64; 3]; 5] = [
        [68.0, 1.0, 84.0],
        [59.0, 82.0, 139.0],
        [33.0, 145.0, 140.0],
        [94.0, 201.0, 98.0],
        [253.0, 231.0, 37.0],
    ];
    let x = v.clamp(0.0, 1.0) * 4.0;
    let i = (x.floor() as usize).min(3);
    let f = x - i as f64;
    let c = |k: usize| (STOPS[i][k] * (1.0 - f) + STOPS[i + 1][k] * f).round() as u8;
    RGBColor(c(0), c(1), c(2))
}

/// Writes `labels` (top y in pixels, text) at x = `left` onto `image`, in the embedded font.
pub fn draw_labels(image: &mut image::RgbImage, left: i32, labels: &[(i32, &str)]) {
    register_font();
    let (w, h) = image.dimensions();
    let area = BitMapBackend::with_buffer(image.as_mut(), (w, h)).into_drawing_area();
    let style = TextStyle::from(("sans-serif", 14).into_font()).color(&BLACK);
    for (top, text) in labels {
        // Drawing text into an in-memory buffer fails only for glyphs the font lacks.
        let _ = area.draw_text(text, &style, (left, *top));
    }
    let _ = area.present();
}
