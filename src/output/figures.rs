//! Figures like the paper's: Fig. 7 (a vorticity map with velocity vectors) and Fig. 10
//! (Uₛ and Uₛ ∂Uₛ/∂s along the surface), each as PNG and SVG (plotters).
//!
//! Text needs a TrueType font: DejaVu Sans from the system (`fonts-dejavu-core`, which
//! `make deps` installs). Without it the figures are skipped with a warning, never the run.
use crate::grid::Grid;
use crate::real::{Real, Vec2};
use plotters::prelude::*;
use std::path::Path;
use std::sync::OnceLock;

const FONT_PATHS: [&str; 3] = [
    "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/TTF/DejaVuSans.ttf",
    "/usr/share/fonts/dejavu/DejaVuSans.ttf",
];

/// Register a sans-serif font once; false when none is found.
pub fn font_ready() -> bool {
    static READY: OnceLock<bool> = OnceLock::new();
    *READY.get_or_init(|| {
        for p in FONT_PATHS {
            if let Ok(bytes) = std::fs::read(p) {
                let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
                if plotters::style::register_font("sans-serif", FontStyle::Normal, bytes).is_ok() {
                    return true;
                }
            }
        }
        tracing::warn!("no DejaVuSans.ttf found (install fonts-dejavu-core): figures skipped");
        false
    })
}

/// Blue–white–red for values in [−1, 1]; grey for NaN.
fn diverging(v: Real) -> RGBColor {
    if !v.is_finite() {
        return RGBColor(225, 225, 225);
    }
    let v = v.clamp(-1.0, 1.0);
    let (a, b) = if v >= 0.0 {
        ((178.0, 24.0, 43.0), v)
    } else {
        ((33.0, 102.0, 172.0), -v)
    };
    let mix = |c: f64| (255.0 + (c - 255.0) * b) as u8;
    RGBColor(mix(a.0), mix(a.1), mix(a.2))
}

/// A figure drawn, or why not.
pub type DrawResult = Result<(), String>;

/// Name the file in a drawing error (a full disk shows up as a backend error).
fn at(path: &Path) -> impl Fn(String) -> String + '_ {
    move |m| format!("{}: {m}", path.display())
}

fn e<E: std::fmt::Debug>(x: E) -> String {
    format!("figure: {x:?}")
}

fn robust_max(v: &[Real]) -> Real {
    let mut a: Vec<Real> = v
        .iter()
        .filter(|x| x.is_finite())
        .map(|x| x.abs())
        .collect();
    if a.is_empty() {
        return 1.0;
    }
    a.sort_by(|x, y| x.total_cmp(y));
    a[(0.98 * (a.len() - 1) as Real) as usize].max(1e-12)
}

#[allow(clippy::too_many_arguments)]
fn draw_map<DB: DrawingBackend>(
    root: DrawingArea<DB, plotters::coord::Shift>,
    g: &Grid,
    omega: &[Real],
    label: &str,
    u: &[Real],
    w: &[Real],
    title: &str,
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(e)?;
    let (x0, x1) = (g.x(0), g.x(g.nx - 1));
    let (z0, z1) = (g.z(0), g.z(g.nz - 1));
    let scale = robust_max(omega);
    let (main, bar) = root.split_horizontally(root.dim_in_pixel().0 - 110);
    let mut chart = ChartBuilder::on(&main)
        .caption(title, ("sans-serif", 18))
        .margin(10)
        .x_label_area_size(40)
        .y_label_area_size(55)
        .build_cartesian_2d(x0..x1, z0..z1)
        .map_err(e)?;
    chart
        .configure_mesh()
        .x_desc("x (m)")
        .y_desc("z (m)")
        .label_style(("sans-serif", 14))
        .axis_desc_style(("sans-serif", 16))
        .disable_mesh()
        .draw()
        .map_err(e)?;
    let (hx, hz) = (0.5 * g.spacing[0], 0.5 * g.spacing[1]);
    chart
        .draw_series((0..g.len()).map(|k| {
            let p = g.node(k);
            Rectangle::new(
                [(p[0] - hx, p[1] - hz), (p[0] + hx, p[1] + hz)],
                diverging(omega[k] / scale).filled(),
            )
        }))
        .map_err(e)?;
    // Vectors on a sparse subset of nodes, scaled so the largest is 4 node spacings.
    let step = (g.nx.max(g.nz) / 30).max(1);
    let vmax = u
        .iter()
        .zip(w)
        .filter(|(a, b)| a.is_finite() && b.is_finite())
        .map(|(a, b)| (a * a + b * b).sqrt())
        .fold(0.0, Real::max)
        .max(1e-12);
    let len = 4.0 * g.spacing[0] * step as Real / vmax;
    let mut arrows = Vec::new();
    for j in (0..g.nz).step_by(step) {
        for i in (0..g.nx).step_by(step) {
            let k = j * g.nx + i;
            if u[k].is_finite() && w[k].is_finite() {
                let p = g.node(k);
                arrows.push(PathElement::new(
                    vec![(p[0], p[1]), (p[0] + len * u[k], p[1] + len * w[k])],
                    BLACK,
                ));
            }
        }
    }
    chart.draw_series(arrows).map_err(e)?;
    // Colour bar.
    let mut cb = ChartBuilder::on(&bar)
        .margin_top(40)
        .margin_bottom(50)
        .margin_right(10)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..1.0, -scale..scale)
        .map_err(e)?;
    cb.configure_mesh()
        .disable_x_axis()
        .disable_mesh()
        .y_desc(label)
        .label_style(("sans-serif", 14))
        .axis_desc_style(("sans-serif", 16))
        .draw()
        .map_err(e)?;
    let n = 100;
    cb.draw_series((0..n).map(|k| {
        let a = -scale + 2.0 * scale * k as Real / n as Real;
        let b = a + 2.0 * scale / n as Real;
        Rectangle::new(
            [(0.0, a), (1.0, b)],
            diverging(0.5 * (a + b) / scale).filled(),
        )
    }))
    .map_err(e)?;
    root.present().map_err(e)
}

/// Fig. 7-like map of `omega` with (u, w) vectors: `stem.png` and `stem.svg`.
pub fn vorticity_map(
    stem: &Path,
    g: &Grid,
    omega: &[Real],
    u: &[Real],
    w: &[Real],
    title: &str,
) -> DrawResult {
    field_map(stem, g, omega, "ω (1/s)", u, w, title)
}

/// A signed field on a grid in a diverging colour scale (colour bar `label`) with (u, w)
/// vectors: `stem.png` and `stem.svg`.
pub fn field_map(
    stem: &Path,
    g: &Grid,
    field: &[Real],
    label: &str,
    u: &[Real],
    w: &[Real],
    title: &str,
) -> DrawResult {
    let omega = field;
    if !font_ready() || g.nx < 2 || g.nz < 2 {
        return Ok(());
    }
    let aspect = ((g.z(g.nz - 1) - g.z(0)) / (g.x(g.nx - 1) - g.x(0))).clamp(0.15, 1.5);
    let w_px = 1200u32;
    let h_px = ((w_px - 180) as Real * aspect) as u32 + 110;
    let [png, svg] = tmp_names(stem);
    draw_map(
        BitMapBackend::new(&png, (w_px, h_px)).into_drawing_area(),
        g,
        omega,
        label,
        u,
        w,
        title,
    )
    .map_err(at(&png))?;
    draw_map(
        SVGBackend::new(&svg, (w_px, h_px)).into_drawing_area(),
        g,
        omega,
        label,
        u,
        w,
        title,
    )
    .map_err(at(&svg))?;
    rename_into_place(stem)
}

/// Temporary names of `stem.png` and `stem.svg` (the extension still tells plotters the
/// format); [`rename_into_place`] gives them their final names once drawn.
fn tmp_names(stem: &Path) -> [std::path::PathBuf; 2] {
    ["png", "svg"].map(|e| crate::durable::part_path(&stem.with_extension(e)))
}

fn rename_into_place(stem: &Path) -> DrawResult {
    for (tmp, e) in tmp_names(stem).iter().zip(["png", "svg"]) {
        let to = stem.with_extension(e);
        crate::durable::commit_part(tmp, &to).map_err(|err| format!("{}: {err}", to.display()))?;
    }
    Ok(())
}

/// One line of a Fig. 10-like plot: its surface points (x is plotted), Uₛ and Uₛ∂Uₛ/∂s.
#[derive(Debug, Clone, Copy)]
pub struct SurfaceCurve<'a> {
    /// Surface points (m).
    pub points: &'a [Vec2],
    /// Uₛ at them (m/s).
    pub us: &'a [Real],
    /// Uₛ∂Uₛ/∂s at them (m/s²).
    pub conv: &'a [Real],
}

fn draw_curves<DB: DrawingBackend>(
    root: DrawingArea<DB, plotters::coord::Shift>,
    curves: &[(String, SurfaceCurve)],
    title: &str,
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(e)?;
    let root = root.titled(title, ("sans-serif", 20)).map_err(e)?;
    let panels = root.split_evenly((2, 1));
    let xr = curves
        .iter()
        .flat_map(|(_, l)| l.points.iter().map(|p| p[0]))
        .fold((Real::INFINITY, Real::NEG_INFINITY), |(a, b), x| {
            (a.min(x), b.max(x))
        });
    let colours = [BLUE, RED, GREEN, BLACK];
    for (pi, (label, get)) in [
        (
            "Us (m/s)",
            (|l: &SurfaceCurve| l.us.to_vec()) as fn(&SurfaceCurve) -> Vec<Real>,
        ),
        ("Us dUs/ds (m/s²)", |l: &SurfaceCurve| l.conv.to_vec()),
    ]
    .into_iter()
    .enumerate()
    {
        let ys: Vec<Vec<Real>> = curves.iter().map(|(_, l)| get(l)).collect();
        // Uₛ in full (its peaks are what the figure is for); the convective term without its
        // 2 % largest values, the jet tip's spikes.
        let m = if pi == 0 {
            ys.iter()
                .flatten()
                .filter(|x| x.is_finite())
                .fold(1e-12, |a: Real, x| a.max(x.abs()))
        } else {
            robust_max(&ys.concat())
        } * 1.1;
        let mut chart = ChartBuilder::on(&panels[pi])
            .margin(10)
            .x_label_area_size(35)
            .y_label_area_size(60)
            .build_cartesian_2d(xr.0..xr.1.max(xr.0 + 1e-6), -m..m)
            .map_err(e)?;
        chart
            .configure_mesh()
            .x_desc("x (m)")
            .y_desc(label)
            .label_style(("sans-serif", 14))
            .axis_desc_style(("sans-serif", 16))
            .draw()
            .map_err(e)?;
        for (k, ((name, l), y)) in curves.iter().zip(&ys).enumerate() {
            let c = colours[k % colours.len()];
            let pts: Vec<(Real, Real)> = l
                .points
                .iter()
                .zip(y)
                .filter(|(_, v)| v.is_finite())
                .map(|(p, v)| (p[0], *v))
                .collect();
            line_with_legend(&mut chart, pts, name, c)?;
        }
        legend(&mut chart)?;
    }
    root.present().map_err(e)
}

type XyChart<'a, DB> = ChartContext<
    'a,
    DB,
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;

/// A line series with its legend entry.
fn line_with_legend<'a, DB: DrawingBackend + 'a>(
    chart: &mut XyChart<'a, DB>,
    pts: Vec<(Real, Real)>,
    name: &str,
    c: RGBColor,
) -> DrawResult {
    chart
        .draw_series(LineSeries::new(pts, c.stroke_width(2)))
        .map_err(|e| e.to_string())?
        .label(name)
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2)));
    Ok(())
}

/// The legend box, top right.
fn legend<'a, DB: DrawingBackend + 'a>(chart: &mut XyChart<'a, DB>) -> DrawResult {
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()
        .map_err(|e| e.to_string())
}

/// Fig. 10-like curves of Uₛ and Uₛ∂Uₛ/∂s against x: `stem.png` and `stem.svg`.
pub fn surface_curves(stem: &Path, curves: &[(String, SurfaceCurve)], title: &str) -> DrawResult {
    if !font_ready() || curves.is_empty() {
        return Ok(());
    }
    let [png, svg] = tmp_names(stem);
    draw_curves(
        BitMapBackend::new(&png, (1000, 800)).into_drawing_area(),
        curves,
        title,
    )
    .map_err(at(&png))?;
    draw_curves(
        SVGBackend::new(&svg, (1000, 800)).into_drawing_area(),
        curves,
        title,
    )
    .map_err(at(&svg))?;
    rename_into_place(stem)
}

/// One series of an x–y plot: label, points, drawn as markers (`true`) or a line.
pub type Series = (String, Vec<(Real, Real)>, bool);

fn draw_xy<DB: DrawingBackend>(
    root: DrawingArea<DB, plotters::coord::Shift>,
    title: &str,
    axes: [&str; 2],
    series: &[Series],
) -> DrawResult {
    let e = |err: DrawingAreaErrorKind<DB::ErrorType>| err.to_string();
    root.fill(&WHITE).map_err(e)?;
    let all: Vec<(Real, Real)> = series.iter().flat_map(|s| s.1.iter().copied()).collect();
    let (x0, x1) = all
        .iter()
        .fold((Real::MAX, Real::MIN), |(a, b), p| (a.min(p.0), b.max(p.0)));
    let (y0, y1) = all
        .iter()
        .fold((Real::MAX, Real::MIN), |(a, b), p| (a.min(p.1), b.max(p.1)));
    let pad = 0.05 * (y1 - y0).max(1e-9);
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(x0..x1.max(x0 + 1e-9), (y0 - pad)..(y1 + pad))
        .map_err(e)?;
    chart
        .configure_mesh()
        .x_desc(axes[0])
        .y_desc(axes[1])
        .label_style(("sans-serif", 14))
        .axis_desc_style(("sans-serif", 16))
        .draw()
        .map_err(e)?;
    let colours = [BLUE, RED, GREEN, BLACK, MAGENTA];
    for (k, (name, pts, markers)) in series.iter().enumerate() {
        let c = colours[k % colours.len()];
        if *markers {
            chart
                .draw_series(pts.iter().map(|&p| Circle::new(p, 4, c.filled())))
                .map_err(e)?
                .label(name.as_str())
                .legend(move |(x, y)| Circle::new((x + 10, y), 4, c.filled()));
        } else {
            line_with_legend(&mut chart, pts.clone(), name, c)?;
        }
    }
    legend(&mut chart)?;
    root.present().map_err(e)
}

/// An x–y plot of `series`: `stem.png` and `stem.svg`.
pub fn xy_plot(stem: &Path, title: &str, axes: [&str; 2], series: &[Series]) -> DrawResult {
    if !font_ready() || series.iter().all(|s| s.1.is_empty()) {
        return Ok(());
    }
    let [png, svg] = tmp_names(stem);
    draw_xy(
        BitMapBackend::new(&png, (1000, 600)).into_drawing_area(),
        title,
        axes,
        series,
    )
    .map_err(at(&png))?;
    draw_xy(
        SVGBackend::new(&svg, (1000, 600)).into_drawing_area(),
        title,
        axes,
        series,
    )
    .map_err(at(&svg))?;
    rename_into_place(stem)
}
