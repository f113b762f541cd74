//! VTK files of the analysis stage: grids as image data (`.vti`), free-surface lines as
//! poly data (`.vtp`), each series with a `.pvd`. x maps to VTK x, z to VTK y (as for the
//! particle `.vtu`), so ParaView's 2-D view shows the flume upright. Dry nodes are NaN.
use crate::durable::part_path;
use crate::grid::Grid;
use crate::real::{Real, Vec2};
use std::path::Path;
use vtkio::model::{
    Attribute, Attributes, ByteOrder, DataArray, DataSet, ElementType, Extent, IOBuffer,
    ImageDataPiece, Piece, PolyDataPiece, Version, VertexNumbers, Vtk,
};

/// A one-component point-data array.
pub fn scalar(name: &str, v: &[Real]) -> Attribute {
    Attribute::DataArray(DataArray {
        name: name.into(),
        elem: ElementType::Scalars {
            num_comp: 1,
            lookup_table: None,
        },
        data: IOBuffer::F64(v.to_vec()),
    })
}

fn export(vtk: Vtk, path: &Path) -> Result<(), String> {
    let tmp = part_path(path);
    export_compressed(vtk, &tmp).map_err(|e| format!("{}: {e}", path.display()))?;
    crate::durable::commit_part(&tmp, path).map_err(|e| format!("{}: {e}", path.display()))
}

/// zlib level of the XML VTK files: the grids' NaN-filled dry nodes and smooth fields
/// compress to a fraction of the base64 text, and ParaView reads vtkZLibDataCompressor
/// natively. Level 1 is nearly as small as 6 at a fraction of the time (BENCHMARKS.md).
pub const VTK_ZLIB_LEVEL: u32 = 1;

/// Write `vtk` as zlib-compressed XML to `path` (whatever its extension).
pub fn export_compressed(vtk: Vtk, path: &Path) -> Result<(), String> {
    // Encoded in memory and written here: vtkio reports a failed write (a full disk) as a
    // formatting error, std names the cause.
    let xml = vtk
        .try_into_xml_format(vtkio::xml::Compressor::ZLib, VTK_ZLIB_LEVEL)
        .map_err(|e| e.to_string())?
        .to_string();
    std::fs::write(path, xml).map_err(|e| e.to_string())
}

/// Write `fields` (name, values on the grid's nodes) and the velocity vector (from the
/// fields named `u` and `w`, when both exist) as a `.vti`.
pub fn write_vti(
    path: &Path,
    grid: &Grid,
    fields: &[(&str, &[Real])],
    title: &str,
) -> Result<(), String> {
    let mut point: Vec<Attribute> = fields.iter().map(|(n, v)| scalar(n, v)).collect();
    let get = |n: &str| fields.iter().find(|(m, _)| *m == n).map(|(_, v)| *v);
    if let (Some(u), Some(w)) = (get("u"), get("w")) {
        point.push(Attribute::DataArray(DataArray {
            name: "velocity".into(),
            elem: ElementType::Vectors,
            data: IOBuffer::F64(u.iter().zip(w).flat_map(|(a, b)| [*a, *b, 0.0]).collect()),
        }));
    }
    let extent = Extent::Ranges([0..=(grid.nx as i32 - 1), 0..=(grid.nz as i32 - 1), 0..=0]);
    let vtk = Vtk {
        version: Version::new_xml(1, 0),
        title: title.into(),
        byte_order: ByteOrder::LittleEndian,
        data: DataSet::ImageData {
            extent: extent.clone(),
            origin: [grid.origin[0] as f32, grid.origin[1] as f32, 0.0],
            spacing: [grid.spacing[0] as f32, grid.spacing[1] as f32, 1.0],
            meta: None,
            pieces: vec![Piece::Inline(Box::new(ImageDataPiece {
                extent,
                data: Attributes {
                    point,
                    cell: vec![],
                },
            }))],
        },
        file_path: None,
    };
    export(vtk, path)
}

/// Write a polyline with point fields as a `.vtp`.
pub fn write_vtp_line(
    path: &Path,
    points: &[Vec2],
    fields: &[(&str, &[Real])],
    title: &str,
) -> Result<(), String> {
    let n = points.len() as u64;
    let vtk = Vtk {
        version: Version::new_xml(1, 0),
        title: title.into(),
        byte_order: ByteOrder::LittleEndian,
        data: DataSet::inline(PolyDataPiece {
            points: IOBuffer::F64(points.iter().flat_map(|p| [p[0], p[1], 0.0]).collect()),
            verts: None,
            lines: (n >= 2).then(|| VertexNumbers::XML {
                connectivity: (0..n).collect(),
                offsets: vec![n],
            }),
            polys: None,
            strips: None,
            data: Attributes {
                point: fields.iter().map(|(nm, v)| scalar(nm, v)).collect(),
                cell: vec![],
            },
        }),
        file_path: None,
    };
    export(vtk, path)
}
