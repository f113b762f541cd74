//! Particle frames as VTK XML unstructured grids (`.vtu`) with a `.pvd` collection.
use crate::durable::part_path;
use crate::durable::write_atomic;
use crate::snapshot::Frame;
use crate::solver::{FrameSink, Simulation};
use std::path::{Path, PathBuf};
use vtkio::model::{
    Attribute, Attributes, ByteOrder, CellType, Cells, DataArray, DataSet, ElementType, IOBuffer,
    UnstructuredGridPiece, Version, VertexNumbers, Vtk,
};

/// Writes `vtk/frame_NNNNNN.vtu` per frame and keeps `particles.pvd` (a ParaView collection
/// with the frame times) up to date after every frame.
pub struct VtuSeries {
    dir: PathBuf,
    pvd: PathBuf,
    entries: Vec<(f64, String)>,
    scene_comment: String,
}

impl VtuSeries {
    /// Series under `out_dir`; `scene` (resolved TOML) goes into the `.pvd` as a comment.
    pub fn create(out_dir: &Path, scene: &str) -> std::io::Result<Self> {
        let dir = out_dir.join("vtk");
        std::fs::create_dir_all(&dir)?;
        Ok(Self {
            dir,
            pvd: out_dir.join("particles.pvd"),
            entries: Vec::new(),
            scene_comment: scene.replace("--", "- -"),
        })
    }

    /// Continue after a checkpoint whose state is `state` (the `.pvd` entries so far);
    /// frame files written after the checkpoint are overwritten as the run redoes them.
    pub fn resume(out_dir: &Path, scene: &str, state: &[u8]) -> Result<Self, String> {
        let mut s =
            Self::create(out_dir, scene).map_err(|e| format!("{}: {e}", out_dir.display()))?;
        s.entries = postcard::from_bytes(state).map_err(|e| format!("checkpoint, vtk: {e}"))?;
        Ok(s)
    }

    /// Write one frame.
    pub fn write(&mut self, f: &Frame) -> Result<(), String> {
        let name = format!("frame_{:06}.vtu", self.entries.len());
        let path = self.dir.join(&name);
        let n = f.x.len();
        let points: Vec<f64> = (0..n).flat_map(|i| [f.x[i], f.z[i], 0.0]).collect();
        let vel: Vec<f64> = (0..n).flat_map(|i| [f.u[i], f.w[i], 0.0]).collect();
        let piece = UnstructuredGridPiece {
            points: IOBuffer::F64(points),
            cells: Cells {
                cell_verts: VertexNumbers::XML {
                    connectivity: (0..n as u64).collect(),
                    offsets: (1..=n as u64).collect(),
                },
                types: vec![CellType::Vertex; n],
            },
            data: Attributes {
                point: vec![
                    Attribute::DataArray(DataArray {
                        name: "velocity".into(),
                        elem: ElementType::Vectors,
                        data: IOBuffer::F64(vel),
                    }),
                    super::grid_vtk::scalar("rho", &f.rho),
                    super::grid_vtk::scalar("p", &f.p),
                    super::grid_vtk::scalar("mass", &f.mass),
                ]
                .into_iter()
                .chain(
                    [("k", &f.k), ("eps", &f.eps), ("nut", &f.nut)]
                        .into_iter()
                        .filter(|(_, v)| !v.is_empty())
                        .map(|(n, v)| super::grid_vtk::scalar(n, v)),
                )
                .chain([Attribute::DataArray(DataArray {
                    name: "id".into(),
                    elem: ElementType::Scalars {
                        num_comp: 1,
                        lookup_table: None,
                    },
                    data: IOBuffer::U32(f.id.clone()),
                })])
                .collect(),
                cell: vec![],
            },
        };
        let vtk = Vtk {
            version: Version::new_xml(1, 0),
            title: format!("sphflume t = {}", f.time),
            byte_order: ByteOrder::LittleEndian,
            data: DataSet::inline(piece),
            file_path: None,
        };
        let tmp = part_path(&path);
        super::grid_vtk::export_compressed(vtk, &tmp)
            .map_err(|e| format!("{}: {e}", path.display()))?;
        crate::durable::commit_part(&tmp, &path).map_err(|e| format!("{}: {e}", path.display()))?;
        self.entries.push((f.time, format!("vtk/{name}")));
        self.write_pvd()
    }

    fn write_pvd(&self) -> Result<(), String> {
        write_pvd(&self.pvd, &self.entries, &self.scene_comment)
    }
}

/// Write a ParaView collection (`.pvd`) listing `(time, relative file)` entries; `comment`
/// (the resolved scene) goes into an XML comment. Rewritten atomically each time.
pub fn write_pvd(pvd: &Path, entries: &[(f64, String)], comment: &str) -> Result<(), String> {
    let mut s = String::from("<?xml version=\"1.0\"?>\n");
    s += &format!(
        "<!-- sphflume {}\n{}\n-->\n",
        crate::VERSION,
        comment.replace("--", "- -")
    );
    s += "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n  <Collection>\n";
    for (t, file) in entries {
        s += &format!("    <DataSet timestep=\"{t:.9}\" group=\"\" part=\"0\" file=\"{file}\"/>\n");
    }
    s += "  </Collection>\n</VTKFile>\n";
    write_atomic(pvd, s.as_bytes()).map_err(|e| format!("{}: {e}", pvd.display()))
}

impl FrameSink for VtuSeries {
    fn name(&self) -> &'static str {
        "vtk"
    }
    fn checkpoint(&mut self) -> Result<Vec<u8>, String> {
        postcard::to_stdvec(&self.entries).map_err(|e| e.to_string())
    }
    fn frame(&mut self, sim: &Simulation) -> Result<(), String> {
        self.write(&Frame::from_sim(sim))
    }
}
