//! `Topology`: the connectivity of a triangle mesh that curvature, segmentation and anchor
//! detection need: edges with their triangles, vertex neighbours, face normals and areas.

use std::collections::HashMap;

use nalgebra::{Point3, Vector3};

/// An undirected mesh edge and the (one or two) triangles on it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Edge {
    /// Its vertices, smaller index first.
    pub vertices: [usize; 2],
    /// Its triangles; the second is `usize::MAX` on a boundary edge.
    pub triangles: [usize; 2],
}

/// Mesh connectivity and per-triangle geometry.
#[derive(Debug, Clone, PartialEq)]
pub struct Topology {
    /// Every edge once.
    pub edges: Vec<Edge>,
    /// Unit normals of the triangles, `(b - a) x (c - a)` normalised.
    pub normals: Vec<Vector3<f64>>,
    /// Areas of the triangles (m^2).
    pub areas: Vec<f64>,
    /// CSR offsets into `neighbours`, one row per vertex.
    pub offsets: Vec<usize>,
    /// Vertex neighbours (sorted per row).
    pub neighbours: Vec<usize>,
    /// CSR offsets into `incident`, one row per vertex.
    pub incident_offsets: Vec<usize>,
    /// Triangles incident to each vertex.
    pub incident: Vec<usize>,
}

impl Topology {
    /// The connectivity of `triangles` over `vertices`.
    pub fn new(vertices: &[Point3<f64>], triangles: &[[usize; 3]]) -> Topology {
        let n = vertices.len();
        let mut map: HashMap<(usize, usize), usize> = HashMap::with_capacity(3 * triangles.len() / 2 + 1);
        let mut edges: Vec<Edge> = Vec::with_capacity(3 * triangles.len() / 2 + 1);
        let mut normals = Vec::with_capacity(triangles.len());
        let mut areas = Vec::with_capacity(triangles.len());
        let mut incident_rows: Vec<Vec<usize>> = vec![Vec::new(); n];
        for (t, tri) in triangles.iter().enumerate() {
            let [a, b, c] = tri.map(|i| vertices[i]);
            let cr = (b - a).cross(&(c - a));
            areas.push(0.5 * cr.norm());
            normals.push(cr.normalize());
            for k in 0..3 {
                incident_rows[tri[k]].push(t);
                let (i, j) = (tri[k], tri[(k + 1) % 3]);
                let key = (i.min(j), i.max(j));
                match map.get(&key) {
                    Some(&e) => edges[e].triangles[1] = t,
                    None => {
                        map.insert(key, edges.len());
                        edges.push(Edge { vertices: [key.0, key.1], triangles: [t, usize::MAX] });
                    }
                }
            }
        }
        let mut rows: Vec<Vec<usize>> = vec![Vec::new(); n];
        for e in &edges {
            rows[e.vertices[0]].push(e.vertices[1]);
            rows[e.vertices[1]].push(e.vertices[0]);
        }
        let (offsets, neighbours) = csr(rows.into_iter().map(|mut r| {
            r.sort_unstable();
            r
        }));
        let (incident_offsets, incident) = csr(incident_rows.into_iter());
        Topology { edges, normals, areas, offsets, neighbours, incident_offsets, incident }
    }

    /// The neighbours of vertex `v`.
    pub fn neighbours(&self, v: usize) -> &[usize] {
        &self.neighbours[self.offsets[v]..self.offsets[v + 1]]
    }

    /// The triangles incident to vertex `v`.
    pub fn incident(&self, v: usize) -> &[usize] {
        &self.incident[self.incident_offsets[v]..self.incident_offsets[v + 1]]
    }

    /// The dihedral angle (rad) across edge `e`: the angle between the normals of its two
    /// triangles, `atan2(|n1 x n2|, n1 . n2)` (accurate near 0); 0 on a boundary edge.
    pub fn dihedral(&self, e: &Edge) -> f64 {
        if e.triangles[1] == usize::MAX {
            return 0.0;
        }
        let (n1, n2) = (self.normals[e.triangles[0]], self.normals[e.triangles[1]]);
        n1.cross(&n2).norm().atan2(n1.dot(&n2))
    }
}

fn csr(rows: impl Iterator<Item = Vec<usize>>) -> (Vec<usize>, Vec<usize>) {
    let mut offsets = vec![0];
    let mut data = Vec::new();
    for r in rows {
        data.extend_from_slice(&r);
        offsets.push(data.len());
    }
    (offsets, data)
}
