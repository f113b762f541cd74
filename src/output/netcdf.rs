//! NetCDF-4 files following CF-1.10, for xarray, ParaView and every CF tool.
//!
//! Every file is written under a `.part.nc` name and renamed by [`NcFile::finish`], so a
//! killed run never leaves a truncated file under the final name. netcdf-c serialises
//! every call behind one lock: fields are computed in parallel and written here serially.
pub use super::cf::{AxisLabels, FileMeta, RunCoord, TIME_UNITS};
use crate::real::Real;
use std::path::{Path, PathBuf};

/// zlib level of a run's chunked variables (with shuffle).
pub const DEFLATE_DEFAULT: u8 = 4;

/// A NetCDF file being written.
pub struct NcFile {
    file: Option<netcdf::FileMut>,
    tmp: PathBuf,
    path: PathBuf,
    /// Chunked (field) variables stored as f32; see [`NcFile::single_precision`].
    f32_fields: bool,
    /// zlib level of the chunked variables defined from now on (0: none).
    deflate: u8,
    /// Names of the run's scalar coordinates, listed in every data variable's `coordinates`.
    run_coords: String,
}

/// One variable's metadata.
#[derive(Debug, Clone, Copy, Default)]
pub struct VarMeta<'a> {
    /// UDUNITS string.
    pub units: &'a str,
    /// CF standard name, when one exists.
    pub standard_name: Option<&'a str>,
    /// Human-readable name.
    pub long_name: &'a str,
    /// CF cell_methods (e.g. `time: mean`).
    pub cell_methods: Option<&'a str>,
}

fn err(path: &Path, what: &str, e: impl std::fmt::Display) -> String {
    format!("{}: {what}: {e}", path.display())
}

/// Chunk cache per variable of the files opened after the first call (bytes).
const CHUNK_CACHE: usize = 1 << 20;

/// Sets libnetcdf's default chunk cache to [`CHUNK_CACHE`] per variable, once per process.
/// The library's default (16–64 MB a variable, by build) keeps every written chunk of a
/// series open for appending: on the reference scene, two grid series of ten variables grew
/// the run by about 2.3 MB a frame, 370 MB over 80 s. A series is written frame by frame
/// and never read back while open, so a cache of one chunk loses nothing.
fn small_chunk_cache() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let _guard = netcdf_sys::libnetcdf_lock.lock();
        // SAFETY: a plain setter of the library's defaults, under the crate's library lock.
        unsafe {
            netcdf_sys::nc_set_chunk_cache(CHUNK_CACHE, 37, 0.75);
        }
    });
}

impl NcFile {
    /// Create with the CF global attributes and the run's scalar coordinates.
    pub fn create_for(path: &Path, title: &str, meta: &FileMeta) -> Result<Self, String> {
        let mut nc = Self::create(path, title, &meta.provenance)?;
        for c in &meta.run {
            nc.add(
                &c.name,
                &[],
                meta_of(&c.units, None, &c.long_name),
                None,
                false,
            )?;
            nc.put(&c.name, &[c.value], &[], &[])?;
        }
        nc.run_coords = meta
            .run
            .iter()
            .map(|c| c.name.as_str())
            .collect::<Vec<_>>()
            .join(" ");
        Ok(nc)
    }

    /// Create with the CF global attributes; `scene` is the resolved scene (or analysis) TOML.
    pub fn create(path: &Path, title: &str, scene: &str) -> Result<Self, String> {
        small_chunk_cache();
        let tmp = crate::durable::part_path(path);
        let mut file = netcdf::create(&tmp).map_err(|e| err(&tmp, "create", e))?;
        let history = format!(
            "{} created by sphflume {}",
            chrono_like_now(),
            crate::VERSION
        );
        for (k, v) in [
            ("Conventions", "CF-1.10"),
            ("title", title),
            ("institution", "sphflume"),
            (
                "source",
                &format!(
                    "sphflume {} (WCSPH, Lagrangian-to-Eulerian analysis)",
                    crate::VERSION
                ),
            ),
            ("history", &history),
            ("references", "De Padova et al. (2018), Water 10, 387"),
            ("scene", scene),
        ] {
            file.add_attribute(k, v).map_err(|e| err(&tmp, k, e))?;
        }
        Ok(Self {
            file: Some(file),
            tmp,
            path: path.to_path_buf(),
            f32_fields: false,
            deflate: DEFLATE_DEFAULT,
            run_coords: String::new(),
        })
    }

    /// Reopen a file for appending after a checkpoint: under its final name (an interrupted
    /// run, renamed back to the temporary one) or its temporary name (a killed run).
    /// The `scene` attribute becomes `scene`, the resolved scene of the run that continues
    /// the file (a resumed run may have a new end), so that the file describes the run that
    /// completes it.
    pub fn reopen(path: &Path, scene: &str) -> Result<Self, String> {
        small_chunk_cache();
        let tmp = crate::durable::part_path(path);
        if path.exists() {
            std::fs::rename(path, &tmp).map_err(|e| err(path, "rename for resuming", e))?;
        }
        let mut file = netcdf::append(&tmp).map_err(|e| err(&tmp, "reopen for resuming", e))?;
        file.add_attribute("scene", scene)
            .map_err(|e| err(&tmp, "scene", e))?;
        Ok(Self {
            file: Some(file),
            tmp,
            path: path.to_path_buf(),
            f32_fields: false,
            deflate: DEFLATE_DEFAULT,
            run_coords: String::new(),
        })
    }

    /// Flush to disk (at checkpoints): the library's buffers, then the kernel's, so that a
    /// checkpoint on disk is never ahead of the data it continues.
    pub fn sync(&mut self) -> Result<(), String> {
        let tmp = self.tmp.clone();
        self.f().sync().map_err(|e| err(&tmp, "sync", e))?;
        std::fs::File::open(&tmp)
            .and_then(|f| f.sync_all())
            .map_err(|e| format!("{}: sync: {e}", tmp.display()))
    }

    fn f(&mut self) -> &mut netcdf::FileMut {
        self.file.as_mut().expect("file not finished")
    }

    /// A dimension; `None` = unlimited.
    pub fn dim(&mut self, name: &str, len: Option<usize>) -> Result<(), String> {
        let tmp = self.tmp.clone();
        match len {
            Some(n) => self.f().add_dimension(name, n).map(|_| ()),
            None => self.f().add_unlimited_dimension(name).map(|_| ()),
        }
        .map_err(|e| err(&tmp, name, e))
    }

    /// A coordinate variable `name(name)` with CF axis (none when empty) and units; values written now
    /// (empty for an unlimited time axis filled by [`NcFile::put`]).
    pub fn coord(
        &mut self,
        name: &str,
        values: &[Real],
        axis: &str,
        meta: VarMeta,
    ) -> Result<(), String> {
        // CF forbids a _FillValue on a coordinate variable: every value is defined.
        self.add(name, &[name], meta, None, false)?;
        let tmp = self.tmp.clone();
        let mut v = self.f().variable_mut(name).expect("just added");
        if !axis.is_empty() {
            v.put_attribute("axis", axis)
                .map_err(|e| err(&tmp, name, e))?;
        }
        if !values.is_empty() {
            v.put_values(values, ..).map_err(|e| err(&tmp, name, e))?;
        }
        Ok(())
    }

    /// The grid axes `x(x)` and `z(z)` with the scene's labels; each says its exact node
    /// spacing in `grid_spacing` (differences of the stored values round), so that a reader
    /// rebuilds the very grid.
    pub fn grid_axes(
        &mut self,
        xs: &[Real],
        zs: &[Real],
        spacing: [Real; 2],
        labels: &AxisLabels,
    ) -> Result<(), String> {
        self.dim("x", Some(xs.len()))?;
        self.dim("z", Some(zs.len()))?;
        // CF's name for the x of a Cartesian frame (without it CF tools take x for longitude).
        let x = meta_of("m", Some("projection_x_coordinate"), &labels.x);
        self.coord("x", xs, "X", x)?;
        self.coord("z", zs, "Z", meta_of("m", labels.z_standard, labels.z))?;
        let tmp = self.tmp.clone();
        for (name, d) in [("x", spacing[0]), ("z", spacing[1])] {
            self.f()
                .variable_mut(name)
                .expect("just added")
                .put_attribute("grid_spacing", d)
                .map_err(|e| err(&tmp, name, e))?;
        }
        self.var_attr("z", "positive", "up")
    }

    /// An unlimited `time` axis: the CF coordinate `time` holds the scheduled sample times,
    /// so that runs of one scene share their time values, and `time_actual` the simulated
    /// time of the step that was sampled (at most one Δt later).
    pub fn time_axis(&mut self) -> Result<(), String> {
        self.dim("time", None)?;
        self.coord(
            "time",
            &[],
            "T",
            meta_of(TIME_UNITS, Some("time"), "scheduled sample time"),
        )?;
        self.var_attr("time", "calendar", "proleptic_gregorian")?;
        self.add(
            "time_actual",
            &["time"],
            meta_of(TIME_UNITS, None, "simulated time of the sampled step"),
            None,
            false,
        )?;
        self.var_attr("time_actual", "calendar", "proleptic_gregorian")
    }

    /// Record `k` of [`NcFile::time_axis`].
    pub fn put_time(&mut self, k: usize, nominal: Real, actual: Real) -> Result<(), String> {
        self.put("time", &[nominal], &[k], &[1])?;
        self.put("time_actual", &[actual], &[k], &[1])
    }

    /// The averaging window of a time statistic as a `time` axis of length 1 (the window's
    /// midpoint) with bounds `time_bnds` = [start, end]: the CF form of a time mean. The
    /// statistics lie on (time, …) and say `cell_methods = "time: mean"`.
    pub fn time_window(&mut self, start: Real, end: Real) -> Result<(), String> {
        self.dim("time", Some(1))?;
        self.dim("nv", Some(2))?;
        self.coord(
            "time",
            &[0.5 * (start + end)],
            "T",
            meta_of(TIME_UNITS, Some("time"), "midpoint of the averaging window"),
        )?;
        self.var_attr("time", "calendar", "proleptic_gregorian")?;
        self.bounds("time", &[start, end])
    }

    /// Cell bounds `<coord>_bnds(<coord>, nv)` of coordinate `coord` ([lower, upper] per
    /// cell, row-major); the dimension `nv` must exist.
    pub fn bounds(&mut self, coord: &str, values: &[Real]) -> Result<(), String> {
        let name = format!("{coord}_bnds");
        self.var_attr(coord, "bounds", &name)?;
        let tmp = self.tmp.clone();
        // A boundary variable takes its units and calendar from its coordinate (CF 7.1).
        self.f()
            .add_variable::<f64>(&name, &[coord, "nv"])
            .map_err(|e| err(&tmp, &name, e))?;
        self.put(&name, values, &[0, 0], &[values.len() / 2, 2])
    }

    /// The time of a statistic that has no time axis (a phase average, on phase): a scalar
    /// `time` at the window's midpoint; the window itself is in `averaging_window`.
    pub fn time_scalar(&mut self, t: Real) -> Result<(), String> {
        self.add(
            "time",
            &[],
            meta_of(TIME_UNITS, Some("time"), "midpoint of the averaging window"),
            None,
            false,
        )?;
        self.var_attr("time", "axis", "T")?;
        self.var_attr("time", "calendar", "proleptic_gregorian")?;
        self.put("time", &[t], &[], &[])
    }

    /// Station names, the CF `timeseries_id` (`featureType = timeSeries` is the caller's
    /// to declare, where the stations carry time series).
    pub fn station_names(&mut self, names: &[String]) -> Result<(), String> {
        let tmp = self.tmp.clone();
        let e = |x| err(&tmp, "station_name", x);
        let mut v = self
            .f()
            .add_string_variable("station_name", &["station"])
            .map_err(e)?;
        v.put_attribute("cf_role", "timeseries_id")
            .map_err(|x| err(&tmp, "station_name", x))?;
        v.put_attribute("long_name", "station name")
            .map_err(|x| err(&tmp, "station_name", x))?;
        for (k, n) in names.iter().enumerate() {
            v.put_string(n, [k])
                .map_err(|x| err(&tmp, "station_name", x))?;
        }
        Ok(())
    }

    /// Store the chunked (field) variables defined from now on as 32-bit floats (values are
    /// still passed as f64 and rounded by the library); coordinates stay f64. For the
    /// instantaneous and phase series, where 7 digits are more than the fields carry and the
    /// files are the bulk of a run's output.
    pub fn single_precision(&mut self) {
        self.f32_fields = true;
    }

    /// The zlib level (0–9, 0: none) of the chunked variables defined from now on; the
    /// default is [`DEFLATE_DEFAULT`].
    pub fn deflate(&mut self, level: u8) {
        self.deflate = level.min(9);
    }

    /// An f64 variable with NaN fill (f32 after [`NcFile::single_precision`] when chunked);
    /// `chunk` = chunk shape (zlib at [`NcFile::deflate`]'s level, with shuffle).
    pub fn var(
        &mut self,
        name: &str,
        dims: &[&str],
        meta: VarMeta,
        chunk: Option<&[usize]>,
    ) -> Result<(), String> {
        self.add(name, dims, meta, chunk, true)
    }

    /// An auxiliary coordinate variable (a station's x, a line's points): no fill value, no
    /// `coordinates` of its own.
    pub fn aux(&mut self, name: &str, dims: &[&str], meta: VarMeta) -> Result<(), String> {
        self.add(name, dims, meta, None, false)
    }

    /// [`NcFile::var`], with the NaN fill or without it (`fill`).
    fn add(
        &mut self,
        name: &str,
        dims: &[&str],
        meta: VarMeta,
        chunk: Option<&[usize]>,
        fill: bool,
    ) -> Result<(), String> {
        let tmp = self.tmp.clone();
        let e = |x| err(&tmp, name, x);
        let single = self.f32_fields && chunk.is_some();
        let deflate = self.deflate;
        let mut v = if single {
            self.f().add_variable::<f32>(name, dims).map_err(e)?
        } else {
            self.f().add_variable::<f64>(name, dims).map_err(e)?
        };
        if let Some(c) = chunk {
            v.set_chunking(c).map_err(|x| err(&tmp, name, x))?;
            if deflate > 0 {
                v.set_compression(deflate.into(), true)
                    .map_err(|x| err(&tmp, name, x))?;
            }
        }
        if fill {
            if single {
                v.set_fill_value(f32::NAN)
            } else {
                v.set_fill_value(Real::NAN)
            }
            .map_err(|x| err(&tmp, name, x))?;
        }
        if !meta.units.is_empty() {
            v.put_attribute("units", meta.units)
                .map_err(|x| err(&tmp, name, x))?;
        }
        v.put_attribute("long_name", meta.long_name)
            .map_err(|x| err(&tmp, name, x))?;
        if let Some(s) = meta.standard_name {
            v.put_attribute("standard_name", s)
                .map_err(|x| err(&tmp, name, x))?;
        }
        if let Some(s) = meta.cell_methods {
            v.put_attribute("cell_methods", s)
                .map_err(|x| err(&tmp, name, x))?;
        }
        if fill && !self.run_coords.is_empty() {
            let c = self.run_coords.clone();
            self.var_attr(name, "coordinates", &c)?;
        }
        Ok(())
    }

    /// The CF `coordinates` of a data variable: `names` and the run's scalar coordinates.
    pub fn coordinates(&mut self, var: &str, names: &str) -> Result<(), String> {
        let all = [names, self.run_coords.as_str()]
            .iter()
            .filter(|s| !s.is_empty())
            .copied()
            .collect::<Vec<_>>()
            .join(" ");
        if all.is_empty() {
            return Ok(());
        }
        self.var_attr(var, "coordinates", &all)
    }

    /// A string attribute on a variable.
    pub fn var_attr(&mut self, var: &str, key: &str, value: &str) -> Result<(), String> {
        let tmp = self.tmp.clone();
        let mut v = self
            .f()
            .variable_mut(var)
            .ok_or_else(|| err(&tmp, var, "no such variable"))?;
        v.put_attribute(key, value)
            .map(|_| ())
            .map_err(|e| err(&tmp, var, e))
    }

    /// A global attribute.
    pub fn global_attr(&mut self, key: &str, value: &str) -> Result<(), String> {
        let tmp = self.tmp.clone();
        self.f()
            .add_attribute(key, value)
            .map(|_| ())
            .map_err(|e| err(&tmp, key, e))
    }

    /// Write `values` into `var` at `start` with shape `count` (row-major).
    pub fn put(
        &mut self,
        var: &str,
        values: &[Real],
        start: &[usize],
        count: &[usize],
    ) -> Result<(), String> {
        let tmp = self.tmp.clone();
        let mut v = self
            .f()
            .variable_mut(var)
            .ok_or_else(|| err(&tmp, var, "no such variable"))?;
        let ext: Vec<netcdf::Extent> = start
            .iter()
            .zip(count)
            .map(|(&s, &c)| (s..s + c).into())
            .collect();
        v.put_values(values, ext.as_slice())
            .map_err(|e| err(&tmp, var, e))
    }

    /// Close and rename to the final name.
    pub fn finish(&mut self) -> Result<(), String> {
        if let Some(f) = self.file.take() {
            f.close().map_err(|e| err(&self.tmp, "close", e))?;
            crate::durable::commit_part(&self.tmp, &self.path)
                .map_err(|e| err(&self.path, "rename", e))?;
        }
        Ok(())
    }

    /// Final path.
    pub fn path(&self) -> &Path {
        &self.path
    }
}

/// [`VarMeta`] without cell methods.
pub fn meta_of<'a>(
    units: &'a str,
    standard_name: Option<&'a str>,
    long_name: &'a str,
) -> VarMeta<'a> {
    VarMeta {
        units,
        standard_name,
        long_name,
        cell_methods: None,
    }
}

/// UTC time as `YYYY-MM-DDTHH:MM:SSZ` from the system clock (civil-from-days, Hinnant).
pub fn chrono_like_now() -> String {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_secs() as i64)
        .unwrap_or(0);
    let days = secs.div_euclid(86_400);
    let sod = secs.rem_euclid(86_400);
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!(
        "{y:04}-{m:02}-{d:02}T{:02}:{:02}:{:02}Z",
        sod / 3600,
        (sod / 60) % 60,
        sod % 60
    )
}
