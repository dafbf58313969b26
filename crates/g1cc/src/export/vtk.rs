//! VTK XML unstructured grids (`.vtu`): the exact patches as `VTK_BEZIER_QUADRILATERAL` cells
//! (type 77, with a `HigherOrderDegrees` cell array since degrees differ), so ParaView shows the
//! true surface; or a tessellation with point data (normals, Gauss, mean, patch id, u, v).
//! Point order of a Bézier cell (VTK's higher-order quadrilateral): the corners (0,0), (d,0),
//! (d,d), (0,d); the edges (i, 0), (d, j), (i, d), (0, j) each with i or j rising from 1 to
//! d − 1; then the interior with i fastest. Conventions: `docs/formats.md`.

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

/// One `DataArray` of `values`, twelve to a line.
fn array<T: std::fmt::Display>(
    out: &mut dyn std::fmt::Write,
    kind: &str,
    name: &str,
    components: usize,
    values: impl Iterator<Item = T>,
) -> std::fmt::Result {
    let name = if name.is_empty() { String::new() } else { format!(" Name=\"{name}\"") };
    writeln!(out, "<DataArray type=\"{kind}\"{name} NumberOfComponents=\"{components}\" format=\"ascii\">")?;
    for (k, value) in values.enumerate() {
        write!(out, "{value}{}", if k % 12 == 11 { '\n' } else { ' ' })?;
    }
    out.write_str("\n</DataArray>\n")
}

/// A double as Rust's shortest round-trip form (`1.0`, `0.1`, `1e-7`).
struct Real(f64);

impl std::fmt::Display for Real {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{:?}", self.0)
    }
}

/// The grid around `body`, which writes the piece's arrays.
fn grid(
    out: &mut dyn std::fmt::Write,
    points: usize,
    cells: usize,
    body: impl FnOnce(&mut dyn std::fmt::Write) -> std::fmt::Result,
) -> std::fmt::Result {
    write!(
        out,
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n\
         <UnstructuredGrid>\n<Piece NumberOfPoints=\"{points}\" NumberOfCells=\"{cells}\">\n"
    )?;
    body(out)?;
    out.write_str("</Piece>\n</UnstructuredGrid>\n</VTKFile>\n")
}

/// Writes the patches as Bézier cells to `out`, patch by patch.
pub fn write_bezier_vtu_text(patches: &BezierPatches, out: &mut dyn std::fmt::Write) -> std::fmt::Result {
    let count = patches.patch_count();
    let point_count = patches.points().len();
    let cell_points = |p: usize| {
        let d = patches.degree(p);
        let net = patches.net(p);
        vtk_bezier_order(d).into_iter().map(move |(i, j)| net[i * (d + 1) + j])
    };
    grid(out, point_count, count, |out| {
        out.write_str("<CellData HigherOrderDegrees=\"HigherOrderDegrees\">\n")?;
        array(out, "Float64", "HigherOrderDegrees", 3, patches.degrees().iter().flat_map(|&d| [d, d, 0]))?;
        array(out, "Int32", "patch", 1, 0..count)?;
        out.write_str("</CellData>\n<Points>\n")?;
        array(out, "Float64", "", 3, (0..count).flat_map(cell_points).flat_map(|p| p.map(Real)))?;
        out.write_str("</Points>\n<Cells>\n")?;
        array(out, "Int64", "connectivity", 1, 0..point_count)?;
        array(out, "Int64", "offsets", 1, (1..=count).map(|p| patches.offsets()[p]))?;
        array(out, "UInt8", "types", 1, (0..count).map(|_| 77))?;
        out.write_str("</Cells>\n")
    })
}

/// Writes a tessellation as triangles with point data to `out`.
pub fn write_tessellation_vtu_text(t: &Tessellation, out: &mut dyn std::fmt::Write) -> std::fmt::Result {
    grid(out, t.positions.len(), t.triangles.len(), |out| {
        out.write_str("<PointData Normals=\"Normals\" Scalars=\"mean\">\n")?;
        array(out, "Float64", "Normals", 3, t.normals.iter().flat_map(|n| n.map(Real)))?;
        array(out, "Float64", "gauss", 1, t.gauss.iter().map(|&x| Real(x)))?;
        array(out, "Float64", "mean", 1, t.mean.iter().map(|&x| Real(x)))?;
        array(out, "Int32", "patch", 1, t.patch_ids.iter())?;
        array(out, "Float64", "uv", 2, t.uv.iter().flat_map(|uv| uv.map(Real)))?;
        out.write_str("</PointData>\n<Points>\n")?;
        array(out, "Float64", "", 3, t.positions.iter().flat_map(|p| p.map(Real)))?;
        out.write_str("</Points>\n<Cells>\n")?;
        array(out, "Int64", "connectivity", 1, t.triangles.iter().flatten())?;
        array(out, "Int64", "offsets", 1, (1..=t.triangles.len()).map(|k| 3 * k))?;
        array(out, "UInt8", "types", 1, t.triangles.iter().map(|_| 5))?;
        out.write_str("</Cells>\n")
    })
}

/// Writes a `.vtu` atomically, streaming the text `write_text` makes.
pub fn write_vtu(path: &Path, write_text: impl FnOnce(&mut dyn std::fmt::Write) -> std::fmt::Result) -> MeshResult<()> {
    write_atomically(path, |out: &mut dyn Write| super::stream_text(out, write_text))
}
