//! Particle time series written by other codes, as frames with times, so that their runs are
//! time- and phase-averaged as sphflume's own are:
//!
//! - a ParaView collection (`.pvd`) of `.vtu` (or `.csv`) frames, each with its `timestep`;
//! - a pattern with one `*` in the file name (`PartFluid_*.csv`, `run_*.vtu`,
//!   `dam_break_*.hdf5`): the files whose `*` stands for a number n, in its order (files of
//!   other names only where none has a number, by name); a frame's time is the one its file
//!   carries (a DualSPHysics PartVTK CSV head, a PySPH file's `solver_data`), else
//!   `time_start + (n − n₀) · frame_interval`, n₀ the first file's number;
//! - a PySPH output file (HDF5, `pysph.solver.utils.dump`): `/particles/<array>/arrays/…` with
//!   the time in `/solver_data@t`.
use super::cloud::{Cloud, ColumnMap, ReadError, VolumeRule};
use crate::real::Real;
use std::path::{Path, PathBuf};

/// How the frames of a series get their times, and which particles of a PySPH file count.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SeriesOptions {
    /// Time between frames (s) for files that carry no time.
    pub frame_interval: Option<Real>,
    /// Time of the first frame (s) with `frame_interval`. Default 0.
    pub time_start: Real,
    /// The particle array of a PySPH file. Default `fluid`, else the only one.
    pub array: Option<String>,
}

/// One frame of a series: its file and, where the list gives it, its time.
#[derive(Debug, Clone, PartialEq)]
pub struct SeriesFrame {
    /// File.
    pub path: PathBuf,
    /// Time (s), from the `.pvd` or the interval; None: the file's own.
    pub time: Option<Real>,
    /// `time` comes from the frame interval: the file's own time wins where it has one.
    pub fallback: bool,
}

fn err(path: &Path, place: &str, expected: &str, found: impl Into<String>) -> ReadError {
    ReadError::Format {
        path: path.to_path_buf(),
        place: place.into(),
        expected: expected.into(),
        found: found.into(),
    }
}

/// The frames a `.pvd` lists (its `DataSet` entries, paths relative to it), in time order.
pub fn pvd_frames(path: &Path) -> Result<Vec<SeriesFrame>, ReadError> {
    let text = std::fs::read_to_string(path).map_err(|e| ReadError::Io {
        path: path.to_path_buf(),
        message: e.to_string(),
    })?;
    let base = path.parent().unwrap_or(Path::new("."));
    let attr = |tag: &str, key: &str| -> Option<String> {
        let rest = tag.split(&format!("{key}=\"")).nth(1)?;
        Some(rest.split('"').next()?.to_string())
    };
    let mut frames = Vec::new();
    for (k, tag) in text.split("<DataSet").skip(1).enumerate() {
        let tag = tag.split('>').next().unwrap_or("");
        let place = format!("DataSet {k}");
        let file =
            attr(tag, "file").ok_or_else(|| err(path, &place, "a file attribute", tag.trim()))?;
        let t = attr(tag, "timestep")
            .ok_or_else(|| err(path, &place, "a timestep attribute", tag.trim()))?;
        let t: Real = t
            .trim()
            .parse()
            .map_err(|_| err(path, &place, "a numeric timestep", t.clone()))?;
        frames.push(SeriesFrame {
            path: base.join(file),
            time: Some(t),
            fallback: false,
        });
    }
    if frames.is_empty() {
        return Err(err(path, "Collection", "at least one DataSet", "none"));
    }
    frames.sort_by(|a, b| {
        a.time
            .partial_cmp(&b.time)
            .unwrap_or(std::cmp::Ordering::Equal)
    });
    Ok(frames)
}

/// The files matching `pattern` (one `*` in the file name), ordered by the number the `*`
/// stands for (names without one last, by name).
pub fn pattern_frames(pattern: &Path, opts: &SeriesOptions) -> Result<Vec<SeriesFrame>, ReadError> {
    let name = pattern
        .file_name()
        .map(|n| n.to_string_lossy().to_string())
        .unwrap_or_default();
    let Some((pre, post)) = name.split_once('*') else {
        return Err(err(pattern, "input", "a file name with one *", name));
    };
    if post.contains('*') {
        return Err(err(pattern, "input", "a file name with one *", name));
    }
    let dir = pattern.parent().filter(|d| !d.as_os_str().is_empty());
    let dir = dir.unwrap_or(Path::new("."));
    let entries = std::fs::read_dir(dir).map_err(|e| ReadError::Io {
        path: dir.to_path_buf(),
        message: e.to_string(),
    })?;
    let mut found: Vec<(Option<u64>, String)> = entries
        .flatten()
        .filter_map(|e| {
            let n = e.file_name().to_string_lossy().to_string();
            let mid = n.strip_prefix(pre)?.strip_suffix(post)?.to_string();
            Some((mid.parse::<u64>().ok(), n))
        })
        .collect();
    found.sort_by(|a, b| match (a.0, b.0) {
        (Some(x), Some(y)) => x.cmp(&y),
        (Some(_), None) => std::cmp::Ordering::Less,
        (None, Some(_)) => std::cmp::Ordering::Greater,
        (None, None) => a.1.cmp(&b.1),
    });
    // Numbered files are the frames; another file that matches (a `_stats.csv`) is not.
    if found.iter().any(|(n, _)| n.is_some()) {
        found.retain(|(n, _)| n.is_some());
    }
    if found.is_empty() {
        return Err(err(pattern, "input", "files matching the pattern", "none"));
    }
    let first = found[0].0;
    Ok(found
        .into_iter()
        .enumerate()
        .map(|(k, (num, n))| {
            let steps = match (num, first) {
                (Some(a), Some(b)) => (a - b) as Real,
                _ => k as Real,
            };
            SeriesFrame {
                path: dir.join(n),
                time: opts.frame_interval.map(|dt| opts.time_start + steps * dt),
                fallback: true,
            }
        })
        .collect())
}

/// True if `path` is a PySPH output file (an HDF5 file with `/particles` and
/// `/solver_data`).
#[cfg(feature = "hdf5")]
pub fn is_pysph(path: &Path) -> bool {
    hdf5::File::open(path)
        .map(|f| f.group("particles").is_ok() && f.group("solver_data").is_ok())
        .unwrap_or(false)
}

/// A PySPH output file as a frame: x, y (vertical), u, v, m, rho of the chosen array and h, p
/// where stored (a property PySPH did not store has length 0), at `/solver_data@t`.
#[cfg(feature = "hdf5")]
pub fn read_pysph(path: &Path, opts: &SeriesOptions) -> Result<Cloud, ReadError> {
    let h5 = |place: &str, e: hdf5::Error| {
        err(path, place, "a readable PySPH output file", e.to_string())
    };
    let f = hdf5::File::open(path).map_err(|e| h5("file", e))?;
    let t: Real = f
        .group("solver_data")
        .and_then(|g| g.attr("t"))
        .and_then(|a| a.read_scalar())
        .map_err(|e| h5("/solver_data@t", e))?;
    let parts = f.group("particles").map_err(|e| h5("/particles", e))?;
    let names = parts.member_names().map_err(|e| h5("/particles", e))?;
    let array = match &opts.array {
        Some(a) => a.clone(),
        None if names.iter().any(|n| n == "fluid") => "fluid".into(),
        None if names.len() == 1 => names[0].clone(),
        None => {
            return Err(err(
                path,
                "/particles",
                "an array named fluid, or input.array naming one",
                names.join(", "),
            ))
        }
    };
    let arrays = parts.group(&format!("{array}/arrays")).map_err(|_| {
        err(
            path,
            "/particles",
            &format!("an array '{array}'"),
            names.join(", "),
        )
    })?;
    let read = |prop: &str| -> Option<Vec<Real>> {
        let d = arrays.dataset(prop).ok()?;
        let v: Vec<Real> = d.read_raw::<Real>().ok()?;
        (!v.is_empty()).then_some(v)
    };
    let need = |prop: &str| {
        read(prop).ok_or_else(|| {
            err(
                path,
                &format!("/particles/{array}/arrays/{prop}"),
                "a stored property",
                "none (not in the file's output arrays)",
            )
        })
    };
    let (x, y, u, v, m, rho) = (
        need("x")?,
        need("y")?,
        need("u")?,
        need("v")?,
        need("m")?,
        need("rho")?,
    );
    let n = x.len();
    if [&y, &u, &v, &m, &rho].iter().any(|a| a.len() != n) {
        return Err(err(
            path,
            &array,
            "properties of equal length",
            "unequal lengths",
        ));
    }
    let mut scalars = vec![("rho".to_string(), rho.clone())];
    if let Some(p) = read("p") {
        scalars.push(("p".into(), p));
    }
    let cloud = Cloud {
        time: t,
        pos: x.iter().zip(&y).map(|(a, b)| [*a, *b]).collect(),
        vel: u.iter().zip(&v).map(|(a, b)| [*a, *b]).collect(),
        vol: m.iter().zip(&rho).map(|(m, r)| m / r).collect(),
        h: read("h"),
        scalars,
    };
    cloud.validate(path)?;
    Ok(cloud)
}

/// Frame `f` of a series: read by its extension, at the series' time where it gives one.
pub fn read_frame(
    f: &SeriesFrame,
    map: &ColumnMap,
    rule: VolumeRule,
    opts: &SeriesOptions,
) -> Result<Cloud, ReadError> {
    let ext = f
        .path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default();
    // Only the PySPH reader takes options.
    #[cfg(not(feature = "hdf5"))]
    let _ = opts;
    // (frame, whether the file carries its time: a PartVTK head, a PySPH file's).
    let (mut c, own) = match ext.as_str() {
        "csv" | "txt" => super::cloud::read_csv_timed(&f.path, map, rule)?,
        #[cfg(feature = "vtk")]
        "vtu" => (super::cloud::read_vtu(&f.path, rule)?, false),
        #[cfg(feature = "hdf5")]
        "h5" | "hdf5" => (read_pysph(&f.path, opts)?, true),
        _ => {
            return Err(err(
                &f.path,
                "extension",
                "a series frame .csv, .vtu or PySPH .hdf5",
                format!("'.{ext}'"),
            ))
        }
    };
    if let Some(t) = f.time {
        if !(f.fallback && own) {
            c.time = t;
        }
    }
    Ok(c)
}
