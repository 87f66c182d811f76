//! Heat-map PNG (e.g. a time–frequency map): a grid of values drawn as coloured cells
//! with a colour bar.

use plotters::prelude::*;
use std::path::Path;

/// A grid `z[i][j]` at `x[j]` (columns) and `y[i]` (rows), cell centres, equally spaced.
pub struct Grid<'a> {
    pub x: &'a [f64],
    pub y: &'a [f64],
    pub z: &'a [Vec<f64>],
}

/// Viridis-like colour of t ∈ [0, 1] (piecewise linear through five viridis anchors).
fn colour(t: f64) -> RGBColor {
    const A: [(f64, f64, f64); 5] = [
        (68., 1., 84.),
        (59., 82., 139.),
        (33., 145., 140.),
        (94., 201., 98.),
        (253., 231., 37.),
    ];
    let t = t.clamp(0.0, 1.0) * 4.0;
    let i = (t.floor() as usize).min(3);
    let f = t - i as f64;
    let l = |a: f64, b: f64| (a + (b - a) * f) as u8;
    RGBColor(
        l(A[i].0, A[i + 1].0),
        l(A[i].1, A[i + 1].1),
        l(A[i].2, A[i + 1].2),
    )
}

/// Draw `grid` with labels; `z_label` names the colour scale (with unit).
pub fn heatmap(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    z_label: &str,
    grid: &Grid,
) -> Result<(), String> {
    super::plot::register_font();
    let root = BitMapBackend::new(path, (1100, 600)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let root = root
        .titled(title, ("sans-serif", 22))
        .map_err(|e| e.to_string())?;
    let (main, bar) = root.split_horizontally(980);
    let (nx, ny) = (grid.x.len(), grid.y.len());
    if nx < 2 || ny < 2 {
        return Err("heat map needs at least 2×2 cells".into());
    }
    let (dx, dy) = (grid.x[1] - grid.x[0], grid.y[1] - grid.y[0]);
    let (x0, x1) = (grid.x[0] - dx / 2.0, grid.x[nx - 1] + dx / 2.0);
    let (y0, y1) = (grid.y[0] - dy / 2.0, grid.y[ny - 1] + dy / 2.0);
    let finite = grid.z.iter().flatten().copied().filter(|v| v.is_finite());
    let (lo, hi) = finite.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
        (a.min(v), b.max(v))
    });
    let span = if hi > lo { hi - lo } else { 1.0 };
    let mut chart = ChartBuilder::on(&main)
        .margin(10)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc(x_label)
        .y_desc(y_label)
        .label_style(("sans-serif", 14))
        .draw()
        .map_err(|e| e.to_string())?;
    let cells = (0..ny)
        .flat_map(|i| (0..nx).map(move |j| (i, j)))
        .map(|(i, j)| {
            let (cx, cy) = (grid.x[j], grid.y[i]);
            Rectangle::new(
                [
                    (cx - dx / 2.0, cy - dy / 2.0),
                    (cx + dx / 2.0, cy + dy / 2.0),
                ],
                colour((grid.z[i][j] - lo) / span).filled(),
            )
        });
    chart.draw_series(cells).map_err(|e| e.to_string())?;
    let mut cb = ChartBuilder::on(&bar)
        .margin_top(10)
        .margin_bottom(50)
        .y_label_area_size(0)
        .right_y_label_area_size(60)
        .build_cartesian_2d(0.0..1.0, lo..(lo + span))
        .map_err(|e| e.to_string())?;
    cb.configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_desc(z_label)
        .label_style(("sans-serif", 12))
        .draw()
        .map_err(|e| e.to_string())?;
    let steps = 64;
    cb.draw_series((0..steps).map(|k| {
        let a = lo + span * k as f64 / steps as f64;
        let b = lo + span * (k + 1) as f64 / steps as f64;
        Rectangle::new(
            [(0.0, a), (1.0, b)],
            colour((k as f64 + 0.5) / steps as f64).filled(),
        )
    }))
    .map_err(|e| e.to_string())?;
    root.present().map_err(|e| e.to_string())
}
