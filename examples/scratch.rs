fn main() {
    let v = vtkio::Vtk::import("/tmp/bad/v2.vtu").unwrap();
    if let vtkio::model::DataSet::UnstructuredGrid { pieces, .. } = v.data {
        for p in pieces {
            if let vtkio::model::Piece::Inline(p) = p {
                for a in &p.data.point {
                    match a {
                        vtkio::model::Attribute::DataArray(d) => {
                            println!("DA {} {:?} {}", d.name, d.elem, d.data.len())
                        }
                        vtkio::model::Attribute::Field { name, data_array } => {
                            println!("F {} {}", name, data_array.len())
                        }
                    }
                }
            }
        }
    }
}
