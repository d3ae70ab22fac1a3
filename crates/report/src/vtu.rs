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

/// Why a `.vtu` or `.pvd` file could not be read: one line, without the file's name (the caller
/// names it).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct VtuError(pub String);

fn vtu_error(message: impl Into<String>) -> VtuError {
    VtuError(message.into())
}

/// One data array read back from a `.vtu` file: its values as `f64`, tuple after tuple.
#[derive(Debug, Clone, PartialEq)]
pub struct ReadArray {
    /// The array's `Name`.
    pub name: String,
    /// Components per tuple (`NumberOfComponents`, 1 when absent).
    pub components: usize,
    /// The values.
    pub values: Vec<f64>,
}

/// What [`read_vtu`] gives of a `.vtu` file: the points (m) and the point-data arrays of its
/// one piece.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ReadGrid {
    /// The points, as written (m).
    pub points: Vec<[f64; 3]>,
    /// The point-data arrays, in file order.
    pub point_data: Vec<ReadArray>,
}

impl ReadGrid {
    /// The point-data array `name`, if any.
    pub fn point_array(&self, name: &str) -> Option<&ReadArray> {
        self.point_data.iter().find(|a| a.name == name)
    }
}

/// A `DataArray` being read: its attributes and its text.
struct PendingArray {
    name: String,
    ty: String,
    components: usize,
    format: String,
    offset: Option<usize>,
    text: Vec<u8>,
    /// `Points` or `PointData` (other arrays are skipped).
    section: &'static str,
}

/// The size in bytes of one value of VTK type `ty` and its decoder, for the types read back.
fn value_type(ty: &str) -> Option<(usize, fn(&[u8]) -> f64)> {
    Some(match ty {
        "Float64" => (8, |b| f64::from_le_bytes(b.try_into().expect("8 bytes"))),
        "Float32" => (4, |b| f64::from(f32::from_le_bytes(b.try_into().expect("4 bytes")))),
        "Int64" => (8, |b| i64::from_le_bytes(b.try_into().expect("8 bytes")) as f64),
        "Int32" => (4, |b| f64::from(i32::from_le_bytes(b.try_into().expect("4 bytes")))),
        "UInt64" => (8, |b| u64::from_le_bytes(b.try_into().expect("8 bytes")) as f64),
        "UInt32" => (4, |b| f64::from(u32::from_le_bytes(b.try_into().expect("4 bytes")))),
        "UInt8" => (1, |b| f64::from(b[0])),
        "Int8" => (1, |b| f64::from(b[0] as i8)),
        _ => return None,
    })
}

/// The values of one base64 block: a header of one unsigned count of bytes (`header` bytes
/// wide), then that many bytes. The header and the data may be encoded together (as
/// [`write_vtu`] writes them) or as two padded base64 strings one after the other.
fn decode_block(text: &[u8], header: usize, ty: &str, name: &str) -> Result<Vec<f64>, VtuError> {
    let clean: Vec<u8> = text.iter().copied().filter(|b| !b.is_ascii_whitespace()).collect();
    let bytes = match BASE64.decode(&clean) {
        Ok(b) => b,
        Err(_) => {
            // Header and data as two base64 strings.
            let head_len = header.div_ceil(3) * 4;
            if clean.len() < head_len {
                return Err(vtu_error(format!("DataArray {name}: not valid base64")));
            }
            let mut head = BASE64.decode(&clean[..head_len]).map_err(|e| vtu_error(format!("DataArray {name}: not valid base64: {e}")))?;
            let body = BASE64.decode(&clean[head_len..]).map_err(|e| vtu_error(format!("DataArray {name}: not valid base64: {e}")))?;
            head.extend_from_slice(&body);
            head
        }
    };
    if bytes.len() < header {
        return Err(vtu_error(format!("DataArray {name}: {} bytes, shorter than its {header}-byte header", bytes.len())));
    }
    let count = if header == 8 { u64::from_le_bytes(bytes[..8].try_into().expect("8 bytes")) } else { u64::from(u32::from_le_bytes(bytes[..4].try_into().expect("4 bytes"))) };
    let data = &bytes[header..];
    if count > data.len() as u64 {
        return Err(vtu_error(format!("DataArray {name}: its header counts {count} bytes, but {} follow", data.len())));
    }
    decode_values(&data[..count as usize], ty, name)
}

/// The little-endian values of type `ty` in `data`.
fn decode_values(data: &[u8], ty: &str, name: &str) -> Result<Vec<f64>, VtuError> {
    let (size, decode) = value_type(ty).ok_or_else(|| vtu_error(format!("DataArray {name}: type {ty:?} is not read (Float64, Float32 or an integer type)")))?;
    if data.len() % size != 0 {
        return Err(vtu_error(format!("DataArray {name}: {} bytes, not a whole number of {ty} values", data.len())));
    }
    Ok(data.chunks_exact(size).map(decode).collect())
}

/// The numbers of an ASCII `DataArray`.
fn ascii_values(text: &[u8], name: &str) -> Result<Vec<f64>, VtuError> {
    let text = std::str::from_utf8(text).map_err(|_| vtu_error(format!("DataArray {name}: not UTF-8 text")))?;
    text.split_ascii_whitespace()
        .map(|w| w.parse::<f64>().map_err(|_| vtu_error(format!("DataArray {name}: {w:?} is not a number"))))
        .collect()
}

/// Reads the points and point-data arrays of the `.vtu` text `text`: a VTK XML
/// `UnstructuredGrid` of one piece, little-endian, uncompressed, its arrays `format="binary"`
/// (as [`write_vtu`] writes them, `header_type` `UInt64` or VTK's default `UInt32`),
/// `format="ascii"` (as meshio writes them with `binary=False`) or `format="appended"` with
/// `AppendedData encoding="base64"`. Every point-data array must hold one tuple per point.
pub fn read_vtu(text: &str) -> Result<ReadGrid, VtuError> {
    use quick_xml::events::BytesStart;
    use quick_xml::Reader;
    fn attr(e: &BytesStart, key: &str) -> Result<Option<String>, VtuError> {
        match e.try_get_attribute(key) {
            Ok(Some(a)) => a.unescape_value().map(|v| Some(v.into_owned())).map_err(|err| vtu_error(format!("attribute {key}: {err}"))),
            Ok(None) => Ok(None),
            Err(err) => Err(vtu_error(format!("attribute {key}: {err}"))),
        }
    }
    let mut reader = Reader::from_str(text);
    let mut header = 4usize;
    let mut seen_file = false;
    let mut pieces = 0usize;
    let mut n_points: Option<usize> = None;
    let mut section: Option<&'static str> = None;
    let mut pending: Option<PendingArray> = None;
    let mut arrays: Vec<PendingArray> = Vec::new();
    let mut appended: Option<(String, Vec<u8>)> = None;
    let mut in_appended = false;
    loop {
        let event = reader.read_event().map_err(|e| vtu_error(format!("not XML at byte {}: {e}", reader.buffer_position())))?;
        let empty = matches!(event, Event::Empty(_));
        match event {
            Event::Start(e) | Event::Empty(e) => {
                let name = String::from_utf8_lossy(e.name().as_ref()).into_owned();
                match name.as_str() {
                    "VTKFile" => {
                        seen_file = true;
                        if let Some(t) = attr(&e, "type")? {
                            if t != "UnstructuredGrid" {
                                return Err(vtu_error(format!("VTKFile type = {t:?}: expected \"UnstructuredGrid\"")));
                            }
                        }
                        if let Some(b) = attr(&e, "byte_order")? {
                            if b != "LittleEndian" {
                                return Err(vtu_error(format!("byte_order = {b:?}: only LittleEndian is read")));
                            }
                        }
                        if let Some(c) = attr(&e, "compressor")? {
                            return Err(vtu_error(format!("compressor = {c:?}: compressed arrays are not read (write the file uncompressed)")));
                        }
                        header = match attr(&e, "header_type")?.as_deref() {
                            None | Some("UInt32") => 4,
                            Some("UInt64") => 8,
                            Some(h) => return Err(vtu_error(format!("header_type = {h:?}: expected UInt32 or UInt64"))),
                        };
                    }
                    "Piece" => {
                        pieces += 1;
                        if pieces > 1 {
                            return Err(vtu_error("more than one Piece: one grid per file is read"));
                        }
                        let n = attr(&e, "NumberOfPoints")?.ok_or_else(|| vtu_error("Piece: no NumberOfPoints"))?;
                        n_points = Some(n.trim().parse().map_err(|_| vtu_error(format!("Piece NumberOfPoints = {n:?}: not a count")))?);
                    }
                    "Points" => section = Some("Points"),
                    "PointData" => section = Some("PointData"),
                    "CellData" | "FieldData" | "Cells" => section = None,
                    "DataArray" => {
                        let Some(sec) = section else { continue };
                        let array_name = attr(&e, "Name")?.unwrap_or_else(|| sec.to_owned());
                        let components = match attr(&e, "NumberOfComponents")? {
                            None => 1,
                            Some(c) => c.trim().parse::<usize>().ok().filter(|&c| c >= 1).ok_or_else(|| vtu_error(format!("DataArray {array_name}: NumberOfComponents = {c:?}: not a positive count")))?,
                        };
                        let array = PendingArray {
                            ty: attr(&e, "type")?.ok_or_else(|| vtu_error(format!("DataArray {array_name}: no type")))?,
                            format: attr(&e, "format")?.unwrap_or_else(|| "ascii".into()),
                            offset: attr(&e, "offset")?.map(|o| o.trim().parse().map_err(|_| vtu_error(format!("DataArray {array_name}: offset = {o:?}: not a count")))).transpose()?,
                            name: array_name,
                            components,
                            text: Vec::new(),
                            section: sec,
                        };
                        if empty {
                            arrays.push(array);
                        } else {
                            pending = Some(array);
                        }
                    }
                    "AppendedData" => {
                        let encoding = attr(&e, "encoding")?.unwrap_or_else(|| "raw".into());
                        appended = Some((encoding, Vec::new()));
                        in_appended = true;
                    }
                    _ => {}
                }
            }
            Event::Text(t) => {
                if let Some(p) = pending.as_mut() {
                    p.text.extend_from_slice(&t);
                } else if in_appended {
                    if let Some((_, data)) = appended.as_mut() {
                        data.extend_from_slice(&t);
                    }
                }
            }
            Event::CData(t) => {
                if let Some(p) = pending.as_mut() {
                    p.text.extend_from_slice(&t);
                }
            }
            Event::End(e) => match e.name().as_ref() {
                b"DataArray" => {
                    if let Some(p) = pending.take() {
                        arrays.push(p);
                    }
                }
                b"Points" | b"PointData" => section = None,
                b"AppendedData" => in_appended = false,
                _ => {}
            },
            Event::Eof => break,
            _ => {}
        }
    }
    if !seen_file {
        return Err(vtu_error("no VTKFile element: not a VTK XML file"));
    }
    let n = n_points.ok_or_else(|| vtu_error("no Piece: not an unstructured grid with points"))?;
    let mut grid = ReadGrid::default();
    for a in arrays {
        let values = match a.format.as_str() {
            "ascii" => ascii_values(&a.text, &a.name)?,
            "binary" => decode_block(&a.text, header, &a.ty, &a.name)?,
            "appended" => {
                let Some((encoding, data)) = &appended else { return Err(vtu_error(format!("DataArray {}: format appended, but the file has no AppendedData", a.name))) };
                if encoding != "base64" {
                    return Err(vtu_error(format!("AppendedData encoding = {encoding:?}: only base64 is read (raw bytes are not valid XML text)")));
                }
                let data: Vec<u8> = data.iter().copied().filter(|b| !b.is_ascii_whitespace()).collect();
                let Some(start) = data.iter().position(|&b| b == b'_') else { return Err(vtu_error("AppendedData: no leading '_'")) };
                let offset = a.offset.ok_or_else(|| vtu_error(format!("DataArray {}: format appended without an offset", a.name)))?;
                let from = start + 1 + offset;
                if from > data.len() {
                    return Err(vtu_error(format!("DataArray {}: offset {offset} past the end of AppendedData", a.name)));
                }
                // The block's length is known once its header is decoded.
                let head_len = header.div_ceil(3) * 4;
                let head = BASE64.decode(&data[from..(from + head_len).min(data.len())]).map_err(|e| vtu_error(format!("DataArray {}: not valid base64: {e}", a.name)))?;
                if head.len() < header {
                    return Err(vtu_error(format!("DataArray {}: truncated header", a.name)));
                }
                let count = if header == 8 { u64::from_le_bytes(head[..8].try_into().expect("8 bytes")) } else { u64::from(u32::from_le_bytes(head[..4].try_into().expect("4 bytes"))) };
                // Header and data encoded together, or apart.
                let together = ((header as u64 + count).div_ceil(3) * 4) as usize;
                let block = if from + together <= data.len() { BASE64.decode(&data[from..from + together]).ok() } else { None };
                match block {
                    Some(b) if b.len() as u64 >= header as u64 + count => decode_values(&b[header..header + count as usize], &a.ty, &a.name)?,
                    _ => {
                        let apart = (count.div_ceil(3) * 4) as usize;
                        let body = data.get(from + head_len..from + head_len + apart).ok_or_else(|| vtu_error(format!("DataArray {}: truncated data", a.name)))?;
                        let b = BASE64.decode(body).map_err(|e| vtu_error(format!("DataArray {}: not valid base64: {e}", a.name)))?;
                        decode_values(b.get(..count as usize).ok_or_else(|| vtu_error(format!("DataArray {}: truncated data", a.name)))?, &a.ty, &a.name)?
                    }
                }
            }
            f => return Err(vtu_error(format!("DataArray {}: format = {f:?}: expected ascii, binary or appended", a.name))),
        };
        if values.len() != n * a.components {
            return Err(vtu_error(format!("DataArray {}: {} values, but {n} points of {} components need {}", a.name, values.len(), a.components, n * a.components)));
        }
        if a.section == "Points" {
            if a.components != 3 {
                return Err(vtu_error(format!("Points: {} components, expected 3", a.components)));
            }
            grid.points = values.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect();
        } else {
            grid.point_data.push(ReadArray { name: a.name, components: a.components, values });
        }
    }
    if grid.points.len() != n {
        return Err(vtu_error(format!("Points: missing, but the Piece has {n} points")));
    }
    Ok(grid)
}

/// The datasets of the `.pvd` text `text`: `(timestep, file)` of every `DataSet` of its
/// `Collection`, in file order.
pub fn read_pvd(text: &str) -> Result<Vec<(f64, String)>, VtuError> {
    let mut reader = quick_xml::Reader::from_str(text);
    let mut out = Vec::new();
    let mut seen = false;
    loop {
        match reader.read_event().map_err(|e| vtu_error(format!("not XML at byte {}: {e}", reader.buffer_position())))? {
            Event::Start(e) | Event::Empty(e) => match e.name().as_ref() {
                b"VTKFile" => {
                    seen = true;
                    let ty = e.try_get_attribute("type").ok().flatten().and_then(|a| a.unescape_value().ok().map(|v| v.into_owned()));
                    if ty.as_deref() != Some("Collection") {
                        return Err(vtu_error(format!("VTKFile type = {:?}: expected \"Collection\"", ty.unwrap_or_default())));
                    }
                }
                b"DataSet" => {
                    let get = |k: &str| e.try_get_attribute(k).ok().flatten().and_then(|a| a.unescape_value().ok().map(|v| v.into_owned()));
                    let file = get("file").ok_or_else(|| vtu_error("DataSet without a file attribute"))?;
                    let t = get("timestep").unwrap_or_else(|| "0".into());
                    let t: f64 = t.trim().parse().map_err(|_| vtu_error(format!("DataSet {file}: timestep = {t:?}: not a number")))?;
                    out.push((t, file));
                }
                _ => {}
            },
            Event::Eof => break,
            _ => {}
        }
    }
    if !seen {
        return Err(vtu_error("no VTKFile element: not a ParaView collection"));
    }
    Ok(out)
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
