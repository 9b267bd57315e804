//! DBSCAN over planar points, accelerated by a uniform grid.
//!
//! Semantics follow scikit-learn's `DBSCAN` (which the authors call): a point's neighbourhood is
//! every point within `eps` (inclusive) *including itself*; a point is core when its neighbourhood
//! holds at least `min_samples` points; clusters are the connected components of core points plus
//! the border points they reach; everything else is noise. Clusters are numbered in the order of
//! their lowest-index core point, as scikit-learn numbers its labels. A border point within reach
//! of several clusters joins the lowest-numbered one (scikit-learn: whichever expands first).
//!
//! The grid has cells a hair under `eps/√2` on a side, so any two points of one cell are within
//! `eps`. That makes a cell holding `min_samples` points all-core with no distance test, and lets
//! clusters be joined cell by cell rather than point by point: predicted samples are dense (100
//! per person within a few tens of centimetres), where a point-wise expansion would cost the
//! square of the cluster size.

mod grid;

use glam::DVec2;
use grid::{Cell, Grid, UNSET, box_distances2, box_gap2};
use std::f64::consts::SQRT_2;

/// Label of a point that belongs to no cluster.
pub const NOISE: u32 = u32::MAX;

/// Relative safety margin of the geometric shortcuts: they only decide where rounding cannot
/// matter and leave everything within this margin of `eps` to an exact distance test.
const MARGIN: f64 = 1e-9;

/// A reusable DBSCAN clusterer: all scratch space lives here, so that clustering every horizon
/// step of every tick allocates nothing once the buffers have grown to the largest input seen.
#[derive(Debug, Clone)]
pub struct Dbscan {
    eps: f64,
    min_samples: usize,
    grid: Grid,
    /// Per sorted point.
    core: Vec<bool>,
    cell_core: Vec<bool>,
    /// Union-find over cells; flattened to roots before labelling.
    root: Vec<u32>,
    cell_label: Vec<u32>,
    labels: Vec<u32>,
    clusters: usize,
}

impl Dbscan {
    /// A clusterer with neighbourhood radius `eps` (metres, > 0) and core threshold
    /// `min_samples` (≥ 1; 0 is treated as 1 since a point always neighbours itself).
    ///
    /// # Panics
    /// If `eps` is not a positive finite number: the grid cell size would be meaningless.
    pub fn new(eps: f64, min_samples: usize) -> Self {
        assert!(
            eps.is_finite() && eps > 0.0,
            "DBSCAN eps must be positive and finite, got {eps}"
        );
        Self {
            eps,
            min_samples: min_samples.max(1),
            grid: Grid::new(eps / SQRT_2 * (1.0 - MARGIN)),
            core: Vec::new(),
            cell_core: Vec::new(),
            root: Vec::new(),
            cell_label: Vec::new(),
            labels: Vec::new(),
            clusters: 0,
        }
    }

    /// The neighbourhood radius.
    pub fn eps(&self) -> f64 {
        self.eps
    }

    /// The core threshold.
    pub fn min_samples(&self) -> usize {
        self.min_samples
    }

    /// Clusters `points`; afterwards [`labels`](Self::labels) holds one label per point (a
    /// cluster index in `0..clusters()`, or [`NOISE`]). Non-finite points, and points more than
    /// ~2³¹ cells from the origin (10⁸ m at eps = 0.1 m), are always noise.
    pub fn run(&mut self, points: &[DVec2]) {
        assert!(
            points.len() < UNSET as usize,
            "too many points for u32 labels"
        );
        self.grid.build(points);
        self.find_cores();
        self.link_cells();
        self.label(points.len());
    }

    /// Per-point labels of the last [`run`](Self::run).
    pub fn labels(&self) -> &[u32] {
        &self.labels
    }

    /// Number of clusters found by the last [`run`](Self::run).
    pub fn clusters(&self) -> usize {
        self.clusters
    }

    fn find_cores(&mut self) {
        let eps2 = self.eps * self.eps;
        let inside2 = (self.eps * (1.0 - MARGIN)).powi(2);
        let outside2 = (self.eps * (1.0 + MARGIN)).powi(2);
        let min = self.min_samples;
        self.core.clear();
        self.core.resize(self.grid.sorted.len(), false);
        self.cell_core.clear();
        self.cell_core.resize(self.grid.cells.len(), false);
        for c in 0..self.grid.cells.len() {
            let own = self.grid.cells[c].range();
            if own.len() >= min {
                self.core[own].fill(true);
                self.cell_core[c] = true;
                continue;
            }
            // A sparse cell: count, stopping as soon as the point is known to be core. Whole
            // cells are counted or skipped by their box when that is unambiguous.
            for s in own.clone() {
                let p = self.grid.sorted[s];
                let mut count = own.len();
                for &d in self.grid.adjacent(c) {
                    if count >= min {
                        break;
                    }
                    if d as usize == c {
                        continue;
                    }
                    let cell = self.grid.cells[d as usize];
                    let (near2, far2) = box_distances2(p, cell.min, cell.max);
                    if near2 > outside2 {
                        continue;
                    }
                    let pts = &self.grid.sorted[cell.range()];
                    count += if far2 <= inside2 {
                        pts.len()
                    } else {
                        pts.iter()
                            .filter(|q| (**q - p).length_squared() <= eps2)
                            .count()
                    };
                }
                self.core[s] = count >= min;
                self.cell_core[c] |= self.core[s];
            }
        }
    }

    /// Joins cells whose core points touch; core points of one cell are one cluster already.
    fn link_cells(&mut self) {
        self.root.clear();
        self.root.extend(0..self.grid.cells.len() as u32);
        for c in 0..self.grid.cells.len() {
            if !self.cell_core[c] {
                continue;
            }
            for k in 0..self.grid.adjacent(c).len() {
                let d = self.grid.adjacent(c)[k] as usize;
                if d <= c || !self.cell_core[d] {
                    continue;
                }
                let (rc, rd) = (find(&mut self.root, c), find(&mut self.root, d));
                if rc != rd && self.cores_touch(c, d) {
                    self.root[rc.max(rd)] = rc.min(rd) as u32;
                }
            }
        }
        for c in 0..self.grid.cells.len() {
            let r = find(&mut self.root, c);
            self.root[c] = r as u32;
        }
    }

    fn cores_touch(&self, c: usize, d: usize) -> bool {
        let eps2 = self.eps * self.eps;
        let outside2 = (self.eps * (1.0 + MARGIN)).powi(2);
        let (cc, cd) = (self.grid.cells[c], self.grid.cells[d]);
        let pts = &self.grid.sorted;
        let cores = |cell: Cell| cell.range().filter(|&s| self.core[s]);
        // Two clumps a couple of cells apart would otherwise cost the product of their sizes.
        if box_gap2(cc, cd) > outside2 {
            return false;
        }
        cores(cc).any(|s| {
            box_distances2(pts[s], cd.min, cd.max).0 <= outside2
                && cores(cd).any(|t| (pts[s] - pts[t]).length_squared() <= eps2)
        })
    }

    fn label(&mut self, n: usize) {
        let eps2 = self.eps * self.eps;
        self.labels.clear();
        self.labels.resize(n, NOISE);
        self.cell_label.clear();
        self.cell_label.resize(self.grid.cells.len(), UNSET);
        self.clusters = 0;
        // Input order, so clusters are numbered by their lowest-index core point.
        for i in 0..n {
            let s = self.grid.slot_of[i];
            if s == UNSET || !self.core[s as usize] {
                continue;
            }
            let r = self.root[self.grid.cell_of[s as usize] as usize] as usize;
            if self.cell_label[r] == UNSET {
                self.cell_label[r] = self.clusters as u32;
                self.clusters += 1;
            }
            self.labels[i] = self.cell_label[r];
        }
        for s in 0..self.grid.sorted.len() {
            if self.core[s] {
                continue;
            }
            let p = self.grid.sorted[s];
            let mut best = NOISE;
            for &d in self.grid.adjacent(self.grid.cell_of[s] as usize) {
                let d = d as usize;
                let label = self.cell_label[self.root[d] as usize];
                // A cell's core points share one label: one that reaches p is enough.
                if !self.cell_core[d] || label >= best {
                    continue;
                }
                let reached = self.grid.cells[d]
                    .range()
                    .any(|t| self.core[t] && (self.grid.sorted[t] - p).length_squared() <= eps2);
                if reached {
                    best = label;
                }
            }
            self.labels[self.grid.input_index(s)] = best;
        }
    }
}

/// Union-find root with path halving.
fn find(root: &mut [u32], mut x: usize) -> usize {
    while root[x] as usize != x {
        let up = root[root[x] as usize];
        root[x] = up;
        x = up as usize;
    }
    x
}

#[cfg(test)]
mod tests;
