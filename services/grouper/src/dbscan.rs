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

use glam::DVec2;
use std::f64::consts::SQRT_2;

/// Label of a point that belongs to no cluster.
pub const NOISE: u32 = u32::MAX;

const UNSET: u32 = u32::MAX;

/// Relative safety margin of the geometric shortcuts: they only decide where rounding cannot
/// matter and leave everything within this margin of `eps` to an exact distance test.
const MARGIN: f64 = 1e-9;

/// One occupied grid cell: its points are `sorted[start..end]`.
#[derive(Debug, Clone, Copy)]
struct Cell {
    key: u64,
    /// Tight bounding box of the cell's points: prunes whole cells that are clearly in or out
    /// of reach much better than the cell's own square when samples are clumped.
    min: DVec2,
    max: DVec2,
    start: u32,
    end: u32,
}

impl Cell {
    fn range(self) -> std::ops::Range<usize> {
        self.start as usize..self.end as usize
    }
}

/// A reusable DBSCAN clusterer: all scratch space lives here, so that clustering every horizon
/// step of every tick allocates nothing once the buffers have grown to the largest input seen.
#[derive(Debug, Clone)]
pub struct Dbscan {
    eps: f64,
    min_samples: usize,
    side: f64,
    /// `(cell key, input index)` of the clusterable points, sorted: each cell is one run.
    keys: Vec<(u64, u32)>,
    /// Unsorted `keys` and a histogram, for the counting sort.
    raw: Vec<(u64, u32)>,
    histogram: Vec<u32>,
    /// The points in `keys` order: scanning a cell walks memory linearly.
    sorted: Vec<DVec2>,
    /// Cell of each sorted point.
    cell_of: Vec<u32>,
    /// Input index → sorted position (`UNSET` for points left out of the grid).
    slot_of: Vec<u32>,
    cells: Vec<Cell>,
    /// Cells that may hold neighbours of cell `c` (itself included):
    /// `adj[adj_start[c]..adj_start[c + 1]]`.
    adj: Vec<u32>,
    adj_start: Vec<u32>,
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
            side: eps / SQRT_2 * (1.0 - MARGIN),
            keys: Vec::new(),
            raw: Vec::new(),
            histogram: Vec::new(),
            sorted: Vec::new(),
            cell_of: Vec::new(),
            slot_of: Vec::new(),
            cells: Vec::new(),
            adj: Vec::new(),
            adj_start: Vec::new(),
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
        self.build_grid(points);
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

    fn build_grid(&mut self, points: &[DVec2]) {
        self.sort_into_cells(points);
        self.sorted.clear();
        self.cell_of.clear();
        self.cells.clear();
        self.slot_of.clear();
        self.slot_of.resize(points.len(), UNSET);
        for (slot, &(key, i)) in self.keys.iter().enumerate() {
            self.sorted.push(points[i as usize]);
            self.slot_of[i as usize] = slot as u32;
            let p = points[i as usize];
            match self.cells.last_mut() {
                Some(c) if c.key == key => {
                    c.end += 1;
                    (c.min, c.max) = (c.min.min(p), c.max.max(p));
                }
                _ => {
                    let (start, end) = (slot as u32, slot as u32 + 1);
                    self.cells.push(Cell { key, min: p, max: p, start, end });
                }
            }
            self.cell_of.push(self.cells.len() as u32 - 1);
        }

        // |Δ| ≤ eps < √2 cells, so neighbours are at most 2 cells away per axis; each column of
        // the 5×5 block is one contiguous run of the sorted cells. Both ends of that run only
        // move forward as `c` walks the sorted cells, so five pairs of cursors find all runs in
        // linear time (a binary search per cell and column cost more than the clustering).
        self.adj.clear();
        self.adj_start.clear();
        let mut cursors = [(0usize, 0usize); 5];
        for cell in &self.cells {
            self.adj_start.push(self.adj.len() as u32);
            let (cx, cy) = unpack(cell.key);
            for (dx, (start, end)) in (-2..=2).zip(cursors.iter_mut()) {
                let (lo, hi) = (pack(cx + dx, cy - 2), pack(cx + dx, cy + 2));
                while *start < self.cells.len() && self.cells[*start].key < lo {
                    *start += 1;
                }
                *end = (*end).max(*start);
                while *end < self.cells.len() && self.cells[*end].key <= hi {
                    *end += 1;
                }
            }
            for &(start, end) in &cursors {
                self.adj.extend(start as u32..end as u32);
            }
        }
        self.adj_start.push(self.adj.len() as u32);
    }

    /// Fills `keys` with the grid points sorted by cell, and by input index within a cell.
    ///
    /// Predicted samples occupy a compact patch of the grid, so a counting sort over the
    /// bounding box of occupied cells is linear; a stray far-away sample could make that box
    /// huge, and then a comparison sort (same order) takes over.
    fn sort_into_cells(&mut self, points: &[DVec2]) {
        let inv = 1.0 / self.side;
        self.raw.clear();
        let (mut min, mut max) = ((i32::MAX, i32::MAX), (i32::MIN, i32::MIN));
        for (i, p) in points.iter().enumerate() {
            if let Some((x, y)) = cell_of_point(*p, inv) {
                (min, max) = ((min.0.min(x), min.1.min(y)), (max.0.max(x), max.1.max(y)));
                self.raw.push((pack(x, y), i as u32));
            }
        }
        self.keys.clear();
        if self.raw.is_empty() {
            return;
        }
        let (w, h) = ((max.0 - min.0) as u64 + 1, (max.1 - min.1) as u64 + 1);
        if w * h > 4 * self.raw.len() as u64 + 1024 {
            self.keys.extend_from_slice(&self.raw);
            self.keys.sort_unstable();
            return;
        }
        // Column-major dense ids follow the same (x, y) order as the packed keys.
        let dense = |key: u64| {
            let (x, y) = unpack(key);
            (x - min.0) as usize * h as usize + (y - min.1) as usize
        };
        self.histogram.clear();
        self.histogram.resize((w * h) as usize + 1, 0);
        for &(key, _) in &self.raw {
            self.histogram[dense(key) + 1] += 1;
        }
        for b in 1..self.histogram.len() {
            self.histogram[b] += self.histogram[b - 1];
        }
        self.keys.resize(self.raw.len(), (0, 0));
        for &(key, i) in &self.raw {
            let at = &mut self.histogram[dense(key)];
            self.keys[*at as usize] = (key, i);
            *at += 1;
        }
    }

    fn adjacent(&self, c: usize) -> &[u32] {
        &self.adj[self.adj_start[c] as usize..self.adj_start[c + 1] as usize]
    }

    fn find_cores(&mut self) {
        let eps2 = self.eps * self.eps;
        let inside2 = (self.eps * (1.0 - MARGIN)).powi(2);
        let outside2 = (self.eps * (1.0 + MARGIN)).powi(2);
        let min = self.min_samples;
        self.core.clear();
        self.core.resize(self.sorted.len(), false);
        self.cell_core.clear();
        self.cell_core.resize(self.cells.len(), false);
        for c in 0..self.cells.len() {
            let own = self.cells[c].range();
            if own.len() >= min {
                self.core[own].fill(true);
                self.cell_core[c] = true;
                continue;
            }
            // A sparse cell: count, stopping as soon as the point is known to be core. Whole
            // cells are counted or skipped by their box when that is unambiguous.
            for s in own.clone() {
                let p = self.sorted[s];
                let mut count = own.len();
                for &d in self.adjacent(c) {
                    if count >= min {
                        break;
                    }
                    if d as usize == c {
                        continue;
                    }
                    let cell = self.cells[d as usize];
                    let (near2, far2) = box_distances2(p, cell.min, cell.max);
                    if near2 > outside2 {
                        continue;
                    }
                    let pts = &self.sorted[cell.range()];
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
        self.root.extend(0..self.cells.len() as u32);
        for c in 0..self.cells.len() {
            if !self.cell_core[c] {
                continue;
            }
            for k in self.adj_start[c]..self.adj_start[c + 1] {
                let d = self.adj[k as usize] as usize;
                if d <= c || !self.cell_core[d] {
                    continue;
                }
                let (rc, rd) = (find(&mut self.root, c), find(&mut self.root, d));
                if rc != rd && self.cores_touch(c, d) {
                    self.root[rc.max(rd)] = rc.min(rd) as u32;
                }
            }
        }
        for c in 0..self.cells.len() {
            let r = find(&mut self.root, c);
            self.root[c] = r as u32;
        }
    }

    fn cores_touch(&self, c: usize, d: usize) -> bool {
        let eps2 = self.eps * self.eps;
        let outside2 = (self.eps * (1.0 + MARGIN)).powi(2);
        let (cc, cd) = (self.cells[c], self.cells[d]);
        let pts = &self.sorted;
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
        self.cell_label.resize(self.cells.len(), UNSET);
        self.clusters = 0;
        // Input order, so clusters are numbered by their lowest-index core point.
        for i in 0..n {
            let s = self.slot_of[i];
            if s == UNSET || !self.core[s as usize] {
                continue;
            }
            let r = self.root[self.cell_of[s as usize] as usize] as usize;
            if self.cell_label[r] == UNSET {
                self.cell_label[r] = self.clusters as u32;
                self.clusters += 1;
            }
            self.labels[i] = self.cell_label[r];
        }
        for s in 0..self.sorted.len() {
            if self.core[s] {
                continue;
            }
            let p = self.sorted[s];
            let mut best = NOISE;
            for &d in self.adjacent(self.cell_of[s] as usize) {
                let d = d as usize;
                let label = self.cell_label[self.root[d] as usize];
                // A cell's core points share one label: one that reaches p is enough.
                if !self.cell_core[d] || label >= best {
                    continue;
                }
                let reached = self.cells[d]
                    .range()
                    .any(|t| self.core[t] && (self.sorted[t] - p).length_squared() <= eps2);
                if reached {
                    best = label;
                }
            }
            self.labels[self.keys[s].1 as usize] = best;
        }
    }
}

/// Grid cell of a point, or `None` for a point the grid cannot hold (non-finite, or so far out
/// that the ±2-cell neighbourhood would leave i32).
fn cell_of_point(p: DVec2, inv_side: f64) -> Option<(i32, i32)> {
    const LIMIT: f64 = (i32::MAX - 3) as f64;
    let (x, y) = (p.x * inv_side, p.y * inv_side);
    // Written so that NaN fails the test.
    if !(x.abs() <= LIMIT && y.abs() <= LIMIT) {
        return None;
    }
    // `f64::floor` is a library call on baseline x86-64 (no SSE4.1); truncate and correct.
    let floor = |v: f64| {
        let t = v as i32;
        if (t as f64) > v { t - 1 } else { t }
    };
    Some((floor(x), floor(y)))
}

/// Packs cell coordinates so that `u64` order is lexicographic `(x, y)` order: one grid column is
/// one contiguous key range, and keys compare in one instruction.
fn pack(x: i32, y: i32) -> u64 {
    let bias = |v: i32| (v as u32 ^ 0x8000_0000) as u64;
    (bias(x) << 32) | bias(y)
}

fn unpack(key: u64) -> (i32, i32) {
    let unbias = |v: u64| (v as u32 ^ 0x8000_0000) as i32;
    (unbias(key >> 32), unbias(key & 0xffff_ffff))
}

/// Squared distances from `p` to the nearest and the farthest point of the box `[lo, hi]`.
fn box_distances2(p: DVec2, lo: DVec2, hi: DVec2) -> (f64, f64) {
    let near = (lo - p).max(p - hi).max(DVec2::ZERO);
    let far = (p - lo).abs().max((hi - p).abs());
    (near.length_squared(), far.length_squared())
}

/// Squared gap between the bounding boxes of two cells.
fn box_gap2(a: Cell, b: Cell) -> f64 {
    (a.min - b.max).max(b.min - a.max).max(DVec2::ZERO).length_squared()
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
