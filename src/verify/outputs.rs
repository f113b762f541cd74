//! Two job directories compared file by file, by bits: the same set of files (a missing or
//! an extra file is a difference), NetCDF by every variable's values and every attribute
//! (global and per variable; `history` holds the creation time and is left out), HDF5 by
//! every frame's floats, run summaries without their wall times, every other file by bytes.
//! The restart tests and the soak case read a resumed run against one never stopped.
use std::path::{Path, PathBuf};

/// Every difference between the outputs in `a` and `b`, one line each (empty: the same).
pub fn differences(a: &Path, b: &Path) -> Vec<String> {
    let rel = |d: &Path| -> Vec<PathBuf> {
        walk(d)
            .iter()
            .filter_map(|p| p.strip_prefix(d).ok().map(Path::to_path_buf))
            .collect()
    };
    let (ra, rb) = (rel(a), rel(b));
    let mut out = Vec::new();
    for d in [a, b] {
        if let Err(e) = std::fs::read_dir(d) {
            out.push(format!("{}: {e}", d.display()));
        }
    }
    if ra.is_empty() && rb.is_empty() {
        out.push(format!("{} and {}: no files", a.display(), b.display()));
    }
    for p in ra.iter().filter(|p| !rb.contains(p)) {
        out.push(format!("{}: only in {}", p.display(), a.display()));
    }
    for p in rb.iter().filter(|p| !ra.contains(p)) {
        out.push(format!("{}: only in {}", p.display(), b.display()));
    }
    for p in ra.iter().filter(|p| rb.contains(p)) {
        if let Err(e) = same_file(&a.join(p), &b.join(p)) {
            out.push(format!("{}: {e}", p.display()));
        }
    }
    out
}

/// Files under `d`, recursively, sorted.
pub fn walk(d: &Path) -> Vec<PathBuf> {
    let mut v = Vec::new();
    for e in std::fs::read_dir(d).into_iter().flatten().flatten() {
        let p = e.path();
        if p.is_dir() {
            v.extend(walk(&p));
        } else {
            v.push(p);
        }
    }
    v.sort();
    v
}

fn same_file(a: &Path, b: &Path) -> Result<(), String> {
    let name = a.to_string_lossy();
    if name.ends_with(".nc") {
        return same_nc(a, b);
    }
    if name.ends_with(".h5") {
        return same_h5(a, b);
    }
    if name.ends_with("summary.json") || name.ends_with("run.json") {
        let strip = |p: &Path| -> Result<serde_json::Value, String> {
            let text = std::fs::read_to_string(p).map_err(|e| e.to_string())?;
            let mut v: serde_json::Value =
                serde_json::from_str(&text).map_err(|e| e.to_string())?;
            if let Some(o) = v.as_object_mut() {
                // Wall times and how the run was split differ; everything else must not.
                for k in [
                    "seconds",
                    "wall_seconds",
                    "particle_steps_per_second",
                    "steps",
                    "threads",
                    "segments",
                ] {
                    o.remove(k);
                }
            }
            Ok(v)
        };
        return (strip(a)? == strip(b)?)
            .then_some(())
            .ok_or_else(|| "differs".into());
    }
    if name.ends_with("report.md") {
        let read = |p: &Path| std::fs::read_to_string(p).map_err(|e| e.to_string());
        let dir = |p: &Path| {
            p.parent()
                .map(|d| d.display().to_string())
                .unwrap_or_default()
        };
        return (mask_run_table(&read(a)?, &dir(a)) == mask_run_table(&read(b)?, &dir(b)))
            .then_some(())
            .ok_or_else(|| "differs".into());
    }
    let read = |p: &Path| std::fs::read(p).map_err(|e| e.to_string());
    (read(a)? == read(b)?)
        .then_some(())
        .ok_or_else(|| "differs".into())
}

/// The flume report of the run in `dir` without what two runs of one scene do not share:
/// the directory's name (the title, the table of runs) and the wall time (that table's
/// fourth column, section (e)).
fn mask_run_table(md: &str, dir: &str) -> String {
    let md = md.replace(dir, "<run>");
    let mut in_table = false;
    let mut out = String::with_capacity(md.len());
    for line in md.lines() {
        if line.starts_with("## ") {
            in_table = line.starts_with("## (e)");
        }
        let row = in_table && line.starts_with("| ") && !line.starts_with("| run |");
        if row {
            let cells: Vec<&str> = line.split('|').collect();
            for (k, c) in cells.iter().enumerate() {
                // Cells 1 and 4: the directory and the wall time.
                out.push_str(if k == 1 || k == 4 { "…" } else { c });
                out.push('|');
            }
        } else {
            out.push_str(line);
        }
        out.push('\n');
    }
    out
}

#[cfg(feature = "hdf5")]
fn same_h5(a: &Path, b: &Path) -> Result<(), String> {
    use crate::snapshot::Hdf5Reader;
    let open = |p: &Path| Hdf5Reader::open(p).map_err(|e| e.to_string());
    let (ra, rb) = (open(a)?, open(b)?);
    if ra.len() != rb.len() {
        return Err(format!("{} frames against {}", ra.len(), rb.len()));
    }
    for k in 0..ra.len() {
        let fa = ra.read(k).map_err(|e| e.to_string())?;
        let fb = rb.read(k).map_err(|e| e.to_string())?;
        if frame_bits(&fa) != frame_bits(&fb) {
            return Err(format!("frame {k} differs"));
        }
    }
    Ok(())
}

/// Without the format's reader: the bytes (an unreadable file is a difference).
#[cfg(not(all(feature = "hdf5", feature = "netcdf")))]
fn same_bytes(a: &Path, b: &Path) -> Result<(), String> {
    let read = |p: &Path| std::fs::read(p).map_err(|e| format!("{}: {e}", p.display()));
    (read(a)? == read(b)?)
        .then_some(())
        .ok_or_else(|| "differs".into())
}

#[cfg(not(feature = "hdf5"))]
fn same_h5(a: &Path, b: &Path) -> Result<(), String> {
    same_bytes(a, b)
}

/// Every float of a particle frame by its bits (`==` would call −0 and +0 equal and NaN
/// unequal to itself), with the ids and the step.
#[cfg(feature = "hdf5")]
fn frame_bits(f: &crate::snapshot::Frame) -> Vec<u64> {
    let floats = [
        &f.x, &f.z, &f.u, &f.w, &f.rho, &f.p, &f.mass, &f.k, &f.eps, &f.nut,
    ];
    let mut v = vec![f.time.to_bits(), f.step];
    for a in floats {
        v.push(a.len() as u64);
        v.extend(a.iter().map(|x| x.to_bits()));
    }
    v.extend(f.id.iter().map(|&i| u64::from(i)));
    v
}

/// Attributes of a NetCDF file or variable as (name, value) text, `history` left out.
#[cfg(feature = "netcdf")]
fn nc_attrs<'a>(it: impl Iterator<Item = netcdf::Attribute<'a>>) -> Vec<(String, String)> {
    let mut v: Vec<(String, String)> = it
        .filter(|a| a.name() != "history")
        .map(|a| (a.name().to_string(), format!("{:?}", a.value().ok())))
        .collect();
    v.sort();
    v
}

#[cfg(feature = "netcdf")]
fn same_nc(a: &Path, b: &Path) -> Result<(), String> {
    let open = |p: &Path| netcdf::open(p).map_err(|e| e.to_string());
    let (fa, fb) = (open(a)?, open(b)?);
    if nc_attrs(fa.attributes()) != nc_attrs(fb.attributes()) {
        return Err("global attributes differ".into());
    }
    let names = |f: &netcdf::File| {
        let mut v: Vec<String> = f.variables().map(|v| v.name()).collect();
        v.sort();
        v
    };
    if names(&fa) != names(&fb) {
        return Err("different variables".into());
    }
    for va in fa.variables() {
        let name = va.name();
        let vb = fb.variable(&name).ok_or(format!("{name} missing"))?;
        if nc_attrs(va.attributes()) != nc_attrs(vb.attributes()) {
            return Err(format!("attributes of {name} differ"));
        }
        // String variables (station names) compare as text, the rest bit for bit.
        if matches!(va.vartype(), netcdf::types::NcVariableType::String) {
            let strings = |v: &netcdf::Variable| -> Result<Vec<String>, String> {
                let n = v.len();
                (0..n)
                    .map(|k| v.get_string([k]).map_err(|e| e.to_string()))
                    .collect()
            };
            if strings(&va)? != strings(&vb)? {
                return Err(format!("{name} differs"));
            }
            continue;
        }
        let get = |v: &netcdf::Variable| v.get_values::<f64, _>(..).map_err(|e| e.to_string());
        let (xa, xb) = (get(&va)?, get(&vb)?);
        if xa.len() != xb.len() || xa.iter().zip(&xb).any(|(p, q)| p.to_bits() != q.to_bits()) {
            return Err(format!("{name} differs"));
        }
    }
    Ok(())
}

#[cfg(not(feature = "netcdf"))]
fn same_nc(a: &Path, b: &Path) -> Result<(), String> {
    same_bytes(a, b)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two directories of one run's kinds of file: a run summary, a text file and (with the
    /// format's reader) a NetCDF file with an attribute and a variable.
    fn tree(d: &Path, wall: f64, text: &str, attr: &str, value: f64) {
        std::fs::create_dir_all(d.join("analysis")).unwrap();
        let run = serde_json::json!({"wall_seconds": wall, "end": 2.0});
        std::fs::write(d.join("run.json"), run.to_string()).unwrap();
        std::fs::write(d.join("analysis/notes.txt"), text).unwrap();
        #[cfg(feature = "netcdf")]
        {
            let mut f = netcdf::create(d.join("analysis/g.nc")).unwrap();
            f.add_attribute("title", attr).unwrap();
            f.add_dimension("x", 2).unwrap();
            let mut v = f.add_variable::<f64>("u", &["x"]).unwrap();
            v.put_values(&[1.0, value], ..).unwrap();
        }
        #[cfg(not(feature = "netcdf"))]
        std::fs::write(d.join("analysis/g.nc"), format!("{attr}{value}")).unwrap();
    }

    /// The comparison finds each kind of difference it claims to (a planted one of each), and
    /// none where the runs differ only in wall time.
    #[test]
    fn test_differences_finds_each_planted_difference() {
        let t = tempfile::tempdir().unwrap();
        let (a, b) = (t.path().join("a"), t.path().join("b"));
        tree(&a, 1.0, "same", "t", 0.0);
        tree(&b, 9.0, "same", "t", 0.0);
        assert!(differences(&a, &b).is_empty(), "{:?}", differences(&a, &b));
        let planted = |edit: &dyn Fn(&Path), needle: &str| {
            let c = t.path().join(format!("c{}", needle.len()));
            tree(&c, 1.0, "same", "t", 0.0);
            edit(&c);
            let d = differences(&a, &c);
            assert!(d.iter().any(|l| l.contains(needle)), "{needle}: {d:?}");
            std::fs::remove_dir_all(&c).unwrap();
        };
        planted(
            &|c| std::fs::write(c.join("extra.txt"), "x").unwrap(),
            "only in",
        );
        planted(
            &|c| std::fs::remove_file(c.join("analysis/notes.txt")).unwrap(),
            "notes.txt: only in",
        );
        planted(
            &|c| std::fs::write(c.join("analysis/notes.txt"), "Same").unwrap(),
            "notes.txt: differs",
        );
        planted(
            &|c| {
                let run = serde_json::json!({"wall_seconds": 1.0, "end": 2.5});
                std::fs::write(c.join("run.json"), run.to_string()).unwrap()
            },
            "run.json: differs",
        );
        // −0 against +0: equal under `==`, a different bit pattern.
        planted(&|c| tree(c, 1.0, "same", "t", -0.0), "g.nc");
        planted(&|c| tree(c, 1.0, "same", "other title", 0.0), "g.nc");
        assert!(!differences(&a, &t.path().join("missing")).is_empty());
    }
}
