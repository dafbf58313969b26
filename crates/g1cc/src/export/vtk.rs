//! VTK XML unstructured grids (`.vtu`): the exact patches as `VTK_BEZIER_QUADRILATERAL` cells
//! (type 77, with a `HigherOrderDegrees` cell array since degrees differ), so ParaView shows the
//! true surface; or a tessellation with point data (normals, Gauss, mean, patch id, u, v).
//! Point order of a Bézier cell (VTK's higher-order quadrilateral): the corners (0,0), (d,0),
//! (d,d), (0,d); the edges (i, 0), (d, j), (i, d), (0, j) each with i or j rising from 1 to
//! d − 1; then the interior with i fastest. Conventions: `docs/formats.md`.

use std::fmt::Write as _;
use std::io::Write;
use std::path::Path;

use crate::mesh::io::write_atomically;
use crate::mesh::MeshResult;
use crate::patches::{BezierPatches, Tessellation};

/// Net indices `(i, j)` of a degree-d Bézier quadrilateral in VTK's point order.
pub fn vtk_bezier_order(d: usize) -> Vec<(usize, usize)> {
    let mut order = vec![(0, 0), (d, 0), (d, d), (0, d)];
    order.extend((1..d).map(|i| (i, 0)));
    order.extend((1..d).map(|j| (d, j)));
    order.extend((1..d).map(|i| (i, d)));
    order.extend((1..d).map(|j| (0, j)));
    for j in 1..d {
        for i in 1..d {
            order.push((i, j));
        }
    }
    order
}

fn array(out: &mut String, kind: &str, name: &str, components: usize, values: impl Iterator<Item = String>) {
    let name = if name.is_empty() { String::new() } else { format!(" Name=\"{name}\"") };
    let _ = write!(out, "<DataArray type=\"{kind}\"{name} NumberOfComponents=\"{components}\" format=\"ascii\">\n");
    for (k, value) in values.enumerate() {
        out.push_str(&value);
        out.push(if k % 12 == 11 { '\n' } else { ' ' });
    }
    out.push_str("\n</DataArray>\n");
}

fn grid(points: usize, cells: usize, body: &str) -> String {
    format!(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n\
         <UnstructuredGrid>\n<Piece NumberOfPoints=\"{points}\" NumberOfCells=\"{cells}\">\n{body}</Piece>\n</UnstructuredGrid>\n</VTKFile>\n"
    )
}

fn real(x: f64) -> String {
    format!("{x:?}")
}

/// The patches as Bézier cells.
pub fn bezier_vtu_text(patches: &BezierPatches) -> String {
    let mut points = Vec::new();
    let mut offsets = Vec::new();
    for p in 0..patches.patch_count() {
        let d = patches.degree(p);
        let net = patches.net(p);
        points.extend(vtk_bezier_order(d).into_iter().map(|(i, j)| net[i * (d + 1) + j]));
        offsets.push(points.len());
    }
    let mut body = String::from("<CellData HigherOrderDegrees=\"HigherOrderDegrees\">\n");
    array(&mut body, "Float64", "HigherOrderDegrees", 3, patches.degrees().iter().flat_map(|&d| [d.to_string(), d.to_string(), "0".into()]));
    array(&mut body, "Int32", "patch", 1, (0..patches.patch_count()).map(|p| p.to_string()));
    body.push_str("</CellData>\n<Points>\n");
    array(&mut body, "Float64", "", 3, points.iter().flat_map(|p| p.map(real)));
    body.push_str("</Points>\n<Cells>\n");
    array(&mut body, "Int64", "connectivity", 1, (0..points.len()).map(|k| k.to_string()));
    array(&mut body, "Int64", "offsets", 1, offsets.iter().map(|o| o.to_string()));
    array(&mut body, "UInt8", "types", 1, (0..patches.patch_count()).map(|_| "77".to_string()));
    body.push_str("</Cells>\n");
    grid(points.len(), patches.patch_count(), &body)
}

/// A tessellation as triangles with point data.
pub fn tessellation_vtu_text(t: &Tessellation) -> String {
    let mut body = String::from("<PointData Normals=\"Normals\" Scalars=\"mean\">\n");
    array(&mut body, "Float64", "Normals", 3, t.normals.iter().flat_map(|n| n.map(real)));
    array(&mut body, "Float64", "gauss", 1, t.gauss.iter().map(|&x| real(x)));
    array(&mut body, "Float64", "mean", 1, t.mean.iter().map(|&x| real(x)));
    array(&mut body, "Int32", "patch", 1, t.patch_ids.iter().map(|p| p.to_string()));
    array(&mut body, "Float64", "uv", 2, t.uv.iter().flat_map(|uv| uv.map(real)));
    body.push_str("</PointData>\n<Points>\n");
    array(&mut body, "Float64", "", 3, t.positions.iter().flat_map(|p| p.map(real)));
    body.push_str("</Points>\n<Cells>\n");
    array(&mut body, "Int64", "connectivity", 1, t.triangles.iter().flatten().map(|i| i.to_string()));
    array(&mut body, "Int64", "offsets", 1, (1..=t.triangles.len()).map(|k| (3 * k).to_string()));
    array(&mut body, "UInt8", "types", 1, t.triangles.iter().map(|_| "5".to_string()));
    body.push_str("</Cells>\n");
    grid(t.positions.len(), t.triangles.len(), &body)
}

pub fn write_vtu(text: &str, path: &Path) -> MeshResult<()> {
    write_atomically(path, |out: &mut dyn Write| out.write_all(text.as_bytes()))
}
