//! `Regions`: watershed segmentation of the surface on vertex curvature (paper section 2.3,
//! after Mangan and Whitaker 1999, "Partitioning 3D surface meshes using watershed
//! segmentation", IEEE TVCG 5(4)), with shallow basins merged.

use crate::topology::Topology;

/// The segmentation of a render mesh into regions.
#[derive(Debug, Clone, PartialEq)]
pub struct Regions {
    /// Number of regions.
    pub count: usize,
    /// The basin of every vertex after merging (for a ridge vertex, the basin that flooded it).
    pub label: Vec<usize>,
    /// Whether a vertex lies on a watershed ridge: higher than its basin's minimum by more
    /// than the merge depth (sharp edges and corners).
    pub ridge: Vec<bool>,
    /// CSR offsets into `sets`.
    pub offsets: Vec<usize>,
    /// The regions each vertex belongs to: its own basin for an inner vertex; for a ridge vertex
    /// the basins of the nearest inner vertices (all those at the least number of edges), so
    /// that a vertex on the border of several regions belongs to each.
    pub sets: Vec<usize>,
}

impl Regions {
    /// The regions of vertex `v`, ascending.
    pub fn of(&self, v: usize) -> &[usize] {
        &self.sets[self.offsets[v]..self.offsets[v + 1]]
    }
}

fn find(parent: &mut [usize], mut x: usize) -> usize {
    while parent[x] != x {
        parent[x] = parent[parent[x]];
        x = parent[x];
    }
    x
}

/// Watershed by immersion with merging: vertices are flooded in order of rising curvature
/// `height`; a vertex with no flooded neighbour starts a basin at its height; where basins
/// meet at a vertex of height `h`, every basin whose depth `h - min(basin)` is below `depth`
/// (same units as `height`) merges into the lowest one (Mangan and Whitaker's merge of shallow
/// regions, which also makes plateaus one region). Then ridge vertices are given the regions
/// of their nearest inner vertices, layer by layer, independent of the flooding order.
pub fn watershed(topo: &Topology, height: &[f64], depth: f64) -> Regions {
    let n = height.len();
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| height[a].total_cmp(&height[b]).then(a.cmp(&b)));
    let mut basin = vec![usize::MAX; n];
    let mut parent: Vec<usize> = Vec::new();
    let mut minimum: Vec<f64> = Vec::new();
    let mut roots: Vec<usize> = Vec::with_capacity(16);
    for &v in &order {
        roots.clear();
        for &w in topo.neighbours(v) {
            if basin[w] != usize::MAX {
                let r = find(&mut parent, basin[w]);
                if !roots.contains(&r) {
                    roots.push(r);
                }
            }
        }
        let h = height[v];
        basin[v] = match roots.len() {
            0 => {
                parent.push(parent.len());
                minimum.push(h);
                parent.len() - 1
            }
            1 => roots[0],
            _ => {
                roots.sort_by(|&a, &b| minimum[a].total_cmp(&minimum[b]).then(a.cmp(&b)));
                let low = roots[0];
                for &r in &roots[1..] {
                    if h - minimum[r] < depth {
                        parent[r] = low;
                    }
                }
                low
            }
        };
    }
    // Final basins, numbered by first appearance in vertex order.
    let mut number = vec![usize::MAX; parent.len()];
    let mut count = 0;
    let mut label = vec![0; n];
    for v in 0..n {
        let r = find(&mut parent, basin[v]);
        if number[r] == usize::MAX {
            number[r] = count;
            count += 1;
        }
        label[v] = number[r];
    }
    let mut region_min = vec![f64::INFINITY; count];
    for v in 0..n {
        region_min[label[v]] = region_min[label[v]].min(height[v]);
    }
    let ridge: Vec<bool> = (0..n).map(|v| height[v] - region_min[label[v]] > depth).collect();
    // Region sets: inner vertices their own label; ridge vertices, layer by layer, the union of
    // the sets of their neighbours in the previous layer.
    let mut sets: Vec<Vec<usize>> = (0..n).map(|v| if ridge[v] { Vec::new() } else { vec![label[v]] }).collect();
    let mut layer: Vec<usize> = (0..n).filter(|&v| !ridge[v]).collect();
    let mut done: Vec<bool> = ridge.iter().map(|r| !r).collect();
    while !layer.is_empty() {
        let mut next: Vec<usize> = Vec::new();
        for &v in &layer {
            for &w in topo.neighbours(v) {
                if !done[w] && !next.contains(&w) {
                    next.push(w);
                }
            }
        }
        let mut new_sets = Vec::with_capacity(next.len());
        for &w in &next {
            let mut s: Vec<usize> = topo
                .neighbours(w)
                .iter()
                .filter(|&&u| done[u])
                .flat_map(|&u| sets[u].iter().copied())
                .collect();
            s.sort_unstable();
            s.dedup();
            new_sets.push(s);
        }
        for (&w, s) in next.iter().zip(new_sets) {
            sets[w] = s;
            done[w] = true;
        }
        layer = next;
    }
    // Vertices never reached (a mesh component that is all ridge): their own basin.
    for v in 0..n {
        if sets[v].is_empty() {
            sets[v].push(label[v]);
        }
    }
    let mut offsets = vec![0];
    let mut flat = Vec::new();
    for s in sets {
        flat.extend(s);
        offsets.push(flat.len());
    }
    Regions { count, label, ridge, offsets, sets: flat }
}
