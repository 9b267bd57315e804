//! DBSCAN over planar points, with a uniform grid for the neighbour search.
//!
//! Semantics follow scikit-learn's `DBSCAN` (which the authors call): a point's neighbourhood is
//! every point within `eps` (inclusive) *including itself*; a point is core when its neighbourhood
//! holds at least `min_samples` points; clusters are the connected components of core points plus
//! the border points they reach; everything else is noise. Clusters are numbered in the order of
//! their lowest-index core point, as scikit-learn numbers its labels.

use glam::DVec2;

/// Label of a point that belongs to no cluster.
pub const NOISE: u32 = u32::MAX;

/// A reusable DBSCAN clusterer: all scratch space lives here, so that clustering every horizon
/// step of every tick allocates nothing once the buffers have grown to the largest input seen.
#[derive(Debug, Clone)]
pub struct Dbscan {
    eps: f64,
    min_samples: usize,
    /// `(cell, input index)`, sorted, so that one grid column's three rows are one contiguous run.
    keys: Vec<((i64, i64), u32)>,
    /// The points in `keys` order: scanning neighbours then walks memory linearly.
    sorted: Vec<DVec2>,
    /// Input index → position in `keys`, to find a point's own cell without a search.
    slot_of: Vec<u32>,
    core: Vec<bool>,
    labels: Vec<u32>,
    stack: Vec<u32>,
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
            slot_of: Vec::new(),
            core: Vec::new(),
            labels: Vec::new(),
            stack: Vec::new(),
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
        let n = points.len();
        assert!(n < NOISE as usize, "too many points for u32 labels");
        self.build_grid(points);
        self.labels.clear();
        self.labels.resize(n, NOISE);
        self.core.clear();
        self.core.resize(n, false);
        self.clusters = 0;

        // Pass 1: only whether a point is core matters, so counting stops at `min_samples`; this
        // keeps dense blobs (hundreds of samples within eps) from costing n² here.
        for i in 0..n {
            let p = points[i];
            if !p.is_finite() {
                continue;
            }
            let mut count = 0;
            self.for_each_neighbour(i, |_| {
                count += 1;
                count < self.min_samples
            });
            self.core[i] = count >= self.min_samples;
        }

        // Pass 2: grow each cluster from its lowest-index unlabelled core point. A point is
        // labelled when pushed, so it is pushed at most once and a border point keeps the first
        // cluster that reached it.
        for seed in 0..n {
            if !self.core[seed] || self.labels[seed] != NOISE {
                continue;
            }
            let label = self.clusters as u32;
            self.clusters += 1;
            self.labels[seed] = label;
            self.stack.clear();
            self.stack.push(seed as u32);
            while let Some(i) = self.stack.pop() {
                if !self.core[i as usize] {
                    continue;
                }
                // Borrow the fields separately so the closure can label while the grid is read.
                let Self { keys, sorted, slot_of, labels, stack, eps, .. } = self;
                neighbours(keys, sorted, slot_of, *eps, i as usize, |j| {
                    if labels[j] == NOISE {
                        labels[j] = label;
                        stack.push(j as u32);
                    }
                    true
                });
            }
        }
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
        let inv = 1.0 / self.eps;
        self.keys.clear();
        self.keys.extend(points.iter().enumerate().map(|(i, p)| (cell(*p, inv), i as u32)));
        self.keys.sort_unstable();
        self.sorted.clear();
        self.sorted.extend(self.keys.iter().map(|&(_, i)| points[i as usize]));
        self.slot_of.clear();
        self.slot_of.resize(points.len(), 0);
        for (slot, &(_, i)) in self.keys.iter().enumerate() {
            self.slot_of[i as usize] = slot as u32;
        }
    }

    fn for_each_neighbour(&self, i: usize, f: impl FnMut(usize) -> bool) {
        neighbours(&self.keys, &self.sorted, &self.slot_of, self.eps, i, f);
    }
}

/// Grid cell of a point. The float→int cast saturates (NaN → 0) and the neighbour search uses
/// saturating arithmetic, so extreme coordinates cannot overflow into a panic.
fn cell(p: DVec2, inv_eps: f64) -> (i64, i64) {
    ((p.x * inv_eps).floor() as i64, (p.y * inv_eps).floor() as i64)
}

/// Calls `f` with the input index of every point within `eps` of point `i` (itself included),
/// until `f` returns false. With cells of side `eps`, all such points lie in the 3×3 block of
/// cells around `i`'s cell; sorted keys make each of its three columns one contiguous range.
fn neighbours(
    keys: &[((i64, i64), u32)],
    sorted: &[DVec2],
    slot_of: &[u32],
    eps: f64,
    i: usize,
    mut f: impl FnMut(usize) -> bool,
) {
    let slot = slot_of[i] as usize;
    let ((cx, cy), _) = keys[slot];
    let p = sorted[slot];
    let eps2 = eps * eps;
    // Saturating bounds: a column range clipped at the edge of i64 is shorter, never repeated.
    for col in cx.saturating_sub(1)..=cx.saturating_add(1) {
        let lo = (col, cy.saturating_sub(1));
        let hi = (col, cy.saturating_add(1));
        let start = keys.partition_point(|&(c, _)| c < lo);
        let end = start + keys[start..].partition_point(|&(c, _)| c <= hi);
        for s in start..end {
            if (sorted[s] - p).length_squared() <= eps2 && !f(keys[s].1 as usize) {
                return;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn brute_core(points: &[DVec2], eps: f64, min_samples: usize) -> Vec<bool> {
        points
            .iter()
            .map(|p| points.iter().filter(|q| (**q - *p).length() <= eps).count() >= min_samples)
            .collect()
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
    fn non_finite_points_are_noise() {
        let pts = [DVec2::new(f64::NAN, 0.0), DVec2::ZERO, DVec2::new(f64::INFINITY, 1.0)];
        let mut db = Dbscan::new(0.5, 1);
        db.run(&pts);
        assert_eq!(db.labels(), &[NOISE, 0, NOISE]);
    }

    #[test]
    fn grid_core_flags_match_brute_force() {
        // A deterministic scatter straddling cell boundaries and negative coordinates.
        let pts: Vec<DVec2> = (0..400)
            .map(|i| {
                let t = i as f64;
                DVec2::new((t * 0.618_034).fract() * 6.0 - 3.0, (t * 0.414_214).fract() * 6.0 - 3.0)
            })
            .collect();
        let mut db = Dbscan::new(0.4, 6);
        db.run(&pts);
        let brute = brute_core(&pts, 0.4, 6);
        assert_eq!(db.core, brute);
        // Every core point is clustered; every noise point is not core.
        for (l, c) in db.labels().iter().zip(&brute) {
            assert!(!c || *l != NOISE);
        }
    }
}
