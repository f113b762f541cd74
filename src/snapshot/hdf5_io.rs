use super::{Frame, SnapshotError};
use crate::durable::part_path;
use crate::solver::{FrameSink, Simulation};
use hdf5::types::VarLenUnicode;
use std::path::{Path, PathBuf};
use std::str::FromStr;

const FORMAT: &str = "sphflume-particles";
const FORMAT_VERSION: u32 = 1;

fn h5err<'a>(path: &'a Path, what: &str) -> impl Fn(hdf5::Error) -> SnapshotError + 'a {
    let what = what.to_string();
    // HDF5 stamps a failed write with ctime(), which ends in a newline: one line per error.
    move |e| SnapshotError::Hdf5 {
        path: path.to_path_buf(),
        what: what.clone(),
        message: e
            .to_string()
            .split_whitespace()
            .collect::<Vec<_>>()
            .join(" "),
    }
}

fn write_str_attr(
    loc: &hdf5::Location,
    name: &str,
    value: &str,
    path: &Path,
) -> Result<(), SnapshotError> {
    // VarLenUnicode cannot hold NUL; scene text never contains one.
    let v = VarLenUnicode::from_str(&value.replace('\0', "")).expect("NUL removed");
    loc.new_attr::<VarLenUnicode>()
        .shape(())
        .create(name)
        .and_then(|a| a.write_scalar(&v))
        .map_err(h5err(path, name))
}

/// Units of the frame datasets (UDUNITS strings), also the XDMF sidecar's.
pub const UNITS: [(&str, &str); 11] = [
    ("x", "m"),
    ("z", "m"),
    ("u", "m s-1"),
    ("w", "m s-1"),
    ("rho", "kg m-3"),
    ("p", "Pa"),
    ("mass", "kg m-1"),
    ("id", "1"),
    ("k", "m2 s-2"),
    ("eps", "m2 s-3"),
    ("nut", "m2 s-1"),
];

/// One frame dataset: chunked (whole frame up to 64 Ki values a chunk), shuffled and
/// deflated (zlib level 4, as the NetCDF outputs), with its `units`.
fn dataset<T: hdf5::H5Type>(
    g: &hdf5::Group,
    n: &str,
    v: &[T],
    tmp: &Path,
    frame: &str,
) -> Result<(), SnapshotError> {
    let what = format!("{frame}/{n}");
    let b = g.new_dataset_builder().with_data(v);
    let d = if v.is_empty() {
        b.create(n)
    } else {
        b.chunk(v.len().min(1 << 16)).shuffle().deflate(4).create(n)
    }
    .map_err(h5err(tmp, &what))?;
    let units = UNITS.iter().find(|(k, _)| *k == n).map_or("1", |(_, u)| u);
    write_str_attr(&d, "units", units, tmp)
}

/// Writes frames into `particles.h5` (through `particles.part.h5`).
pub struct Hdf5Writer {
    path: PathBuf,
    tmp: PathBuf,
    file: Option<hdf5::File>,
    frames: usize,
}

impl Hdf5Writer {
    /// Create the file with its root attributes; `scene` is the resolved scene TOML.
    pub fn create(path: &Path, scene: &str) -> Result<Self, SnapshotError> {
        let tmp = part_path(path);
        let file = Self::create_file(&tmp, scene)?;
        Ok(Self {
            path: path.to_path_buf(),
            tmp,
            file: Some(file),
            frames: 0,
        })
    }

    /// A new file at `tmp` with the root attributes and an empty `/frames`.
    fn create_file(tmp: &Path, scene: &str) -> Result<hdf5::File, SnapshotError> {
        let tmp = tmp.to_path_buf();
        let file = hdf5::File::create(&tmp).map_err(h5err(&tmp, "create file"))?;
        write_str_attr(&file, "format", FORMAT, &tmp)?;
        file.new_attr::<u32>()
            .create("format_version")
            .and_then(|a| a.write_scalar(&FORMAT_VERSION))
            .map_err(h5err(&tmp, "format_version"))?;
        write_str_attr(&file, "sphflume_version", crate::VERSION, &tmp)?;
        write_str_attr(&file, "scene", scene, &tmp)?;
        file.create_group("frames")
            .map_err(h5err(&tmp, "/frames"))?;
        Ok(file)
    }

    /// Continue a file after a checkpoint that had written `frames` frames: the file under
    /// its final name (an interrupted run) or its temporary name (a killed one) is reopened
    /// under the temporary name and frames after the checkpoint are dropped.
    pub fn resume(path: &Path, frames: usize) -> Result<Self, SnapshotError> {
        let tmp = part_path(path);
        if path.exists() {
            std::fs::rename(path, &tmp).map_err(|e| SnapshotError::Hdf5 {
                path: path.to_path_buf(),
                what: "rename for resuming".into(),
                message: e.to_string(),
            })?;
        }
        // A write torn by a full disk after the checkpoint can leave the file's metadata
        // unable to drop the later frames in place: then the frames the checkpoint counts
        // are copied into a new file.
        // The sidecar is written again when the file is closed.
        let _ = std::fs::remove_file(super::xdmf::sidecar_path(path));
        match Self::trim(path, &tmp, frames) {
            Err(e @ SnapshotError::Hdf5 { .. }) => {
                tracing::warn!("{e}: rewriting the {frames} frames before the checkpoint");
                Self::rebuild(path, &tmp, frames).map_err(|r| SnapshotError::Hdf5 {
                    path: tmp.clone(),
                    what: "resume".into(),
                    message: format!("{e}; copying the frames into a new file: {r}"),
                })
            }
            other => other,
        }
    }

    /// [`Hdf5Writer::resume`] in place: drop the frames after the checkpoint.
    fn trim(path: &Path, tmp: &Path, frames: usize) -> Result<Self, SnapshotError> {
        let tmp = tmp.to_path_buf();
        let file = hdf5::File::open_rw(&tmp).map_err(h5err(&tmp, "reopen for resuming"))?;
        let group = file.group("frames").map_err(h5err(&tmp, "/frames"))?;
        let names = group.member_names().map_err(h5err(&tmp, "/frames"))?;
        let mut have = 0;
        for n in names {
            match n.parse::<usize>() {
                Ok(k) if k < frames => have += 1,
                _ => group
                    .unlink(&n)
                    .map_err(h5err(&tmp, &format!("/frames/{n}")))?,
            }
        }
        if have != frames {
            return Err(SnapshotError::Format {
                path: tmp,
                what: "frames before the checkpoint".into(),
                expected: frames.to_string(),
                found: have.to_string(),
            });
        }
        Ok(Self {
            path: path.to_path_buf(),
            tmp,
            file: Some(file),
            frames,
        })
    }

    /// [`Hdf5Writer::resume`] by copy: frames 0..`frames` of `tmp` into a new file that
    /// then takes its place.
    fn rebuild(path: &Path, tmp: &Path, frames: usize) -> Result<Self, SnapshotError> {
        let fresh = tmp.with_extension("rebuilt.h5");
        let copied = (|| -> Result<(), SnapshotError> {
            let reader = Hdf5Reader::open(tmp)?;
            let mut w = Self {
                path: path.to_path_buf(),
                tmp: fresh.clone(),
                file: Some(Self::create_file(&fresh, &reader.scene()?)?),
                frames: 0,
            };
            for k in 0..frames {
                w.write(&reader.read(k)?)?;
            }
            if let Some(f) = w.file.take() {
                f.close().map_err(h5err(&fresh, "close"))?;
            }
            Ok(())
        })();
        if let Err(e) = copied {
            // The copy must not keep the space a full disk is short of.
            let _ = std::fs::remove_file(&fresh);
            return Err(e);
        }
        std::fs::rename(&fresh, tmp).map_err(|e| SnapshotError::Hdf5 {
            path: fresh.clone(),
            what: "rename over the torn file".into(),
            message: e.to_string(),
        })?;
        Self::trim(path, tmp, frames)
    }

    /// Append a frame.
    pub fn write(&mut self, f: &Frame) -> Result<(), SnapshotError> {
        let tmp = &self.tmp;
        let file = self.file.as_ref().expect("writer not finished");
        let name = format!("frames/{:06}", self.frames);
        let g = file.create_group(&name).map_err(h5err(tmp, &name))?;
        g.new_attr::<f64>()
            .create("time")
            .and_then(|a| a.write_scalar(&f.time))
            .map_err(h5err(tmp, "time"))?;
        g.new_attr::<u64>()
            .create("step")
            .and_then(|a| a.write_scalar(&f.step))
            .map_err(h5err(tmp, "step"))?;
        for (n, v) in f.real_arrays() {
            // The k-ε fields exist only with a turbulence model.
            if !["k", "eps", "nut"].contains(&n) || !v.is_empty() {
                dataset(&g, n, v, tmp, &name)?;
            }
        }
        dataset(&g, "id", &f.id, tmp, &name)?;
        file.flush().map_err(h5err(tmp, "flush"))?;
        self.frames += 1;
        Ok(())
    }

    /// Close, rename to the final name and write the XDMF sidecar beside it.
    pub fn finish(&mut self) -> Result<(), SnapshotError> {
        if let Some(f) = self.file.take() {
            f.close().map_err(h5err(&self.tmp, "close"))?;
            crate::durable::commit_part(&self.tmp, &self.path).map_err(|e| {
                SnapshotError::Hdf5 {
                    path: self.path.clone(),
                    what: "rename".into(),
                    message: e.to_string(),
                }
            })?;
            super::xdmf::write_sidecar(&self.path)?;
        }
        Ok(())
    }
}

impl FrameSink for Hdf5Writer {
    fn name(&self) -> &'static str {
        "particles.h5"
    }
    fn checkpoint(&mut self) -> Result<Vec<u8>, String> {
        // Every frame is flushed when written: the count is the whole state. The kernel's
        // buffers go to the disk too, so the checkpoint is never ahead of the frames.
        std::fs::File::open(&self.tmp)
            .and_then(|f| f.sync_all())
            .map_err(|e| format!("{}: sync: {e}", self.tmp.display()))?;
        postcard::to_stdvec(&self.frames).map_err(|e| e.to_string())
    }
    fn frame(&mut self, sim: &Simulation) -> Result<(), String> {
        self.write(&Frame::from_sim(sim)).map_err(|e| e.to_string())
    }
    fn finish(&mut self, _sim: &Simulation) -> Result<(), String> {
        Hdf5Writer::finish(self).map_err(|e| e.to_string())
    }
}

/// Reads a `particles.h5`.
pub struct Hdf5Reader {
    path: PathBuf,
    file: hdf5::File,
    names: Vec<String>,
}

impl Hdf5Reader {
    /// Open and check the format attributes.
    pub fn open(path: &Path) -> Result<Self, SnapshotError> {
        let file = hdf5::File::open(path).map_err(h5err(path, "open"))?;
        let fmt: String = file
            .attr("format")
            .and_then(|a| a.read_scalar::<VarLenUnicode>())
            .map(|s| s.to_string())
            .map_err(h5err(path, "attribute 'format'"))?;
        if fmt != FORMAT {
            return Err(SnapshotError::Format {
                path: path.to_path_buf(),
                what: "attribute 'format'".into(),
                expected: FORMAT.into(),
                found: fmt,
            });
        }
        let frames = file.group("frames").map_err(h5err(path, "/frames"))?;
        // HDF5 does not guarantee member order: sort the zero-padded names.
        let mut names = frames.member_names().map_err(h5err(path, "/frames"))?;
        names.sort();
        Ok(Self {
            path: path.to_path_buf(),
            file,
            names,
        })
    }

    /// Number of frames.
    pub fn len(&self) -> usize {
        self.names.len()
    }
    /// True when the file holds no frame.
    pub fn is_empty(&self) -> bool {
        self.names.is_empty()
    }

    /// The resolved scene stored in the file.
    pub fn scene(&self) -> Result<String, SnapshotError> {
        self.file
            .attr("scene")
            .and_then(|a| a.read_scalar::<VarLenUnicode>())
            .map(|s| s.to_string())
            .map_err(h5err(&self.path, "attribute 'scene'"))
    }

    /// Read frame `k` (0-based), checking that all datasets have the same length.
    pub fn read(&self, k: usize) -> Result<Frame, SnapshotError> {
        let path = &self.path;
        let name = self.names.get(k).ok_or_else(|| SnapshotError::Format {
            path: path.clone(),
            what: "frame index".into(),
            expected: format!("< {}", self.names.len()),
            found: k.to_string(),
        })?;
        let gname = format!("frames/{name}");
        let g = self.file.group(&gname).map_err(h5err(path, &gname))?;
        let rd = |n: &str| -> Result<Vec<f64>, SnapshotError> {
            g.dataset(n)
                .and_then(|d| d.read_raw::<f64>())
                .map_err(h5err(path, &format!("{gname}/{n}")))
        };
        let mut f = Frame {
            time: g
                .attr("time")
                .and_then(|a| a.read_scalar())
                .map_err(h5err(path, &format!("{gname} attribute 'time'")))?,
            step: g
                .attr("step")
                .and_then(|a| a.read_scalar())
                .map_err(h5err(path, &format!("{gname} attribute 'step'")))?,
            x: rd("x")?,
            z: rd("z")?,
            u: rd("u")?,
            w: rd("w")?,
            rho: rd("rho")?,
            p: rd("p")?,
            mass: rd("mass")?,
            id: Vec::new(),
            // Present only in runs with turbulence.
            k: if g.link_exists("k") {
                rd("k")?
            } else {
                Vec::new()
            },
            eps: if g.link_exists("eps") {
                rd("eps")?
            } else {
                Vec::new()
            },
            // Absent also in files written before it was stored.
            nut: if g.link_exists("nut") {
                rd("nut")?
            } else {
                Vec::new()
            },
        };
        f.id = g
            .dataset("id")
            .and_then(|d| d.read_raw::<u32>())
            .map_err(h5err(path, &format!("{gname}/id")))?;
        let n = f.x.len();
        for (what, len) in [
            ("z", f.z.len()),
            ("u", f.u.len()),
            ("w", f.w.len()),
            ("rho", f.rho.len()),
            ("p", f.p.len()),
            ("mass", f.mass.len()),
            ("id", f.id.len()),
            ("k", if f.k.is_empty() { n } else { f.k.len() }),
            ("eps", if f.eps.is_empty() { n } else { f.eps.len() }),
            ("nut", if f.nut.is_empty() { n } else { f.nut.len() }),
        ] {
            if len != n {
                return Err(SnapshotError::Format {
                    path: path.clone(),
                    what: format!("{gname}/{what}"),
                    expected: format!("{n} values (as x)"),
                    found: len.to_string(),
                });
            }
        }
        Ok(f)
    }
}
