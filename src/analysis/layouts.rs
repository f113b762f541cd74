//! The NetCDF layouts of the analysis products, CF-1.10: grid series on (time, z, x),
//! station series (`featureType = timeSeries`), free-surface lines on (time, point), time
//! and phase statistics with their averaging window as a bounded `time`, and the breaking
//! frames. Grid files hold grid variables only and line files line variables only, so that
//! ParaView's NetCDF CF reader takes every variable of a grid file.
use super::average::PhaseAverage;
use super::grid::{Grid, PointSet};
use super::pipeline::{
    frame_fields, surface_vars, GridFrame, MeanFields, Written, GRID_FIELDS, NGF,
};
use super::spec::AverageSpec;
use super::surface::SurfaceLine;
use crate::output::cf::{AxisLabels, FileMeta};
use crate::output::netcdf::{meta_of as meta, NcFile, VarMeta, TIME_UNITS};
use crate::real::Real;
use std::path::Path;

/// What a statistics file needs besides its data.
pub struct Layout<'a> {
    /// Provenance, axes and run coordinates.
    pub meta: &'a FileMeta,
    /// k, ε and ν_T are written.
    pub turbulence: bool,
}

/// The per-frame grid fields (`GRID_FIELDS` and coverage) on (`lead`, z, x).
fn define_frame_fields(nc: &mut NcFile, g: &Grid, lead: &str, w: Written) -> Result<(), String> {
    let cov = (
        "coverage",
        "1",
        None,
        "kernel coverage sum_j V_j W_ij (1 inside the fluid, 1/2 at the surface)",
    );
    let fields = GRID_FIELDS
        .into_iter()
        .enumerate()
        .filter(|(i, _)| w.has(*i))
        .map(|(_, f)| f);
    for (name, units, std, long) in fields.chain([cov]) {
        nc.var(
            name,
            &[lead, "z", "x"],
            meta(units, std, long),
            Some(&[1, g.nz, g.nx]),
        )?;
    }
    Ok(())
}

/// Write frame `f` at index `k` of the leading dimension.
pub fn put_frame_fields(
    nc: &mut NcFile,
    g: &Grid,
    f: &GridFrame,
    k: usize,
    w: Written,
) -> Result<(), String> {
    for (name, v) in frame_fields(f, w) {
        nc.put(name, v, &[k, 0, 0], &[1, g.nz, g.nx])?;
    }
    Ok(())
}

/// x and z of a grid file, and the frame fields on (`lead`, z, x) when `lead` is given
/// (`time`: an unlimited time axis with nominal and actual times).
pub fn define_grid(
    nc: &mut NcFile,
    g: &Grid,
    lead: Option<&str>,
    axes: &AxisLabels,
    w: Written,
) -> Result<(), String> {
    nc.grid_axes(&g.xs(), &g.zs(), g.spacing, axes)?;
    if let Some(lead) = lead {
        if lead == "time" {
            nc.time_axis()?;
        }
        define_frame_fields(nc, g, lead, w)?;
    }
    Ok(())
}

/// One frame on one grid as a NetCDF file (the one-shot `sphflume interpolate`): the
/// fields `w`, deflated at `deflate` (0: stored as they are).
pub fn write_frame_nc(
    path: &Path,
    g: &Grid,
    f: &GridFrame,
    l: &Layout,
    w: Written,
    deflate: u8,
) -> Result<(), String> {
    let mut nc = NcFile::create_for(
        path,
        &format!("sphflume fields on grid '{}'", g.name),
        l.meta,
    )?;
    nc.deflate(deflate);
    define_grid(&mut nc, g, Some("time"), &l.meta.axes, w)?;
    nc.put_time(0, f.time, f.time)?;
    put_frame_fields(&mut nc, g, f, 0, w)?;
    nc.finish()
}

/// A point set's station file: `station_name`, x, z, and u, w, p, coverage on (time, station).
pub fn define_points(nc: &mut NcFile, set: &PointSet, axes: &AxisLabels) -> Result<(), String> {
    let n = set.points.len();
    nc.dim("station", Some(n))?;
    nc.time_axis()?;
    let names: Vec<String> = set
        .points
        .iter()
        .map(|p| format!("x = {} m, z = {} m", p[0], p[1]))
        .collect();
    nc.station_names(&names)?;
    nc.global_attr("featureType", "timeSeries")?;
    nc.aux("x", &["station"], meta("m", None, "station x"))?;
    nc.aux("z", &["station"], meta("m", axes.z_standard, "station z"))?;
    nc.var_attr("z", "positive", "up")?;
    let column = |k: usize| set.points.iter().map(|p| p[k]).collect::<Vec<_>>();
    nc.put("x", &column(0), &[0], &[n])?;
    nc.put("z", &column(1), &[0], &[n])?;
    let cov = ("coverage", "1", None, "kernel coverage");
    for (name, units, std, long) in GRID_FIELDS[..3].iter().copied().chain([cov]) {
        nc.var(
            name,
            &["time", "station"],
            meta(units, std, long),
            Some(&[64, n]),
        )?;
        nc.coordinates(name, "time_actual x z")?;
    }
    Ok(())
}

/// Free-surface lines of up to `m` points on (`lead`, point) (`time`: with a time axis);
/// x and z are the auxiliary coordinates of the rest, and so is a `time` on another `lead`
/// (which the caller defines).
pub fn define_surface(nc: &mut NcFile, lead: Option<&str>, m: usize) -> Result<(), String> {
    nc.dim("point", Some(m))?;
    let mut dims = vec!["point"];
    if let Some(lead) = lead {
        if lead == "time" {
            nc.time_axis()?;
        }
        dims.insert(0, lead);
    }
    let chunk: Vec<usize> = dims
        .iter()
        .map(|d| if *d == "point" { m } else { 1 })
        .collect();
    let aux_time = lead.is_some_and(|l| l != "time");
    for (name, units, long) in SURFACE_VARS {
        nc.var(name, &dims, meta(units, None, long), Some(&chunk))?;
        let coords = match (name == "x" || name == "z", aux_time) {
            (true, true) => "time",
            (true, false) => "",
            (false, true) => "time x z",
            (false, false) => "x z",
        };
        nc.coordinates(name, coords)?;
    }
    Ok(())
}

/// (name, units, long name) of a surface line's variables, in `surface_vars` order.
pub const SURFACE_VARS: [(&str, &str, &str); 9] = [
    ("s", "m", "arc length along the free surface"),
    ("x", "m", "surface point x"),
    ("z", "m", "surface point z"),
    (
        "theta",
        "rad",
        "tangent angle of the surface from the x axis",
    ),
    ("u", "m s-1", "U sampled below the surface"),
    ("w", "m s-1", "V sampled below the surface"),
    (
        "us",
        "m s-1",
        "surface-parallel velocity Us = U cos(theta) + V sin(theta)",
    ),
    ("dus_ds", "s-1", "dUs/ds"),
    ("conv", "m s-2", "convective acceleration Us dUs/ds"),
];

/// The CF cell method of a time statistic over the window.
fn cell_method(name: &str) -> &'static str {
    match name {
        // rms about the mean is a standard deviation over time; the wet count a sum of the
        // wet indicator (whose mean is the wet fraction).
        "u_rms" | "w_rms" => "time: standard_deviation",
        "counts" => "time: sum",
        _ => "time: mean",
    }
}

/// A statistic over the averaging window, with its cell method; `coords`: its auxiliary
/// coordinates.
#[allow(clippy::too_many_arguments)]
fn statistic(
    nc: &mut NcFile,
    name: &str,
    dims: &[&str],
    units: &str,
    standard_name: Option<&str>,
    long_name: &str,
    chunk: Option<&[usize]>,
    coords: &str,
) -> Result<(), String> {
    let standard_name = standard_name.or((name == "counts").then_some("number_of_observations"));
    let md = VarMeta {
        units,
        standard_name,
        long_name,
        cell_methods: Some(cell_method(name)),
    };
    nc.var(name, dims, md, chunk)?;
    nc.coordinates(name, coords)
}

/// The averaging window in words, the global attribute `averaging_window` (with `note`).
fn window_attr(nc: &mut NcFile, a: &AverageSpec, note: &str) -> Result<(), String> {
    let text = format!(
        "{} s to {} s ({} periods of {} s){note}",
        a.start,
        a.end(),
        a.periods,
        a.period
    );
    nc.global_attr("averaging_window", &text)
}

/// (name, values, units, standard name, long name) of a mean-file variable.
type MeanVar<'a> = (&'a str, &'a [Real], &'a str, Option<&'a str>, &'a str);

/// `mean_<grid>.nc`: the time statistics of a grid over the averaging window, and the maps of
/// Uₛ and Uₛ∂Uₛ/∂s along the mean surface when there is one.
pub fn write_mean_nc(
    path: &Path,
    g: &Grid,
    m: &MeanFields,
    maps: Option<(&GridFrame, &SurfaceLine)>,
    a: &AverageSpec,
    l: &Layout,
) -> Result<(), String> {
    let mut nc = NcFile::create_for(
        path,
        &format!("sphflume time-mean fields on grid '{}'", g.name),
        l.meta,
    )?;
    define_grid(&mut nc, g, None, &l.meta.axes, Written::run(l.turbulence))?;
    nc.time_window(a.start, a.end())?;
    window_attr(&mut nc, a, "; wet-conditional means")?;
    let (u, ms, pa) = ("m s-1", Some("sea_water_x_velocity"), "Pa");
    let mut vars: Vec<MeanVar> = vec![
        ("u", &m.fields[0], u, ms, "time-mean U"),
        (
            "w",
            &m.fields[1],
            u,
            Some("upward_sea_water_velocity"),
            "time-mean V",
        ),
        (
            "p",
            &m.fields[2],
            pa,
            Some("sea_water_pressure_due_to_sea_water"),
            "time-mean pressure",
        ),
        (
            "omega",
            &m.omega_of_mean,
            "s-1",
            None,
            "vorticity of the time-mean velocity, dU/dz - dV/dx (Eq. 5; positive clockwise)",
        ),
        (
            "omega_mean",
            &m.fields[3],
            "s-1",
            None,
            "time mean of the instantaneous vorticity (grid differences)",
        ),
        (
            "omega_kernel_mean",
            &m.fields[4],
            "s-1",
            None,
            "time mean of the instantaneous vorticity (kernel gradients)",
        ),
    ];
    if l.turbulence {
        vars.extend([
            (
                "k",
                m.fields[7].as_slice(),
                "m2 s-2",
                Some("specific_turbulent_kinetic_energy_of_sea_water"),
                "time-mean k",
            ),
            (
                "eps",
                &m.fields[8],
                "m2 s-3",
                Some("specific_turbulent_kinetic_energy_dissipation_in_sea_water"),
                "time-mean epsilon",
            ),
            (
                "nut",
                &m.fields[9],
                "m2 s-1",
                None,
                "time-mean eddy viscosity nu_T",
            ),
        ]);
    }
    vars.extend([
        (
            "coverage",
            m.fields[NGF].as_slice(),
            "1",
            None,
            "time-mean kernel coverage",
        ),
        ("u_rms", &m.rms[0], u, None, "rms of U about its time mean"),
        ("w_rms", &m.rms[1], u, None, "rms of V about its time mean"),
        (
            "wet_fraction",
            &m.wet_fraction,
            "1",
            None,
            "fraction of samples in which the node was wet",
        ),
        ("counts", &m.counts, "1", None, "wet samples per node"),
    ]);
    if let Some((gf, _)) = maps {
        vars.push((
            "us_map",
            &gf.fields[5],
            u,
            None,
            "Us of the mean flow along the mean surface, near-surface band",
        ));
        vars.push((
            "conv_map",
            &gf.fields[6],
            "m s-2",
            None,
            "Us dUs/ds of the mean flow, near-surface band",
        ));
    }
    let chunk = [1, g.nz, g.nx];
    for (name, v, units, standard_name, long_name) in vars {
        statistic(
            &mut nc,
            name,
            &["time", "z", "x"],
            units,
            standard_name,
            long_name,
            Some(&chunk),
            "",
        )?;
        nc.put(name, v, &[0, 0, 0], &chunk)?;
    }
    nc.finish()
}

/// `surface_mean_<grid>.nc`: the free-surface line of the mean flow (Fig. 11), with Uₛ and
/// Uₛ∂Uₛ/∂s along it, over the averaging window.
pub fn write_mean_surface_nc(
    path: &Path,
    g: &Grid,
    line: &SurfaceLine,
    a: &AverageSpec,
    meta_: &FileMeta,
) -> Result<(), String> {
    let mut nc = NcFile::create_for(
        path,
        &format!(
            "sphflume free-surface line of the time-mean flow on grid '{}'",
            g.name
        ),
        meta_,
    )?;
    nc.time_scalar(0.5 * (a.start + a.end()))?;
    window_attr(&mut nc, a, "")?;
    let vars = surface_vars(line);
    nc.dim("point", Some(line.s.len()))?;
    for (name, units, long) in SURFACE_VARS {
        let md = VarMeta {
            units,
            standard_name: None,
            long_name: long,
            cell_methods: Some("time: mean"),
        };
        nc.var(name, &["point"], md, None)?;
        let coords = if name == "x" || name == "z" {
            "time"
        } else {
            "time x z"
        };
        nc.coordinates(name, coords)?;
    }
    for (name, v) in vars {
        nc.put(name, &v, &[0], &[v.len()])?;
    }
    nc.finish()
}

/// (name, field index, rms instead of mean, units, standard name, long name).
type PhaseVar = (
    &'static str,
    usize,
    bool,
    &'static str,
    Option<&'static str>,
    &'static str,
);

/// `phase_<grid>.nc`: the phase-binned statistics of a grid over the averaging window, on
/// (phase, z, x).
pub fn write_phase_nc(
    path: &Path,
    g: &Grid,
    ph: &PhaseAverage,
    a: &AverageSpec,
    meta_: &FileMeta,
) -> Result<(), String> {
    let mut nc = NcFile::create_for(
        path,
        &format!("sphflume phase-averaged fields on grid '{}'", g.name),
        meta_,
    )?;
    nc.single_precision();
    define_grid(&mut nc, g, None, &meta_.axes, Written::run(false))?;
    nc.time_scalar(0.5 * (a.start + a.end()))?;
    window_attr(&mut nc, a, "")?;
    let nb = ph.bins.len();
    nc.dim("phase", Some(nb))?;
    nc.dim("nv", Some(2))?;
    // The phase is a time within the wave period, not a time coordinate: no CF axis T.
    nc.coord(
        "phase",
        &ph.phase_times(),
        "",
        meta(
            "s",
            None,
            "time after the reference time within the period (bin centre)",
        ),
    )?;
    let half = 0.5 * ph.period / nb as Real;
    let edges: Vec<Real> = ph
        .phase_times()
        .iter()
        .flat_map(|c| [c - half, c + half])
        .collect();
    nc.bounds("phase", &edges)?;
    nc.global_attr("period_s", &ph.period.to_string())?;
    nc.global_attr("reference_time_s", &ph.reference_time.to_string())?;
    nc.global_attr(
        "phase_averaging",
        "each phase bin averages the samples that fall in it in every period of the window",
    )?;
    let names: [PhaseVar; 8] = [
        (
            "u",
            0,
            false,
            "m s-1",
            Some("sea_water_x_velocity"),
            "phase-mean U",
        ),
        (
            "w",
            1,
            false,
            "m s-1",
            Some("upward_sea_water_velocity"),
            "phase-mean V",
        ),
        (
            "p",
            2,
            false,
            "Pa",
            Some("sea_water_pressure_due_to_sea_water"),
            "phase-mean pressure",
        ),
        (
            "omega",
            3,
            false,
            "s-1",
            None,
            "phase-mean vorticity (grid differences)",
        ),
        ("coverage", NGF, false, "1", None, "phase-mean coverage"),
        (
            "u_rms",
            0,
            true,
            "m s-1",
            None,
            "rms of U about the phase mean (turbulent fluctuation estimate)",
        ),
        (
            "w_rms",
            1,
            true,
            "m s-1",
            None,
            "rms of V about the phase mean (turbulent fluctuation estimate)",
        ),
        (
            "counts",
            0,
            false,
            "1",
            None,
            "wet samples per node and bin",
        ),
    ];
    let chunk = [1, g.nz, g.nx];
    for (name, _, _, units, std, long) in names {
        statistic(
            &mut nc,
            name,
            &["phase", "z", "x"],
            units,
            std,
            long,
            Some(&chunk),
            "time",
        )?;
    }
    for (b, acc) in ph.bins.iter().enumerate() {
        for (name, f, rms, ..) in names {
            let slot = ph
                .slot(f)
                .ok_or_else(|| format!("phase average without field {name}"))?;
            let v = if name == "counts" {
                acc.counts(slot).iter().map(|&c| c as Real).collect()
            } else if rms {
                acc.rms(slot)
            } else {
                acc.mean(slot)
            };
            nc.put(name, &v, &[b, 0, 0], &chunk)?;
        }
    }
    nc.finish()
}

/// `breaking.nc` (the grid fields) and `surface_breaking.nc` (the surface lines) of the
/// frames before (T/4), during and after (T/10) splash-down, in `dir`.
pub fn write_breaking_nc(
    dir: &Path,
    g: &Grid,
    kept: &[(GridFrame, SurfaceLine)],
    l: &Layout,
) -> Result<(), String> {
    let title = "sphflume frames before (T/4), during and after (T/10) splash-down";
    let times: Vec<Real> = kept.iter().map(|(f, _)| f.time).collect();
    let n = kept.len();
    let event_axis = |nc: &mut NcFile| -> Result<(), String> {
        nc.dim("event_frame", Some(n))?;
        nc.aux(
            "time",
            &["event_frame"],
            meta(
                TIME_UNITS,
                Some("time"),
                "time of the frame (before, during, after splash-down)",
            ),
        )?;
        nc.var_attr("time", "calendar", "proleptic_gregorian")?;
        nc.put("time", &times, &[0], &[n])
    };
    let mut nc = NcFile::create_for(&dir.join("breaking.nc"), title, l.meta)?;
    nc.global_attr("grid", &g.name)?;
    define_grid(&mut nc, g, None, &l.meta.axes, Written::run(l.turbulence))?;
    event_axis(&mut nc)?;
    let w = Written::run(l.turbulence);
    define_frame_fields(&mut nc, g, "event_frame", w)?;
    for (k, (f, _)) in kept.iter().enumerate() {
        put_frame_fields(&mut nc, g, f, k, w)?;
    }
    let names: Vec<&str> = super::pipeline::frame_fields(&kept[0].0, w)
        .into_iter()
        .map(|(n, _)| n)
        .collect();
    for name in names {
        nc.coordinates(name, "time")?;
    }
    nc.finish()?;

    let mut nc = NcFile::create_for(&dir.join("surface_breaking.nc"), title, l.meta)?;
    event_axis(&mut nc)?;
    let m = kept
        .iter()
        .map(|(_, l)| l.s.len())
        .max()
        .unwrap_or(1)
        .max(1);
    define_surface(&mut nc, Some("event_frame"), m)?;
    for (k, (_, line)) in kept.iter().enumerate() {
        for (name, v) in surface_vars(line) {
            let mut buf = vec![Real::NAN; m];
            buf[..v.len()].copy_from_slice(&v);
            nc.put(name, &buf, &[k, 0], &[1, m])?;
        }
    }
    nc.finish()
}
