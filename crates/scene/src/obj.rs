//! A reader of Wavefront OBJ surface meshes, for users' own render meshes.
//!
//! Reads `v x y z [w]` and `f` lines (`i`, `i/t`, `i//n`, `i/t/n`, negative indices counting
//! back from the last vertex); polygons are split into a fan of triangles from their first
//! corner. Other statements (`vn`, `vt`, `g`, `o`, `s`, `usemtl`, `mtllib`, ...) are ignored.
//! Units are whatever the file uses; skelbench expects metres.

use std::path::{Path, PathBuf};

use nalgebra::Point3;

use crate::surface;

/// A triangle surface mesh without CAD labels.
#[derive(Debug, Clone, PartialEq)]
pub struct SurfaceMesh {
    /// Vertex positions (m).
    pub vertices: Vec<Point3<f64>>,
    /// Zero-based vertex indices, in file order (polygons fanned).
    pub triangles: Vec<[usize; 3]>,
}

/// Why an OBJ file was refused; lines are 1-based.
#[derive(Debug, thiserror::Error)]
pub enum ObjError {
    /// The file could not be read.
    #[error("{}: cannot read the OBJ file: {message}", file.display())]
    Io {
        /// The OBJ file.
        file: PathBuf,
        /// What the operating system said.
        message: String,
    },
    /// A malformed or invalid statement.
    #[error("{}: line {line}: {message}", file.display())]
    Line {
        /// The OBJ file.
        file: PathBuf,
        /// 1-based line.
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// A mesh without any triangle.
    #[error("{}: no faces", file.display())]
    Empty {
        /// The OBJ file.
        file: PathBuf,
    },
}

impl SurfaceMesh {
    /// Reads and checks the OBJ file at `path` (a regular file of at most
    /// [`crate::files::MAX_OBJ_BYTES`]).
    pub fn read_obj(path: impl AsRef<Path>) -> Result<SurfaceMesh, ObjError> {
        let path = path.as_ref();
        let text = crate::files::read_bounded_string(path, crate::files::MAX_OBJ_BYTES)
            .map_err(|e| ObjError::Io { file: path.to_owned(), message: e.reason() })?;
        SurfaceMesh::parse_obj(&text, path)
    }

    /// Parses and checks OBJ text as if read from `path`.
    ///
    /// # Example
    /// ```
    /// use skelbench_scene::SurfaceMesh;
    /// let quad = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n";
    /// let mesh = SurfaceMesh::parse_obj(quad, "quad.obj").unwrap();
    /// assert_eq!(mesh.triangles, vec![[0, 1, 2], [0, 2, 3]]);
    /// ```
    pub fn parse_obj(text: &str, path: impl AsRef<Path>) -> Result<SurfaceMesh, ObjError> {
        let file = path.as_ref();
        let err = |line: usize, message: String| ObjError::Line { file: file.to_owned(), line, message };
        let mut vertices = Vec::new();
        let mut triangles = Vec::new();
        let mut triangle_line = Vec::new();
        for (n, raw) in text.lines().enumerate() {
            let line = n + 1;
            let content = raw.split('#').next().unwrap_or("");
            let mut words = content.split_whitespace();
            match words.next() {
                Some("v") => {
                    let coords: Vec<&str> = words.collect();
                    if !(3..=4).contains(&coords.len()) {
                        return Err(err(line, format!("a vertex needs 3 coordinates, found {}", coords.len())));
                    }
                    let mut p = [0.0; 3];
                    for k in 0..3 {
                        p[k] = coords[k]
                            .parse::<f64>()
                            .map_err(|_| err(line, format!("vertex coordinate {:?} is not a number", coords[k])))?;
                        if !p[k].is_finite() {
                            return Err(err(line, format!("vertex coordinate {:?} is not finite", coords[k])));
                        }
                    }
                    vertices.push(Point3::new(p[0], p[1], p[2]));
                }
                Some("f") => {
                    let mut corners = Vec::new();
                    for word in words {
                        let index = word.split('/').next().unwrap_or("");
                        let i: i64 = index
                            .parse()
                            .map_err(|_| err(line, format!("face corner {word:?} has no vertex index")))?;
                        let count = vertices.len() as i64;
                        let zero_based = if i > 0 { i - 1 } else if i < 0 { count + i } else { -1 };
                        if zero_based < 0 || zero_based >= count {
                            return Err(err(
                                line,
                                format!("face index {i} is out of range ({count} vertices so far)"),
                            ));
                        }
                        corners.push(zero_based as usize);
                    }
                    if corners.len() < 3 {
                        return Err(err(line, format!("a face needs 3 or more corners, found {}", corners.len())));
                    }
                    for k in 1..corners.len() - 1 {
                        triangles.push([corners[0], corners[k], corners[k + 1]]);
                        triangle_line.push(line);
                    }
                }
                _ => {}
            }
        }
        if triangles.is_empty() {
            return Err(ObjError::Empty { file: file.to_owned() });
        }
        if let Err(defect) = surface::check(&vertices, &triangles) {
            let (_, message) = defect.describe(vertices.len());
            let line = match defect {
                surface::Defect::IndexOutOfRange { triangle, .. }
                | surface::Defect::Degenerate { triangle }
                | surface::Defect::OpenEdge { triangle, .. }
                | surface::Defect::NonManifoldEdge { triangle, .. }
                | surface::Defect::Inverted { triangle, .. } => triangle_line[triangle],
                surface::Defect::NotFinite { .. } | surface::Defect::InsideOut { .. } => 0,
            };
            return Err(err(line, message));
        }
        Ok(SurfaceMesh { vertices, triangles })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_slashes_negative_indices_and_ignores_normals() {
        let text = "# tetra\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nvn 0 0 1\nf 1/1/1 3//1 2\nf -4 -3 -1\n";
        let m = SurfaceMesh::parse_obj(text, "t.obj").unwrap();
        assert_eq!(m.vertices.len(), 4);
        assert_eq!(m.triangles, vec![[0, 2, 1], [0, 1, 3]]);
    }

    #[test]
    fn refuses_out_of_range_and_degenerate_faces_with_their_line() {
        let e = SurfaceMesh::parse_obj("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n", "t.obj").unwrap_err();
        assert_eq!(e.to_string(), "t.obj: line 4: face index 4 is out of range (3 vertices so far)");
        let e = SurfaceMesh::parse_obj("v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n", "t.obj").unwrap_err();
        assert!(e.to_string().starts_with("t.obj: line 4: degenerate"), "{e}");
    }
}
