//! `sphflume plot DIR`: every figure of a run drawn again from its NetCDF files, without
//! rerunning: the Fig. 7 maps of the time-mean ω (`mean_<grid>.nc`), the Fig. 8 ω maps and
//! the Fig. 9 maps of Uₛ∂Uₛ/∂s around splash-down (`breaking.nc`), Fig. 10's Uₛ and
//! Uₛ∂Uₛ/∂s along the surface (`surface_breaking.nc`, `surface_mean_<grid>.nc`), η(t) at the
//! wave gauges (`wave_gauges.nc`) and the time-mean velocity profiles at the sections
//! (`profile_<name>.nc`). Figures the run drew come out the same, bit for bit.
use super::grid::Grid;
use super::pipeline::{fig7_title, fig8_title};
use super::surface::SurfaceLine;
use crate::output::figures;
use crate::real::Real;
use std::path::{Path, PathBuf};

type Nc = netcdf::File;

fn var(f: &Nc, name: &str) -> Option<Vec<Real>> {
    f.variable(name)?.get_values::<Real, _>(..).ok()
}

/// The grid of a file's x and z coordinates, named `name`.
fn grid_of(f: &Nc, name: &str) -> Option<Grid> {
    let (x, z) = (var(f, "x")?, var(f, "z")?);
    // The exact spacing the writer stored (differences of the node values round).
    let spacing = |c: &str, v: &[Real]| -> Real {
        let stored = f
            .variable(c)
            .and_then(|var| match var.attribute("grid_spacing")?.value() {
                Ok(netcdf::AttributeValue::Double(d)) => Some(d),
                _ => None,
            });
        stored.unwrap_or(v[1] - v[0])
    };
    (x.len() >= 2 && z.len() >= 2).then(|| Grid {
        name: name.to_string(),
        origin: [x[0], z[0]],
        spacing: [spacing("x", &x), spacing("z", &z)],
        nx: x.len(),
        nz: z.len(),
    })
}

/// Surface line `k` of a line file with `m` points per line (NaN padding dropped).
fn line_of(f: &Nc, k: usize, m: usize) -> Option<SurfaceLine> {
    let get = |n: &str| -> Option<Vec<Real>> {
        let v = var(f, n)?;
        let part = v.get(k * m..(k + 1) * m)?.to_vec();
        Some(part)
    };
    let s = get("s")?;
    let n = s.iter().take_while(|v| v.is_finite()).count();
    let cut = |v: Vec<Real>| v[..n].to_vec();
    let (x, z) = (cut(get("x")?), cut(get("z")?));
    Some(SurfaceLine {
        s: s[..n].to_vec(),
        points: x.iter().zip(&z).map(|(a, b)| [*a, *b]).collect(),
        theta: cut(get("theta")?),
        sample_points: Vec::new(),
        u: cut(get("u")?),
        w: cut(get("w")?),
        us: cut(get("us")?),
        dus_ds: cut(get("dus_ds")?),
        conv: cut(get("conv")?),
    })
}

fn open(p: &Path) -> Option<Nc> {
    netcdf::open(p).ok()
}

/// The averaging window [start, end] of a statistics file (its `time_bnds`).
fn window(f: &Nc) -> Option<[Real; 2]> {
    let b = var(f, "time_bnds")?;
    Some([*b.first()?, *b.get(1)?])
}

/// Draw every figure the NetCDF files of `dir` (a run directory or its `analysis/`) hold;
/// the stems written (`.png` and `.svg` each).
pub fn redraw(dir: &Path) -> Result<Vec<PathBuf>, String> {
    // The figure functions draw nothing without a font.
    if !figures::font_ready() {
        return Err(format!(
            "{}: no sans-serif font to draw with (DejaVu Sans: make deps)",
            dir.display()
        ));
    }
    let a = if dir.join("analysis").is_dir() {
        dir.join("analysis")
    } else {
        dir.to_path_buf()
    };
    let mut names: Vec<String> = std::fs::read_dir(&a)
        .map_err(|e| format!("{}: {e}", a.display()))?
        .flatten()
        .map(|e| e.file_name().to_string_lossy().to_string())
        .filter(|n| n.ends_with(".nc"))
        .collect();
    names.sort();
    let mut drawn = Vec::new();
    let mut draw = |stem: PathBuf, r: figures::DrawResult| -> Result<(), String> {
        r?;
        drawn.push(stem);
        Ok(())
    };
    for n in &names {
        let Some(grid) = n.strip_prefix("mean_").and_then(|g| g.strip_suffix(".nc")) else {
            continue;
        };
        let Some(f) = open(&a.join(n)) else { continue };
        if let (Some(g), Some(w), Some(om), Some(u), Some(v)) = (
            grid_of(&f, grid),
            window(&f),
            var(&f, "omega"),
            var(&f, "u"),
            var(&f, "w"),
        ) {
            let stem = a.join(format!("fig7_mean_vorticity_{grid}"));
            draw(
                stem.clone(),
                figures::vorticity_map(&stem, &g, &om, &u, &v, &fig7_title(&g, w)),
            )?;
        }
    }
    let mut curves: Vec<(String, SurfaceLine)> = Vec::new();
    if let Some(f) = open(&a.join("breaking.nc")) {
        if let (Some(t), Some(om), Some(u), Some(w)) = (
            var(&f, "time"),
            var(&f, "omega"),
            var(&f, "u"),
            var(&f, "w"),
        ) {
            let gname = f
                .attribute("grid")
                .and_then(|v| match v.value() {
                    Ok(netcdf::AttributeValue::Str(s)) => Some(s),
                    _ => None,
                })
                .unwrap_or_else(|| "surface".into());
            if let Some(g) = grid_of(&f, &gname) {
                let conv = var(&f, "conv_map");
                let n = g.len();
                for (k, tag) in ["before", "during", "after"]
                    .iter()
                    .enumerate()
                    .take(t.len())
                {
                    let slab = k * n..(k + 1) * n;
                    let stem = a.join(format!("fig8_vorticity_{tag}_splash_down"));
                    let title = fig8_title(&g, tag, t[k]);
                    let (om, u, w) = (&om[slab.clone()], &u[slab.clone()], &w[slab.clone()]);
                    draw(
                        stem.clone(),
                        figures::vorticity_map(&stem, &g, om, u, w, &title),
                    )?;
                    if let Some(c) = &conv {
                        let stem =
                            a.join(format!("fig9_convective_acceleration_{tag}_splash_down"));
                        let title = format!(
                            "Us dUs/ds in the near-surface band {tag} splash-down, t = {:.3} s, grid '{}'",
                            t[k], g.name
                        );
                        draw(
                            stem.clone(),
                            figures::field_map(
                                &stem,
                                &g,
                                &c[slab],
                                "Us dUs/ds (m/s²)",
                                u,
                                w,
                                &title,
                            ),
                        )?;
                    }
                }
            }
        }
    }
    if let Some(f) = open(&a.join("surface_breaking.nc")) {
        let (t, m) = (
            var(&f, "time").unwrap_or_default(),
            f.dimension("point").map_or(0, |d| d.len()),
        );
        for (k, tag) in ["before", "during", "after"]
            .iter()
            .enumerate()
            .take(t.len())
        {
            if let Some(l) = line_of(&f, k, m) {
                curves.push((format!("{tag} splash-down, t = {:.3} s", t[k]), l));
            }
        }
    }
    // The mean surface of the grid the surface is traced on: the one surface_mean file.
    if let Some(n) = names.iter().find(|n| n.starts_with("surface_mean_")) {
        if let Some(f) = open(&a.join(n)) {
            let m = f.dimension("point").map_or(0, |d| d.len());
            if let Some(l) = line_of(&f, 0, m) {
                curves.push(("time mean".into(), l));
            }
        }
    }
    if !curves.is_empty() {
        let stem = a.join("fig10_surface_velocity");
        let refs: Vec<(String, figures::SurfaceCurve)> =
            curves.iter().map(|(n, l)| (n.clone(), l.curve())).collect();
        draw(
            stem.clone(),
            figures::surface_curves(
                &stem,
                &refs,
                "Surface-parallel velocity and convective acceleration",
            ),
        )?;
    }
    if let Some(f) = open(&a.join("wave_gauges.nc")) {
        if let (Some(t), Some(x), Some(eta)) =
            (var(&f, "time_actual"), var(&f, "x"), var(&f, "eta"))
        {
            let ns = x.len().max(1);
            // The scene's `[report]` sections where the file has gauges there, else every fifth
            // gauge.
            let sections: Vec<Real> = std::fs::read_to_string(dir.join("resolved.toml"))
                .ok()
                .and_then(|t| toml::from_str::<crate::scene::Resolved>(&t).ok())
                .and_then(|r| r.scene.report)
                .map_or(Vec::new(), |r| {
                    let mut v = r.sections;
                    v.sort_by(Real::total_cmp);
                    v
                });
            let picked: Vec<usize> = {
                let at: Vec<usize> = sections
                    .iter()
                    .filter_map(|s| x.iter().position(|g| (g - s).abs() < 1e-9))
                    .collect();
                if at.is_empty() {
                    (0..ns).step_by(5.max(ns / 6)).collect()
                } else {
                    at
                }
            };
            let series: Vec<figures::Series> = picked
                .iter()
                .map(|&s| {
                    let pts = t
                        .iter()
                        .enumerate()
                        .filter_map(|(k, tk)| {
                            eta.get(k * ns + s)
                                .filter(|e| e.is_finite())
                                .map(|e| (*tk, *e))
                        })
                        .collect();
                    (format!("x = {} m", x[s]), pts, true)
                })
                .collect();
            let stem = a.join("fig_eta_gauges");
            draw(
                stem.clone(),
                figures::xy_plot(
                    &stem,
                    "Free-surface elevation at the gauges",
                    ["t (s)", "η (m)"],
                    &series,
                ),
            )?;
        }
    }
    let profiles: Vec<&String> = names.iter().filter(|n| n.starts_with("profile_")).collect();
    // The averaging window of the run's means, where it has them: profiles over the same.
    let win = names
        .iter()
        .filter(|n| n.starts_with("mean_"))
        .find_map(|n| window(&open(&a.join(n))?));
    if !profiles.is_empty() {
        let mut series: Vec<figures::Series> = Vec::new();
        for n in profiles {
            let Some(f) = open(&a.join(n)) else { continue };
            let (Some(z), Some(u), Some(t)) = (var(&f, "z"), var(&f, "u"), var(&f, "time_actual"))
            else {
                continue;
            };
            let ns = z.len().max(1);
            let nt = u.len() / ns;
            let inside = |k: usize| win.is_none_or(|[a, b]| (a..b).contains(&t[k]));
            // The time mean of U at each station over the window's samples in which it is wet.
            let pts = (0..ns)
                .filter_map(|s| {
                    let wet: Vec<Real> = (0..nt)
                        .filter(|&k| inside(k))
                        .map(|k| u[k * ns + s])
                        .filter(|v| v.is_finite())
                        .collect();
                    (!wet.is_empty()).then(|| (wet.iter().sum::<Real>() / wet.len() as Real, z[s]))
                })
                .collect();
            let name = n.trim_start_matches("profile_").trim_end_matches(".nc");
            series.push((name.to_string(), pts, true));
        }
        let stem = a.join("fig_velocity_profiles");
        draw(
            stem.clone(),
            figures::xy_plot(
                &stem,
                &match win {
                    Some([a, b]) => {
                        format!("Time-mean U at the profiles, {a} s to {b} s (wet samples)")
                    }
                    None => "Time-mean U at the profiles (wet samples)".to_string(),
                },
                ["U (m/s)", "z (m)"],
                &series,
            ),
        )?;
    }
    Ok(drawn)
}
