//! DBSCAN over planar points, accelerated by a uniform grid.
//!
//! Semantics follow scikit-learn's `DBSCAN` (which the authors call): a point's neighbourhood is
//! every point within `eps` (inclusive) *including itself*; a point is core when its neighbourhood
//! holds at least `min_samples` points; clusters are the connected components of core points plus
//! the border points they reach; everything else is noise. Clusters are numbered in the order of
//! their lowest-index core point, as scikit-learn numbers its labels. A border point within reach
//! of several clusters joins the lowest-numbered one (scikit-learn: whichever expands first).
//!
//! The grid has cells of side `eps/√2`, so any two points of one cell are within `eps` (up to
//! rounding exactly at `eps`). That makes a cell holding `min_samples` points all-core with no
//! distance test, and lets clusters be joined cell by cell rather than point by point: predicted
//! samples are dense (100 per person within a few tens of centimetres), where a point-wise
//! expansion would cost the square of the cluster size.

use glam::DVec2;
use std::f64::consts::SQRT_2;

/// Label of a point that belongs to no cluster.
pub const NOISE: u32 = u32::MAX;

const UNSET: u32 = u32::MAX;

type Key = (i64, i64);

/// One occupied grid cell: its points are `sorted[start..end]`.
#[derive(Debug, Clone, Copy)]
struct Cell {
    key: Key,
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
    /// `(cell, input index)` of the finite points, sorted, so each cell is one contiguous run.
    keys: Vec<(Key, u32)>,
    /// The points in `keys` order: scanning a cell walks memory linearly.
    sorted: Vec<DVec2>,
    /// Cell of each sorted point.
    cell_of: Vec<u32>,
    /// Input index → sorted position (`UNSET` for non-finite points).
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
        assert!(eps.is_finite() && eps > 0.0, "DBSCAN eps must be positive and finite, got {eps}");
        Self {
            eps,
            min_samples: min_samples.max(1),
            keys: Vec::new(),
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
    /// cluster index in `0..clusters()`, or [`NOISE`]). Non-finite points are always noise.
    pub fn run(&mut self, points: &[DVec2]) {
        assert!(points.len() < UNSET as usize, "too many points for u32 labels");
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
        let inv = SQRT_2 / self.eps;
        self.keys.clear();
        let finite = points.iter().enumerate().filter(|(_, p)| p.is_finite());
        self.keys.extend(finite.map(|(i, p)| (cell(*p, inv), i as u32)));
        self.keys.sort_unstable();

        self.sorted.clear();
        self.cell_of.clear();
        self.cells.clear();
        self.slot_of.clear();
        self.slot_of.resize(points.len(), UNSET);
        for (slot, &(key, i)) in self.keys.iter().enumerate() {
            self.sorted.push(points[i as usize]);
            self.slot_of[i as usize] = slot as u32;
            match self.cells.last_mut() {
                Some(c) if c.key == key => c.end += 1,
                _ => self.cells.push(Cell { key, start: slot as u32, end: slot as u32 + 1 }),
            }
            self.cell_of.push(self.cells.len() as u32 - 1);
        }

        // |Δ| ≤ eps = √2 cells, so neighbours are at most 2 cells away per axis. Each grid column
        // of the 5×5 block is one contiguous run of the sorted cells. Saturating bounds: a range
        // clipped at the edge of i64 is shorter, never repeated.
        self.adj.clear();
        self.adj_start.clear();
        for c in &self.cells {
            self.adj_start.push(self.adj.len() as u32);
            let (cx, cy) = c.key;
            for col in cx.saturating_sub(2)..=cx.saturating_add(2) {
                let lo = (col, cy.saturating_sub(2));
                let hi = (col, cy.saturating_add(2));
                let start = self.cells.partition_point(|d| d.key < lo);
                let end = start + self.cells[start..].partition_point(|d| d.key <= hi);
                self.adj.extend(start as u32..end as u32);
            }
        }
        self.adj_start.push(self.adj.len() as u32);
    }

    fn adjacent(&self, c: usize) -> &[u32] {
        &self.adj[self.adj_start[c] as usize..self.adj_start[c + 1] as usize]
    }

    fn find_cores(&mut self) {
        let eps2 = self.eps * self.eps;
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
            // A sparse cell: count exactly, stopping as soon as the point is known to be core.
            for s in own {
                let p = self.sorted[s];
                let mut count = 0;
                'cells: for &d in self.adjacent(c) {
                    for t in self.cells[d as usize].range() {
                        if (self.sorted[t] - p).length_squared() <= eps2 {
                            count += 1;
                            if count >= min {
                                break 'cells;
                            }
                        }
                    }
                }
                self.core[s] = count >= min;
                self.cell_core[c] |= self.core[s];
            }
        }
    }

    /// Joins cells whose core points touch; core points of one cell are one cluster already.
    fn link_cells(&mut self) {
        let eps2 = self.eps * self.eps;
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
                if rc != rd && self.cores_touch(c, d, eps2) {
                    self.root[rc.max(rd)] = rc.min(rd) as u32;
                }
            }
        }
        for c in 0..self.cells.len() {
            let r = find(&mut self.root, c);
            self.root[c] = r as u32;
        }
    }

    fn cores_touch(&self, c: usize, d: usize, eps2: f64) -> bool {
        let cores = |cell: usize| self.cells[cell].range().filter(|&s| self.core[s]);
        cores(c).any(|s| cores(d).any(|t| (self.sorted[s] - self.sorted[t]).length_squared() <= eps2))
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

/// Grid cell of a point. The float→int cast saturates, and the neighbour search uses saturating
/// arithmetic, so extreme (finite) coordinates cannot overflow into a panic.
fn cell(p: DVec2, inv_side: f64) -> Key {
    ((p.x * inv_side).floor() as i64, (p.y * inv_side).floor() as i64)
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
mod tests {
    use super::*;

    /// Textbook O(n²) DBSCAN with this module's documented tie rule, as the oracle.
    fn reference(points: &[DVec2], eps: f64, min_samples: usize) -> Vec<u32> {
        let n = points.len();
        let near = |i: usize, j: usize| (points[i] - points[j]).length() <= eps;
        let core: Vec<bool> = (0..n).map(|i| (0..n).filter(|&j| near(i, j)).count() >= min_samples).collect();
        let mut labels = vec![NOISE; n];
        let mut next = 0;
        for seed in 0..n {
            if !core[seed] || labels[seed] != NOISE {
                continue;
            }
            let mut stack = vec![seed];
            labels[seed] = next;
            while let Some(i) = stack.pop() {
                for j in 0..n {
                    if core[j] && labels[j] == NOISE && near(i, j) {
                        labels[j] = next;
                        stack.push(j);
                    }
                }
            }
            next += 1;
        }
        for i in (0..n).filter(|&i| !core[i]) {
            labels[i] = (0..n).filter(|&j| core[j] && near(i, j)).map(|j| labels[j]).min().unwrap_or(NOISE);
        }
        labels
    }

    /// A deterministic scatter straddling cell boundaries and negative coordinates, with a
    /// dense knot (many points per cell) and exact duplicates.
    fn scatter() -> Vec<DVec2> {
        let mut pts: Vec<DVec2> = (0..400)
            .map(|i| {
                let t = i as f64;
                DVec2::new((t * 0.618_034).fract() * 6.0 - 3.0, (t * 0.414_214).fract() * 6.0 - 3.0)
            })
            .collect();
        pts.extend((0..60).map(|i| DVec2::new(1.0 + 0.003 * (i % 7) as f64, -1.0 + 0.004 * (i % 5) as f64)));
        pts.extend_from_slice(&[DVec2::new(-2.5, 2.5); 4]);
        pts
    }

    #[test]
    fn matches_the_brute_force_reference() {
        let pts = scatter();
        for (eps, min_samples) in [(0.4, 6), (0.25, 3), (0.7, 15), (0.1, 1), (0.3, 4)] {
            let mut db = Dbscan::new(eps, min_samples);
            db.run(&pts);
            let want = reference(&pts, eps, min_samples);
            assert_eq!(db.labels(), &want[..], "eps {eps}, min_samples {min_samples}");
            assert_eq!(db.clusters(), want.iter().filter(|&&l| l != NOISE).max().map_or(0, |m| *m as usize + 1));
        }
    }

    #[test]
    fn two_blobs_and_an_isolated_point() {
        let mut pts = Vec::new();
        for i in 0..5 {
            pts.push(DVec2::new(0.1 * i as f64, 0.0));
        }
        pts.push(DVec2::new(50.0, 50.0));
        for i in 0..5 {
            pts.push(DVec2::new(10.0, 0.1 * i as f64));
        }
        let mut db = Dbscan::new(0.25, 3);
        db.run(&pts);
        assert_eq!(db.clusters(), 2);
        assert!(db.labels()[..5].iter().all(|&l| l == 0));
        assert_eq!(db.labels()[5], NOISE);
        assert!(db.labels()[6..].iter().all(|&l| l == 1));
    }

    #[test]
    fn eps_is_inclusive_and_border_points_join() {
        // 0 — 1 — 2 at spacing exactly eps: with min_samples 3 only the middle is core, and it
        // carries both ends into its cluster.
        let pts = [DVec2::new(0.0, 0.0), DVec2::new(0.5, 0.0), DVec2::new(1.0, 0.0)];
        let mut db = Dbscan::new(0.5, 3);
        db.run(&pts);
        assert_eq!(db.clusters(), 1);
        assert_eq!(db.labels(), &[0, 0, 0]);
    }

    #[test]
    fn non_finite_and_extreme_points_do_not_break_the_grid() {
        let pts = [
            DVec2::new(f64::NAN, 0.0),
            DVec2::ZERO,
            DVec2::new(f64::INFINITY, 1.0),
            DVec2::splat(f64::MAX),
            DVec2::splat(-f64::MAX),
        ];
        let mut db = Dbscan::new(0.5, 1);
        db.run(&pts);
        assert_eq!(db.labels(), &[NOISE, 0, NOISE, 1, 2]);
    }

    #[test]
    fn empty_input_has_no_clusters() {
        let mut db = Dbscan::new(0.5, 1);
        db.run(&[]);
        assert_eq!((db.clusters(), db.labels().len()), (0, 0));
    }

    proptest::proptest! {
        #[test]
        fn grid_agrees_with_the_reference_on_random_points(
            raw in proptest::collection::vec((-2.0..2.0f64, -2.0..2.0f64), 0..120),
            eps in 0.05..1.0f64,
            min_samples in 1usize..8,
        ) {
            let pts: Vec<DVec2> = raw.into_iter().map(|(x, y)| DVec2::new(x, y)).collect();
            let mut db = Dbscan::new(eps, min_samples);
            db.run(&pts);
            proptest::prop_assert_eq!(db.labels(), &reference(&pts, eps, min_samples)[..]);
        }
    }
}
