//! The XDMF 2 sidecar of `particles.h5` (`particles.xdmf`), through which ParaView and VisIt
//! open the particle frames directly (VTK's `vtkXdmfReader`): a temporal collection with one
//! grid per frame, its time, the particles as poly-vertices at (x, z), and every dataset of
//! the frame as a point array (`velocity` as the vector (u, w, 0), as in the `.vtu` frames),
//! each with its units. The sidecar is written from the file's contents, so it describes
//! whatever the file holds, also after a resumed run.
use super::hdf5_io::UNITS;
use super::SnapshotError;
use std::fmt::Write;
use std::path::{Path, PathBuf};

/// The sidecar's path beside `h5` (`particles.h5` → `particles.xdmf`).
pub fn sidecar_path(h5: &Path) -> PathBuf {
    h5.with_extension("xdmf")
}

/// One dataset as an XDMF `DataItem` of `n` values.
fn item(file: &str, frame: &str, name: &str, n: usize, uint: bool) -> String {
    let (ty, prec) = if uint { ("UInt", 4) } else { ("Float", 8) };
    format!(
        "<DataItem Dimensions=\"{n}\" NumberType=\"{ty}\" Precision=\"{prec}\" Format=\"HDF\">{file}:/frames/{frame}/{name}</DataItem>"
    )
}

fn units_of(name: &str) -> &'static str {
    UNITS
        .iter()
        .find(|(k, _)| *k == name)
        .map_or("1", |(_, u)| u)
}

/// Write `particles.xdmf` beside the closed file `h5`, atomically; its path.
pub fn write_sidecar(h5: &Path) -> Result<PathBuf, SnapshotError> {
    let e = |what: &str| {
        let what = what.to_string();
        move |err: hdf5::Error| SnapshotError::Hdf5 {
            path: h5.to_path_buf(),
            what: what.clone(),
            message: err.to_string(),
        }
    };
    let file = hdf5::File::open(h5).map_err(e("open for the XDMF sidecar"))?;
    let frames = file.group("frames").map_err(e("/frames"))?;
    let mut names = frames.member_names().map_err(e("/frames"))?;
    names.sort();
    // The sidecar lies beside the file and names it relatively, so the two move together.
    let fname = h5
        .file_name()
        .map(|f| f.to_string_lossy().to_string())
        .unwrap_or_default();
    let mut x = String::from(
        "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"2.0\">\n <Domain>\n  <Grid Name=\"particles\" GridType=\"Collection\" CollectionType=\"Temporal\">\n",
    );
    for name in &names {
        let g = frames.group(name).map_err(e(name))?;
        let t: f64 = g
            .attr("time")
            .and_then(|a| a.read_scalar())
            .map_err(e("time"))?;
        let n = g.dataset("x").map_err(e("x"))?.size();
        let mut members = g.member_names().map_err(e(name))?;
        members.sort();
        let _ = writeln!(
            x,
            "   <Grid Name=\"frame_{name}\" GridType=\"Uniform\">\n    <Time Value=\"{t:.12e}\"/>\n    <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"{n}\" NodesPerElement=\"1\"/>\n    <Geometry GeometryType=\"X_Y\">{}{}</Geometry>",
            item(&fname, name, "x", n, false),
            item(&fname, name, "z", n, false),
        );
        let _ = writeln!(
            x,
            "    <Attribute Name=\"velocity\" AttributeType=\"Vector\" Center=\"Node\"><Information Name=\"units\" Value=\"m s-1\"/><DataItem ItemType=\"Function\" Function=\"JOIN($0, $1, 0 * $0)\" Dimensions=\"{n} 3\">{}{}</DataItem></Attribute>",
            item(&fname, name, "u", n, false),
            item(&fname, name, "w", n, false),
        );
        for m in members
            .iter()
            .filter(|m| !["x", "z", "u", "w"].contains(&m.as_str()))
        {
            let _ = writeln!(
                x,
                "    <Attribute Name=\"{m}\" AttributeType=\"Scalar\" Center=\"Node\"><Information Name=\"units\" Value=\"{}\"/>{}</Attribute>",
                units_of(m),
                item(&fname, name, m, n, m == "id"),
            );
        }
        x.push_str("   </Grid>\n");
    }
    x.push_str("  </Grid>\n </Domain>\n</Xdmf>\n");
    let path = sidecar_path(h5);
    crate::durable::write_atomic(&path, x.as_bytes()).map_err(|err| SnapshotError::Hdf5 {
        path: path.clone(),
        what: "write".into(),
        message: err.to_string(),
    })?;
    Ok(path)
}
