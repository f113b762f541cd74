use super::{part_path, Frame, SnapshotError};
use crate::solver::{FrameSink, Simulation};
use hdf5::types::VarLenUnicode;
use std::path::{Path, PathBuf};
use std::str::FromStr;

const FORMAT: &str = "sphflume-particles";
const FORMAT_VERSION: u32 = 1;

fn h5err<'a>(path: &'a Path, what: &str) -> impl Fn(hdf5::Error) -> SnapshotError + 'a {
    let what = what.to_string();
    move |e| SnapshotError::Hdf5 {
        path: path.to_path_buf(),
        what: what.clone(),
        message: e.to_string(),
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
        Ok(Self {
            path: path.to_path_buf(),
            tmp,
            file: Some(file),
            frames: 0,
        })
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
        for (n, v) in [
            ("x", &f.x),
            ("z", &f.z),
            ("u", &f.u),
            ("w", &f.w),
            ("rho", &f.rho),
            ("p", &f.p),
            ("mass", &f.mass),
        ] {
            g.new_dataset_builder()
                .with_data(v.as_slice())
                .create(n)
                .map_err(h5err(tmp, &format!("{name}/{n}")))?;
        }
        g.new_dataset_builder()
            .with_data(f.id.as_slice())
            .create("id")
            .map_err(h5err(tmp, &format!("{name}/id")))?;
        for (n, v) in [("k", &f.k), ("eps", &f.eps), ("nut", &f.nut)] {
            if !v.is_empty() {
                g.new_dataset_builder()
                    .with_data(v.as_slice())
                    .create(n)
                    .map_err(h5err(tmp, &format!("{name}/{n}")))?;
            }
        }
        file.flush().map_err(h5err(tmp, "flush"))?;
        self.frames += 1;
        Ok(())
    }

    /// Close and rename to the final name.
    pub fn finish(&mut self) -> Result<(), SnapshotError> {
        if let Some(f) = self.file.take() {
            f.close().map_err(h5err(&self.tmp, "close"))?;
            super::commit_part(&self.tmp, &self.path).map_err(|e| SnapshotError::Hdf5 {
                path: self.path.clone(),
                what: "rename".into(),
                message: e.to_string(),
            })?;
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
