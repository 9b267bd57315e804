//! Obstacle rows in a fixed number of slots per step, so that the QP keeps its sparsity pattern
//! while half-planes beyond the trust region come and go between SCP iterations and ticks (a new
//! pattern costs a new Clarabel solver, see [`crate::qp`]); the slots a QP leaves empty hold
//! inactive rows.
//!
//! Every step of a band has as many slots as the band's busiest step: the critical steps
//! 1..=N_crit (people now, their constant-velocity discs, the fleet's critical distance) and the
//! rest. As the robot drives, the world slides through the steps, so a step's rows change from
//! tick to tick while its band's most do not: per-step slots built a solver in 42 of 60 ticks of
//! `tests/alloc.rs`'s aisle, per-band in 8, at the same mean solve time on S1–S3.

/// Ticks over which a band's most rows are remembered.
const WINDOW: usize = 10;
/// Idle slots (all steps together) worth a new solver: shrinking only past this kept the
/// solvers built per tick on S1–S3 (`mpc-vs-panoc`) at 0.1, growing at once when short.
const SHRINK_AT: usize = 16;

/// Slots per step k = 1..=N, by band.
#[derive(Debug, Default)]
pub struct Slots {
    /// Steps 1..=n_crit are the critical band.
    n_crit: usize,
    /// Slots per step of each band: critical, then the rest.
    cap: [usize; 2],
    /// Rows each step has in the QP being built (index 0 unused).
    used: Vec<usize>,
    /// The most rows of a step of each band, in each of the last ticks.
    history: [[usize; 2]; WINDOW],
    /// The row of `history` this tick writes.
    tick: usize,
}

impl Slots {
    /// Starts a tick of horizon `n` with `n_crit` critical steps, shrinking the slots if
    /// enough have stood idle over the window.
    pub fn new_tick(&mut self, n: usize, n_crit: usize) {
        if self.used.len() != n + 1 || self.n_crit != n_crit.min(n) {
            *self = Self {
                n_crit: n_crit.min(n),
                used: vec![0; n + 1],
                ..Self::default()
            };
        }
        let steps = [self.n_crit, n - self.n_crit];
        let needed = |b: usize| self.history.iter().map(|h| h[b]).max().unwrap_or(0);
        let idle: usize = (0..2).map(|b| steps[b] * (self.cap[b] - needed(b))).sum();
        if idle > SHRINK_AT {
            self.cap = [needed(0), needed(1)];
        }
        self.tick = (self.tick + 1) % WINDOW;
        self.history[self.tick] = [0, 0];
    }

    /// Starts a QP: no rows yet.
    pub fn new_qp(&mut self) {
        self.used.fill(0);
    }

    /// Counts one row of step k.
    pub fn take(&mut self, k: usize) {
        self.used[k] += 1;
    }

    /// Fits the slots to the rows counted: a band short of slots grows.
    pub fn fit(&mut self) {
        let split = self.n_crit + 1;
        let most = [&self.used[1..split], &self.used[split..]]
            .map(|steps| steps.iter().copied().max().unwrap_or(0));
        let seen = &mut self.history[self.tick];
        for (b, most) in most.into_iter().enumerate() {
            seen[b] = seen[b].max(most);
            self.cap[b] = self.cap[b].max(most);
        }
    }

    /// The empty slots step k leaves once its rows are in.
    pub fn empty(&self, k: usize) -> usize {
        self.cap[usize::from(k > self.n_crit)] - self.used[k]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One QP with `rows[k − 1]` rows at step k: the empty slots of each step.
    fn qp(s: &mut Slots, rows: &[usize]) -> Vec<usize> {
        s.new_qp();
        for (k, &r) in rows.iter().enumerate() {
            (0..r).for_each(|_| s.take(k + 1));
        }
        s.fit();
        (1..=rows.len()).map(|k| s.empty(k)).collect()
    }

    #[test]
    fn a_band_has_the_slots_of_its_busiest_step() {
        let mut s = Slots::default();
        // Steps 1–2 critical, 3–4 not.
        s.new_tick(4, 2);
        assert_eq!(qp(&mut s, &[2, 0, 1, 0]), vec![0, 2, 0, 1]);
        // Rows that move to another step of the band fit the same slots.
        assert_eq!(qp(&mut s, &[0, 2, 0, 1]), vec![2, 0, 1, 0]);
        // More grow the band at once.
        assert_eq!(qp(&mut s, &[0, 3, 0, 0]), vec![3, 0, 1, 1]);
    }

    #[test]
    fn slots_shrink_only_when_enough_stand_idle_over_the_window() {
        let mut s = Slots::default();
        s.new_tick(4, 2);
        qp(&mut s, &[1, 0, 1, 0]);
        // A few idle slots are kept however long they stand idle.
        for _ in 0..2 * WINDOW {
            s.new_tick(4, 2);
            assert_eq!(qp(&mut s, &[0, 0, 0, 0]), vec![1, 1, 1, 1]);
        }
        // Past SHRINK_AT idle slots, once the window no longer needs them, they go.
        s.new_tick(4, 2);
        let busy = SHRINK_AT / 2 + 1;
        assert_eq!(qp(&mut s, &[busy, 0, 0, 0]), vec![0, busy, 1, 1]);
        for _ in 0..WINDOW {
            s.new_tick(4, 2);
            assert_eq!(qp(&mut s, &[0, 0, 0, 0]), vec![busy, busy, 1, 1]);
        }
        s.new_tick(4, 2);
        assert_eq!(qp(&mut s, &[0, 0, 0, 0]), vec![0, 0, 0, 0]);
    }
}
