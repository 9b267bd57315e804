//! The spatial index behind [`Dbscan`](super::Dbscan): points bucketed into square cells, cells
//! sorted, and for each cell the list of cells that can hold its neighbours.

use glam::DVec2;

/// Marks an input point that the grid does not hold.
pub(super) const UNSET: u32 = u32::MAX;

/// One occupied grid cell: its points are `sorted[start..end]`.
#[derive(Debug, Clone, Copy)]
pub(super) struct Cell {
    key: u64,
    /// Tight bounding box of the cell's points: prunes whole cells that are clearly in or out
    /// of reach much better than the cell's own square when samples are clumped.
    pub(super) min: DVec2,
    pub(super) max: DVec2,
    start: u32,
    end: u32,
}

impl Cell {
    /// Positions of the cell's points in [`Grid::sorted`].
    pub(super) fn range(self) -> std::ops::Range<usize> {
        self.start as usize..self.end as usize
    }
}

/// Points bucketed into cells of side `side`; every buffer is reused across builds.
#[derive(Debug, Clone)]
pub(super) struct Grid {
    side: f64,
    /// `(cell key, input index)` of the held points, sorted: each cell is one run.
    keys: Vec<(u64, u32)>,
    /// Unsorted `keys` and a histogram, for the counting sort.
    raw: Vec<(u64, u32)>,
    histogram: Vec<u32>,
    /// The points in `keys` order: scanning a cell walks memory linearly.
    pub(super) sorted: Vec<DVec2>,
    /// Cell of each sorted point.
    pub(super) cell_of: Vec<u32>,
    /// Input index → sorted position (`UNSET` for points left out of the grid).
    pub(super) slot_of: Vec<u32>,
    pub(super) cells: Vec<Cell>,
    /// Cells that may hold neighbours of cell `c` (itself included):
    /// `adj[adj_start[c]..adj_start[c + 1]]`.
    adj: Vec<u32>,
    adj_start: Vec<u32>,
}

impl Grid {
    /// An empty grid of cells `side` wide.
    pub(super) fn new(side: f64) -> Self {
        Self {
            side,
            keys: Vec::new(),
            raw: Vec::new(),
            histogram: Vec::new(),
            sorted: Vec::new(),
            cell_of: Vec::new(),
            slot_of: Vec::new(),
            cells: Vec::new(),
            adj: Vec::new(),
            adj_start: Vec::new(),
        }
    }

    /// Input index of the point at sorted position `slot`.
    pub(super) fn input_index(&self, slot: usize) -> usize {
        self.keys[slot].1 as usize
    }

    /// Cells within two cells of cell `c` per axis, `c` included.
    pub(super) fn adjacent(&self, c: usize) -> &[u32] {
        &self.adj[self.adj_start[c] as usize..self.adj_start[c + 1] as usize]
    }

    /// Rebuilds the grid over `points`. Non-finite points, and points so far out that the ±2-cell
    /// neighbourhood would leave i32, are left out.
    pub(super) fn build(&mut self, points: &[DVec2]) {
        self.sort_into_cells(points);
        self.sorted.clear();
        self.cell_of.clear();
        self.cells.clear();
        self.slot_of.clear();
        self.slot_of.resize(points.len(), UNSET);
        for (slot, &(key, i)) in self.keys.iter().enumerate() {
            let p = points[i as usize];
            self.sorted.push(p);
            self.slot_of[i as usize] = slot as u32;
            match self.cells.last_mut() {
                Some(c) if c.key == key => {
                    c.end += 1;
                    (c.min, c.max) = (c.min.min(p), c.max.max(p));
                }
                _ => {
                    let (start, end) = (slot as u32, slot as u32 + 1);
                    self.cells.push(Cell {
                        key,
                        min: p,
                        max: p,
                        start,
                        end,
                    });
                }
            }
            self.cell_of.push(self.cells.len() as u32 - 1);
        }

        // Neighbours are at most 2 cells away per axis (eps < √2 sides); each column of the 5×5
        // block is one contiguous run of the sorted cells. Both ends of that run only move
        // forward as the cells are walked in order, so five pairs of cursors find every run in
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

    /// Fills `keys` with the held points sorted by cell, and by input index within a cell.
    ///
    /// Predicted samples occupy a compact patch of the grid, so a counting sort over the
    /// bounding box of occupied cells is linear; a stray far-away sample could make that box
    /// huge, and then a comparison sort (same order) takes over.
    fn sort_into_cells(&mut self, points: &[DVec2]) {
        let inv = 1.0 / self.side;
        self.raw.clear();
        let (mut lo, mut hi) = ((i32::MAX, i32::MAX), (i32::MIN, i32::MIN));
        for (i, p) in points.iter().enumerate() {
            if let Some((x, y)) = cell_of_point(*p, inv) {
                (lo, hi) = ((lo.0.min(x), lo.1.min(y)), (hi.0.max(x), hi.1.max(y)));
                self.raw.push((pack(x, y), i as u32));
            }
        }
        self.keys.clear();
        if self.raw.is_empty() {
            return;
        }
        let (w, h) = ((hi.0 - lo.0) as u64 + 1, (hi.1 - lo.1) as u64 + 1);
        if w * h > 4 * self.raw.len() as u64 + 1024 {
            self.keys.extend_from_slice(&self.raw);
            self.keys.sort_unstable();
            return;
        }
        // Column-major dense ids follow the same (x, y) order as the packed keys.
        let dense = |key: u64| {
            let (x, y) = unpack(key);
            (x - lo.0) as usize * h as usize + (y - lo.1) as usize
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
}

/// Grid cell of a point, or `None` for a point the grid cannot hold.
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
pub(super) fn box_distances2(p: DVec2, lo: DVec2, hi: DVec2) -> (f64, f64) {
    let near = (lo - p).max(p - hi).max(DVec2::ZERO);
    let far = (p - lo).abs().max((hi - p).abs());
    (near.length_squared(), far.length_squared())
}

/// Squared gap between the bounding boxes of two cells.
pub(super) fn box_gap2(a: Cell, b: Cell) -> f64 {
    (a.min - b.max)
        .max(b.min - a.max)
        .max(DVec2::ZERO)
        .length_squared()
}
