//! `sphflume interpolate` (one frame onto one grid) and `sphflume compare` (Willmott index).
use crate::cli_error::CliError;
use anyhow::{anyhow, Context, Result};
use sphflume::analysis::cloud::ColumnMap;
use sphflume::analysis::driver;
use sphflume::analysis::grid::Grid;
use sphflume::analysis::interp::{Backend, Interpolator, Method, Settings};
use sphflume::analysis::pipeline;
use sphflume::analysis::willmott::{self, Variant};
use sphflume::kernel::KernelKind;
use std::path::{Path, PathBuf};
use std::time::Instant;

fn input_err(e: impl Into<anyhow::Error>) -> anyhow::Error {
    anyhow::Error::new(CliError::Input(e.into()))
}

/// Arguments of `interpolate`.
#[derive(clap::Args, Debug)]
pub struct InterpolateArgs {
    /// Particle file: sphflume `particles.h5`, CSV (x, z, u, w[, mass, rho, h]) or `.vtu`.
    #[arg(long)]
    pub input: PathBuf,
    /// Grid `x0,x1,dx,z0,z1,dz` (m).
    #[arg(long)]
    pub grid: String,
    /// Output NetCDF file.
    #[arg(long)]
    pub out: PathBuf,
    /// Also write the grid as VTK image data.
    #[arg(long)]
    pub vtk: Option<PathBuf>,
    /// Particle spacing Σ (m): volume where mass/rho are missing, and h = hdx·Σ.
    #[arg(long)]
    pub spacing: Option<f64>,
    /// h/Σ (default: the snapshot's scene, else the scene default 1.5); allowed 1.0–4.0.
    #[arg(long)]
    pub hdx: Option<f64>,
    /// Interpolation order.
    #[arg(long, value_enum, default_value_t = MethodArg::Shepard)]
    pub method: MethodArg,
    /// Where candidate particles come from.
    #[arg(long, value_enum, default_value_t = BackendArg::Auto)]
    pub backend: BackendArg,
    /// Frame of a multi-frame file (default: the last).
    #[arg(long)]
    pub frame: Option<usize>,
    /// CSV column mapping, e.g. `x=Pos.x,z=Pos.z,u=Vel.x,w=Vel.z`.
    #[arg(long)]
    pub columns: Option<String>,
    /// Nodes with coverage below this are dry (NaN).
    #[arg(long, default_value_t = sphflume::analysis::spec::COVERAGE_MIN_DEFAULT)]
    pub coverage_min: f64,
    /// Fields to compute and write, comma-separated: u, w, omega (grid differences),
    /// omega_kernel (from the interpolated gradients), and p, k, eps, nut where the input
    /// carries them; the coverage is always written. Default: all of these that the input
    /// allows.
    #[arg(long)]
    pub fields: Option<String>,
    /// zlib level of the NetCDF fields, 0 (none) to 9.
    #[arg(long, default_value_t = DEFLATE_INTERPOLATE,
          value_parser = clap::value_parser!(u8).range(0..=9))]
    pub deflate: u8,
    /// Print a JSON line with read, tree-build, query and write times.
    #[arg(long)]
    pub timings: bool,
}

/// `--method`: the command line's names of [`Method`].
#[derive(clap::ValueEnum, Clone, Copy, Debug)]
pub enum MethodArg {
    /// Shepard-normalised SPH sum.
    Shepard,
    /// Linear moving least squares.
    FirstOrder,
}

impl From<MethodArg> for Method {
    fn from(m: MethodArg) -> Self {
        match m {
            MethodArg::Shepard => Method::Shepard,
            MethodArg::FirstOrder => Method::FirstOrder,
        }
    }
}

/// `--backend`: the command line's names of [`Backend`].
#[derive(clap::ValueEnum, Clone, Copy, Debug)]
pub enum BackendArg {
    /// Cells for grids, the tree for points.
    Auto,
    /// Particles binned in cells of one support radius.
    Cells,
    /// kiddo k-d tree radius queries.
    Kiddo,
}

impl From<BackendArg> for Backend {
    fn from(b: BackendArg) -> Self {
        match b {
            BackendArg::Auto => Backend::Auto,
            BackendArg::Cells => Backend::Cells,
            BackendArg::Kiddo => Backend::Kiddo,
        }
    }
}

/// `compare --variant`: which mean enters Willmott's denominator.
#[derive(clap::ValueEnum, Clone, Copy, Debug)]
pub enum VariantArg {
    /// The measured mean (Willmott 1981).
    Measured,
    /// The mean of model and measurement together.
    Pooled,
}

impl From<VariantArg> for Variant {
    fn from(v: VariantArg) -> Self {
        match v {
            VariantArg::Measured => Variant::MeasuredMean,
            VariantArg::Pooled => Variant::PooledMean,
        }
    }
}

/// The command-line name of a value.
fn arg_name(v: impl clap::ValueEnum) -> String {
    v.to_possible_value()
        .map_or_else(String::new, |p| p.get_name().to_string())
}

/// `interpolate`'s default zlib level (BENCHMARKS.md, "The one-shot interpolate").
const DEFLATE_INTERPOLATE: u8 = 0;

/// The fields `interpolate` can give: (name, index in `GRID_FIELDS`, carried scalar needed).
const INTERPOLATE_FIELDS: [(&str, usize, Option<&str>); 8] = [
    ("u", 0, None),
    ("w", 1, None),
    ("omega", 3, None),
    ("omega_kernel", 4, None),
    ("p", 2, Some("p")),
    ("k", 7, Some("k")),
    ("eps", 8, Some("eps")),
    ("nut", 9, Some("nut")),
];

/// The `--fields` of `interpolate` for a cloud: what was asked (or everything the cloud
/// allows), refused with the allowed names where a field is unknown or not carried.
fn interpolate_fields(
    asked: Option<&str>,
    cloud: &sphflume::analysis::cloud::Cloud,
) -> Result<Vec<usize>> {
    let carried = |s: Option<&str>| s.is_none_or(|n| cloud.scalar(n).is_some());
    let allowed: Vec<&str> = INTERPOLATE_FIELDS
        .iter()
        .filter(|f| carried(f.2))
        .map(|f| f.0)
        .collect();
    let Some(asked) = asked else {
        return Ok(INTERPOLATE_FIELDS
            .iter()
            .filter(|f| carried(f.2))
            .map(|f| f.1)
            .collect());
    };
    let mut out = Vec::new();
    for name in asked.split(',').map(str::trim).filter(|n| !n.is_empty()) {
        match INTERPOLATE_FIELDS.iter().find(|f| f.0 == name) {
            Some(f) if carried(f.2) => out.push(f.1),
            _ => {
                return Err(input_err(anyhow!(
                    "--fields: '{name}' is not one this input gives; allowed {}",
                    allowed.join(", ")
                )))
            }
        }
    }
    if out.is_empty() {
        return Err(input_err(anyhow!(
            "--fields: no field named; allowed {}",
            allowed.join(", ")
        )));
    }
    Ok(out)
}

fn parse_grid(text: &str) -> Result<Grid> {
    let v: Vec<f64> = text
        .split(',')
        .map(|s| s.trim().parse::<f64>())
        .collect::<std::result::Result<_, _>>()
        .map_err(|_| {
            input_err(anyhow!(
                "--grid '{text}': expected six numbers x0,x1,dx,z0,z1,dz (m)"
            ))
        })?;
    if v.len() != 6 {
        return Err(input_err(anyhow!(
            "--grid '{text}': expected six numbers x0,x1,dx,z0,z1,dz (m), found {}",
            v.len()
        )));
    }
    let ok =
        v.iter().all(|x| x.is_finite()) && v[1] > v[0] && v[4] > v[3] && v[2] > 0.0 && v[5] > 0.0;
    if !ok {
        return Err(input_err(anyhow!(
            "--grid '{text}': allowed x1 > x0, z1 > z0, dx > 0, dz > 0"
        )));
    }
    let n = ((v[1] - v[0]) / v[2] + 1.0) * ((v[4] - v[3]) / v[5] + 1.0);
    if n > sphflume::analysis::spec::MAX_GRID_NODES as f64 {
        return Err(input_err(anyhow!(
            "--grid '{text}': {n:.3e} nodes; allowed at most {}",
            sphflume::analysis::spec::MAX_GRID_NODES
        )));
    }
    Ok(Grid::new("grid", [v[0], v[1]], [v[3], v[4]], v[2], v[5]))
}

/// One frame onto one grid.
pub fn interpolate(a: InterpolateArgs) -> Result<()> {
    let (method, backend) = (Method::from(a.method), Backend::from(a.backend));
    if let Err(allowed) = sphflume::analysis::spec::coverage_min_allowed(a.coverage_min) {
        return Err(input_err(anyhow!(
            "--coverage-min {}: allowed {allowed}",
            a.coverage_min
        )));
    }
    if let Some(h) = a.hdx {
        let [lo, hi] = sphflume::scene::ANALYSIS_HDX_RANGE;
        if !(h.is_finite() && (lo..=hi).contains(&h)) {
            return Err(input_err(anyhow!("--hdx {h}: allowed [{lo:?}, {hi:?}]")));
        }
    }
    if let Some(s) = a.spacing {
        if !(s.is_finite() && s > 0.0) {
            return Err(input_err(anyhow!("--spacing {s}: allowed > 0 (m)")));
        }
    }
    let grid = parse_grid(&a.grid)?;
    // Unknown names are refused before the input is read; carried ones after.
    if let Some(f) = &a.fields {
        let known: Vec<&str> = INTERPOLATE_FIELDS.iter().map(|f| f.0).collect();
        if let Some(bad) = f
            .split(',')
            .map(str::trim)
            .find(|n| !n.is_empty() && !known.contains(n))
        {
            return Err(input_err(anyhow!(
                "--fields: unknown field '{bad}'; allowed {}",
                known.join(", ")
            )));
        }
    }
    let columns = match &a.columns {
        Some(c) => ColumnMap::parse(c).map_err(|e| input_err(anyhow!(e)))?,
        None => ColumnMap::default(),
    };
    let t_read = Instant::now();
    let mut source = driver::open_single(&a.input, &columns, a.spacing).map_err(input_err)?;
    if source.is_empty() {
        return Err(input_err(anyhow!("{}: no frames", a.input.display())));
    }
    let k = a.frame.unwrap_or(source.len() - 1);
    if k >= source.len() {
        return Err(input_err(anyhow!(
            "--frame {k}: allowed 0..{}",
            source.len() - 1
        )));
    }
    let cloud = source.take_frame(k, &a.input).map_err(input_err)?;
    let read_s = t_read.elapsed().as_secs_f64();
    let defaults = driver::snapshot_defaults(&source);
    let spacing = a
        .spacing
        .or(defaults.map(|d| d.2))
        .unwrap_or_else(|| driver::spacing_from_volumes(&cloud));
    let hdx = a
        .hdx
        .or(defaults.map(|d| d.1))
        .unwrap_or(sphflume::scene::HDX_DEFAULT);
    let kernel = defaults.map_or(KernelKind::WendlandC2, |d| d.0);
    let asked = interpolate_fields(a.fields.as_deref(), &cloud)?;
    let written = pipeline::Written::of(asked.iter().copied());
    let set = Settings {
        kernel,
        h: hdx * spacing,
        method,
        coverage_min: a.coverage_min,
        gradients: written.has(4),
    };
    let t_tree = Instant::now();
    let u: Vec<f64> = cloud.vel.iter().map(|v| v[0]).collect();
    let w: Vec<f64> = cloud.vel.iter().map(|v| v[1]).collect();
    // u and w always (the vorticity needs them); a carried scalar only when asked for.
    let (all, all_slots) = pipeline::cloud_fields(&cloud, &u, &w);
    let (fields, slots): (Vec<&[f64]>, Vec<usize>) = all
        .into_iter()
        .zip(all_slots)
        .enumerate()
        .filter(|(k, (_, s))| *k < 2 || written.has(*s))
        .map(|(_, fs)| fs)
        .unzip();
    let interp = Interpolator::new(
        set,
        &cloud.pos,
        &cloud.vol,
        cloud.h.as_deref(),
        &fields,
        matches!(backend, Backend::Kiddo),
    );
    let tree_s = t_tree.elapsed().as_secs_f64();
    let t_query = Instant::now();
    let mut frame = pipeline::grid_frame(&interp, &grid, &slots, backend, written);
    frame.time = cloud.time;
    let query_s = t_query.elapsed().as_secs_f64();
    let t_write = Instant::now();
    let prov = format!(
        "# sphflume interpolate --input {} --grid {} --method {} --backend {} (h = {} m, Σ = {} m)",
        a.input.display(),
        a.grid,
        arg_name(a.method),
        arg_name(a.backend),
        set.h,
        spacing
    );
    let mut meta = driver::snapshot_meta(&source);
    meta.provenance = prov.clone();
    let turbulence = cloud.scalar("k").is_some();
    let layout = sphflume::analysis::layouts::Layout {
        meta: &meta,
        turbulence,
    };
    sphflume::analysis::layouts::write_frame_nc(&a.out, &grid, &frame, &layout, written, a.deflate)
        .map_err(|e| anyhow!(e))
        .with_context(|| format!("writing {}", a.out.display()))?;
    if let Some(v) = &a.vtk {
        let fields = pipeline::frame_fields(&frame, written);
        sphflume::output::grid_vtk::write_vti(v, &grid, &fields, &prov).map_err(|e| anyhow!(e))?;
    }
    let write_s = t_write.elapsed().as_secs_f64();
    let wet = frame
        .coverage
        .iter()
        .filter(|&&c| c >= a.coverage_min)
        .count();
    if a.timings {
        println!(
            "{}",
            serde_json::json!({
                "particles": cloud.len(),
                "nodes": grid.len(),
                "wet_nodes": wet,
                "threads": rayon::current_num_threads(),
                "method": arg_name(a.method),
                "backend": arg_name(a.backend),
                "read_s": read_s,
                "tree_build_s": tree_s,
                "query_s": query_s,
                "write_s": write_s,
                "nodes_per_s": grid.len() as f64 / query_s.max(1e-12),
            })
        );
    }
    tracing::info!(
        particles = cloud.len(),
        nodes = grid.len(),
        wet,
        "wrote {}",
        a.out.display()
    );
    Ok(())
}

fn read_series(path: &Path, column: Option<&str>) -> Result<(Vec<f64>, Vec<f64>)> {
    let mut rdr = csv::ReaderBuilder::new()
        .comment(Some(b'#'))
        .trim(csv::Trim::All)
        .from_path(path)
        .map_err(|e| input_err(anyhow!("{}: {e}", path.display())))?;
    let headers: Vec<String> = rdr
        .headers()
        .map_err(|e| input_err(anyhow!("{}: header: {e}", path.display())))?
        .iter()
        .map(str::to_string)
        .collect();
    let col = match column {
        Some(c) => headers.iter().position(|h| h == c).ok_or_else(|| {
            input_err(anyhow!(
                "{}: header: expected a column '{c}', found {}",
                path.display(),
                headers.join(", ")
            ))
        })?,
        None => 1,
    };
    if headers.len() < 2 || col == 0 {
        return Err(input_err(anyhow!(
            "{}: header: expected an abscissa column then a value column, found {}",
            path.display(),
            headers.join(", ")
        )));
    }
    let (mut xs, mut ys) = (Vec::new(), Vec::new());
    for (k, rec) in rdr.records().enumerate() {
        let rec =
            rec.map_err(|e| input_err(anyhow!("{}: record {}: {e}", path.display(), k + 1)))?;
        let num = |c: usize| -> Result<f64> {
            let s = rec.get(c).unwrap_or("");
            s.parse::<f64>().map_err(|_| {
                input_err(anyhow!(
                    "{}: line {}, column '{}': expected a number, found '{s}'",
                    path.display(),
                    k + 2,
                    headers[c]
                ))
            })
        };
        xs.push(num(0)?);
        ys.push(num(col)?);
    }
    if xs.is_empty() {
        return Err(input_err(anyhow!(
            "{}: expected at least one data line, found none",
            path.display()
        )));
    }
    if xs.windows(2).any(|w| w[1] < w[0]) {
        return Err(input_err(anyhow!(
            "{}: column '{}': expected ascending values",
            path.display(),
            headers[0]
        )));
    }
    Ok((xs, ys))
}

/// Willmott's d (and RMSE, bias) as a JSON line.
pub fn compare(
    model: &Path,
    measured: &Path,
    column: Option<&str>,
    variant: VariantArg,
) -> Result<()> {
    let variant = Variant::from(variant);
    let (mx, my) = read_series(model, column)?;
    let (ox, oy) = read_series(measured, column)?;
    let at: Vec<f64> = if mx == ox {
        my.clone()
    } else {
        ox.iter()
            .map(|&x| willmott::interp_at(&mx, &my, x))
            .collect()
    };
    let s = willmott::skill(&at, &oy, variant);
    println!("{}", serde_json::to_string(&s)?);
    Ok(())
}
