//! Meshes and fields as VTK XML unstructured grids (`.vtu`) and ParaView collections (`.pvd`),
//! written through `quick-xml`, for ParaView, VTK and meshio.
//!
//! The format is VTK's XML file format, "UnstructuredGrid" (VTK User's Guide, 11th ed.,
//! ch. 19, "VTK File Formats"; <https://docs.vtk.org/en/latest/design_documents/VTKFileFormats.html>):
//! `version="1.0"`, `byte_order="LittleEndian"`, `header_type="UInt64"`. Every data array is
//! `format="binary"`: the base64 encoding (RFC 4648, standard alphabet, padded) of one stream,
//! an 8-byte little-endian unsigned byte count followed by that many bytes of little-endian
//! values, uncompressed.
//!
//! What skelbench writes (documented field by field in `reports/README.md`, "Mesh and field
//! files"):
//! - points: `Float64`, 3 components, in m;
//! - cells: tetrahedra (VTK type 10) first, then triangles (VTK type 5), `Int64` connectivity
//!   and offsets;
//! - cell data `surface_id` (`Int32`): per triangle the index of its CAD surface group in the
//!   field-data table `surface_names`, -1 for a tetrahedron;
//! - field data: numbers as `Float64` (`depth_m`, `force_n`, ...) or `Int64` (`step`), texts
//!   (`scene`, `load`, `method`, `units`, `surface_names`) as `UInt8` arrays of their UTF-8
//!   bytes, the surface names joined by `\n` (meshio and the VTK XML readers both read numeric
//!   arrays; meshio does not read VTK's `String` arrays).

use std::io::Write as _;

use base64::engine::general_purpose::STANDARD as BASE64;
use base64::Engine as _;
use nalgebra::{Point3, Vector3};
use quick_xml::events::{BytesDecl, BytesEnd, BytesStart, BytesText, Event};
use quick_xml::Writer;

/// VTK's cell type of a linear triangle.
pub const VTK_TRIANGLE: u8 = 5;
/// VTK's cell type of a linear tetrahedron.
pub const VTK_TETRA: u8 = 10;

/// One field-data array.
#[derive(Debug, Clone, PartialEq)]
pub enum FieldValue {
    /// A text, written as the `UInt8` array of its UTF-8 bytes.
    Text(String),
    /// Real numbers (`Float64`), one tuple of `components` values each.
    Reals {
        /// The values, tuple after tuple.
        values: Vec<f64>,
        /// Components per tuple.
        components: usize,
    },
    /// Integers (`Int64`), one component each.
    Integers(Vec<i64>),
}

/// An unstructured grid of tetrahedra and triangles with point, cell and field data.
#[derive(Debug, Clone, Default)]
pub struct Grid<'a> {
    /// Point positions (m).
    pub points: &'a [Point3<f64>],
    /// Tetrahedra (cells first).
    pub tetrahedra: &'a [[usize; 4]],
    /// Triangles (cells after the tetrahedra).
    pub triangles: &'a [[usize; 3]],
    /// Point vectors (name, one per point).
    pub point_vectors: Vec<(&'a str, &'a [Vector3<f64>])>,
    /// Point scalars (name, one per point).
    pub point_scalars: Vec<(&'a str, &'a [f64])>,
    /// Integer cell data (name, one per cell: tetrahedra, then triangles).
    pub cell_integers: Vec<(&'a str, Vec<i32>)>,
    /// Field data of the whole grid (name, value).
    pub field: Vec<(String, FieldValue)>,
}

/// The XML writer of one file (writing into memory cannot fail).
struct Xml(Writer<Vec<u8>>);

impl Xml {
    fn new() -> Xml {
        let mut w = Writer::new_with_indent(Vec::new(), b' ', 1);
        w.write_event(Event::Decl(BytesDecl::new("1.0", None, None))).expect("writing to memory");
        Xml(w)
    }
    fn start(&mut self, name: &str, attributes: &[(&str, &str)]) {
        let mut e = BytesStart::new(name);
        e.extend_attributes(attributes.iter().copied());
        self.0.write_event(Event::Start(e)).expect("writing to memory");
    }
    fn empty(&mut self, name: &str, attributes: &[(&str, &str)]) {
        let mut e = BytesStart::new(name);
        e.extend_attributes(attributes.iter().copied());
        self.0.write_event(Event::Empty(e)).expect("writing to memory");
    }
    fn end(&mut self, name: &str) {
        self.0.write_event(Event::End(BytesEnd::new(name))).expect("writing to memory");
    }
    /// A binary `DataArray` of the little-endian bytes `bytes` of values of VTK type `ty`.
    fn array(&mut self, ty: &str, name: Option<&str>, components: usize, tuples: Option<usize>, bytes: &[u8]) {
        let mut stream = Vec::with_capacity(8 + bytes.len());
        stream.extend_from_slice(&(bytes.len() as u64).to_le_bytes());
        stream.extend_from_slice(bytes);
        let components = components.to_string();
        let tuples = tuples.map(|t| t.to_string());
        let mut attributes = vec![("type", ty)];
        if let Some(name) = name {
            attributes.push(("Name", name));
        }
        // A scalar point or cell array leaves NumberOfComponents at VTK's default of 1, as VTK
        // and meshio write it (meshio reads an explicit 1 as an n x 1 array); field data, which
        // also gives NumberOfTuples, states both.
        if components != "1" || tuples.is_some() {
            attributes.push(("NumberOfComponents", components.as_str()));
        }
        if let Some(t) = &tuples {
            attributes.push(("NumberOfTuples", t.as_str()));
        }
        attributes.push(("format", "binary"));
        self.start("DataArray", &attributes);
        self.0.write_event(Event::Text(BytesText::new(&BASE64.encode(&stream)))).expect("writing to memory");
        self.end("DataArray");
    }
    fn finish(self) -> Vec<u8> {
        let mut out = self.0.into_inner();
        out.push(b'\n');
        out
    }
}

fn f64_bytes(xs: impl Iterator<Item = f64>) -> Vec<u8> {
    xs.flat_map(f64::to_le_bytes).collect()
}

fn i64_bytes(xs: impl Iterator<Item = i64>) -> Vec<u8> {
    xs.flat_map(i64::to_le_bytes).collect()
}

fn vector_bytes(v: &[Vector3<f64>]) -> Vec<u8> {
    f64_bytes(v.iter().flat_map(|x| [x.x, x.y, x.z]))
}

const VTK_FILE: [(&str, &str); 4] =
    [("type", "UnstructuredGrid"), ("version", "1.0"), ("byte_order", "LittleEndian"), ("header_type", "UInt64")];

/// The `.vtu` bytes of `grid`.
///
/// Panics if a point, cell or field array does not have one entry per point or cell: the
/// callers build them from one mesh.
pub fn write_vtu(grid: &Grid) -> Vec<u8> {
    let n_cells = grid.tetrahedra.len() + grid.triangles.len();
    for (name, v) in &grid.point_vectors {
        assert_eq!(v.len(), grid.points.len(), "point vectors {name}: one per point");
    }
    for (name, v) in &grid.point_scalars {
        assert_eq!(v.len(), grid.points.len(), "point scalars {name}: one per point");
    }
    for (name, v) in &grid.cell_integers {
        assert_eq!(v.len(), n_cells, "cell data {name}: one per cell");
    }
    let mut x = Xml::new();
    x.start("VTKFile", &VTK_FILE);
    x.start("UnstructuredGrid", &[]);
    if !grid.field.is_empty() {
        x.start("FieldData", &[]);
        for (name, value) in &grid.field {
            match value {
                FieldValue::Text(t) => x.array("UInt8", Some(name), 1, Some(t.len()), t.as_bytes()),
                FieldValue::Reals { values, components } => {
                    let c = (*components).max(1);
                    x.array("Float64", Some(name), c, Some(values.len() / c), &f64_bytes(values.iter().copied()))
                }
                FieldValue::Integers(v) => x.array("Int64", Some(name), 1, Some(v.len()), &i64_bytes(v.iter().copied())),
            }
        }
        x.end("FieldData");
    }
    let (np, nc) = (grid.points.len().to_string(), n_cells.to_string());
    x.start("Piece", &[("NumberOfPoints", np.as_str()), ("NumberOfCells", nc.as_str())]);
    let mut pd = Vec::new();
    if let Some((name, _)) = grid.point_vectors.first() {
        pd.push(("Vectors", *name));
    }
    if let Some((name, _)) = grid.point_scalars.first() {
        pd.push(("Scalars", *name));
    }
    x.start("PointData", &pd);
    for (name, v) in &grid.point_vectors {
        x.array("Float64", Some(name), 3, None, &vector_bytes(v));
    }
    for (name, v) in &grid.point_scalars {
        x.array("Float64", Some(name), 1, None, &f64_bytes(v.iter().copied()));
    }
    x.end("PointData");
    if grid.cell_integers.is_empty() {
        x.empty("CellData", &[]);
    } else {
        x.start("CellData", &[("Scalars", grid.cell_integers[0].0)]);
        for (name, v) in &grid.cell_integers {
            x.array("Int32", Some(name), 1, None, &v.iter().flat_map(|i| i.to_le_bytes()).collect::<Vec<u8>>());
        }
        x.end("CellData");
    }
    x.start("Points", &[]);
    x.array("Float64", Some("Points"), 3, None, &f64_bytes(grid.points.iter().flat_map(|p| [p.x, p.y, p.z])));
    x.end("Points");
    x.start("Cells", &[]);
    let connectivity = grid.tetrahedra.iter().flat_map(|t| t.iter()).chain(grid.triangles.iter().flat_map(|t| t.iter())).map(|&i| i as i64);
    x.array("Int64", Some("connectivity"), 1, None, &i64_bytes(connectivity));
    let sizes = grid.tetrahedra.iter().map(|_| 4).chain(grid.triangles.iter().map(|_| 3));
    let offsets = sizes.scan(0i64, |end, n| {
        *end += n;
        Some(*end)
    });
    x.array("Int64", Some("offsets"), 1, None, &i64_bytes(offsets));
    let types: Vec<u8> = grid.tetrahedra.iter().map(|_| VTK_TETRA).chain(grid.triangles.iter().map(|_| VTK_TRIANGLE)).collect();
    x.array("UInt8", Some("types"), 1, None, &types);
    x.end("Cells");
    x.end("Piece");
    x.end("UnstructuredGrid");
    x.end("VTKFile");
    x.finish()
}

/// The `.pvd` bytes of a ParaView collection of `datasets`: `(timestep, file name relative to
/// the `.pvd`)`, in order.
pub fn write_pvd(datasets: &[(f64, &str)]) -> Vec<u8> {
    let mut x = Xml::new();
    x.start("VTKFile", &[("type", "Collection"), ("version", "1.0"), ("byte_order", "LittleEndian")]);
    x.start("Collection", &[]);
    for (t, file) in datasets {
        let t = format!("{t:e}");
        x.empty("DataSet", &[("timestep", t.as_str()), ("group", ""), ("part", "0"), ("file", file)]);
    }
    x.end("Collection");
    x.end("VTKFile");
    let mut out = x.finish();
    out.flush().expect("writing to memory");
    out
}

/// The field-data entry `surface_names`: the names of `surfaces`, joined by `\n`, so that line
/// `k` names the triangles of `surface_id` `k`.
pub fn surface_names(surfaces: &[String]) -> (String, FieldValue) {
    ("surface_names".into(), FieldValue::Text(surfaces.join("\n")))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The decoded stream of the first `DataArray` named `name`: the header's byte count and
    /// the bytes after it.
    fn decoded(xml: &str, name: &str) -> (u64, Vec<u8>) {
        let at = xml.find(&format!("Name=\"{name}\"")).unwrap_or_else(|| panic!("no array {name} in {xml}"));
        let start = at + xml[at..].find('>').unwrap() + 1;
        let end = start + xml[start..].find('<').unwrap();
        let bytes = BASE64.decode(xml[start..end].trim()).unwrap();
        (u64::from_le_bytes(bytes[..8].try_into().unwrap()), bytes[8..].to_vec())
    }

    #[test]
    fn one_triangle_and_one_tetrahedron_round_trip_through_the_binary_arrays() {
        let p = [Point3::new(0.0, 0.0, 0.0), Point3::new(1.0, 0.0, 0.0), Point3::new(0.0, 1.0, 0.0), Point3::new(0.0, 0.0, 1.0)];
        let u = [Vector3::new(0.1, -0.2, 1.0 / 3.0); 4];
        let grid = Grid {
            points: &p,
            tetrahedra: &[[0, 1, 2, 3]],
            triangles: &[[0, 2, 1]],
            point_vectors: vec![("displacement", &u)],
            cell_integers: vec![("surface_id", vec![-1, 0])],
            field: vec![("scene".into(), FieldValue::Text("box".into())), ("depth_m".into(), FieldValue::Reals { values: vec![2.5e-4], components: 1 })],
            ..Grid::default()
        };
        let xml = String::from_utf8(write_vtu(&grid)).unwrap();
        assert!(xml.contains("header_type=\"UInt64\""), "{xml}");
        assert!(xml.contains("NumberOfPoints=\"4\" NumberOfCells=\"2\""), "{xml}");
        let (n, b) = decoded(&xml, "displacement");
        assert_eq!((n, b.len()), (96, 96));
        let back: Vec<f64> = b.chunks(8).map(|c| f64::from_le_bytes(c.try_into().unwrap())).collect();
        assert_eq!(&back[..3], &[0.1, -0.2, 1.0 / 3.0]);
        let (_, c) = decoded(&xml, "connectivity");
        let conn: Vec<i64> = c.chunks(8).map(|c| i64::from_le_bytes(c.try_into().unwrap())).collect();
        assert_eq!(conn, [0, 1, 2, 3, 0, 2, 1]);
        let (_, o) = decoded(&xml, "offsets");
        assert_eq!(o.chunks(8).map(|c| i64::from_le_bytes(c.try_into().unwrap())).collect::<Vec<_>>(), [4, 7]);
        assert_eq!(decoded(&xml, "types").1, [VTK_TETRA, VTK_TRIANGLE]);
        let (_, s) = decoded(&xml, "surface_id");
        assert_eq!(s.chunks(4).map(|c| i32::from_le_bytes(c.try_into().unwrap())).collect::<Vec<_>>(), [-1, 0]);
        assert_eq!(decoded(&xml, "scene").1, b"box");
        assert!(xml.contains("Name=\"scene\" NumberOfComponents=\"1\" NumberOfTuples=\"3\""), "{xml}");
    }

    #[test]
    fn a_collection_lists_its_files_in_order() {
        let xml = String::from_utf8(write_pvd(&[(0.0, "a-step0.vtu"), (1.0, "a-step1.vtu")])).unwrap();
        let first = xml.find("file=\"a-step0.vtu\"").unwrap();
        let second = xml.find("file=\"a-step1.vtu\"").unwrap();
        assert!(first < second && xml.contains("timestep=\"1e0\"") && xml.contains("type=\"Collection\""), "{xml}");
    }
}
