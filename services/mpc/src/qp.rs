//! A small QP assembler over Clarabel: minimise ½zᵀPz + qᵀz subject to equality rows and
//! inequality rows (`aᵀz ≤ b`), built from triplets each SCP iteration.
//!
//! One Clarabel solver is kept per sparsity pattern: a QP whose triplets name the same
//! (row, column) sequence as the last one only overwrites the solver's values (`update_P`,
//! `update_q`, `update_A`, `update_b`), so once warm a solve sets nothing up and allocates
//! nothing of ours. [`crate::problem`] keeps its pattern fixed for that: explicit zeros stay in,
//! and obstacle rows fill a fixed number of slots per step.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};
use glam::DVec2;
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant};

/// Triplet buffers for one QP, and the solver of the last pattern.
#[derive(Default)]
pub struct Qp {
    n: usize,
    p: Vec<(usize, usize, f64)>,
    q: Vec<f64>,
    eq: Vec<(usize, usize, f64)>,
    eq_b: Vec<f64>,
    ineq: Vec<(usize, usize, f64)>,
    ineq_b: Vec<f64>,
    solver: Option<Kept>,
    builds: usize,
    solves: usize,
}

impl std::fmt::Debug for Qp {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Qp")
            .field("n", &self.n)
            .field("m_eq", &self.eq_b.len())
            .field("m_in", &self.ineq_b.len())
            .field("builds", &self.builds)
            .finish_non_exhaustive()
    }
}

/// A solver with the pattern it was built for: where each triplet lands in the CSC values.
struct Kept {
    solver: DefaultSolver,
    n: usize,
    m_eq: usize,
    tol: f64,
    p_at: Vec<(usize, usize)>,
    a_at: Vec<(usize, usize)>,
    p_slot: Vec<usize>,
    a_slot: Vec<usize>,
    p_val: Vec<f64>,
    a_val: Vec<f64>,
    b: Vec<f64>,
    /// The deadline in ns after `epoch`, read by the termination callback.
    deadline_ns: Arc<AtomicU64>,
    epoch: Instant,
}

/// What a solve returned.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QpResult<'a> {
    /// Primal solution.
    pub z: &'a [f64],
    /// Clarabel's status (a deadline reached reads `MaxTime`).
    pub status: SolverStatus,
}

impl Qp {
    /// Empties the problem for `n` variables.
    pub fn reset(&mut self, n: usize) {
        self.n = n;
        self.p.clear();
        self.q.clear();
        self.q.resize(n, 0.0);
        self.eq.clear();
        self.eq_b.clear();
        self.ineq.clear();
        self.ineq_b.clear();
    }

    /// Solvers built so far (a QP with a new pattern builds one).
    pub fn builds(&self) -> usize {
        self.builds
    }

    /// QPs solved so far.
    pub fn solves(&self) -> usize {
        self.solves
    }

    /// Appends a fresh variable (a slack) and returns its index.
    pub fn new_var(&mut self) -> usize {
        self.n += 1;
        self.q.push(0.0);
        self.n - 1
    }

    /// Adds w·(Σ aᵢ z_i − c)² to the objective (its entries even where w = 0: the pattern).
    pub fn square(&mut self, w: f64, a: &[(usize, f64)], c: f64) {
        for (i, &(ii, ai)) in a.iter().enumerate() {
            self.q[ii] += -2.0 * w * c * ai;
            for &(jj, aj) in &a[i..] {
                // ½zᵀPz = w(aᵀz)² ⇒ P += 2w·aaᵀ; only the upper triangle is stored.
                let (r, col) = if ii <= jj { (ii, jj) } else { (jj, ii) };
                // A pair (i < j) is visited once; the stored upper entry P_ij = 2w·aᵢaⱼ is exactly
                // its share. Indices must be distinct within `a`.
                self.p.push((r, col, 2.0 * w * ai * aj));
            }
        }
    }

    /// Adds w·(p − c)ᵀM(p − c) for p = (z_i, z_j), i < j, M symmetric 2×2: all three of its
    /// entries, whatever M is.
    pub fn quadratic2(&mut self, w: f64, (i, j): (usize, usize), m: [[f64; 2]; 2], c: DVec2) {
        debug_assert!(i < j);
        let mc = [m[0][0] * c.x + m[0][1] * c.y, m[1][0] * c.x + m[1][1] * c.y];
        self.q[i] -= 2.0 * w * mc[0];
        self.q[j] -= 2.0 * w * mc[1];
        self.p.push((i, i, 2.0 * w * m[0][0]));
        self.p.push((i, j, 2.0 * w * m[0][1]));
        self.p.push((j, j, 2.0 * w * m[1][1]));
    }

    /// Adds a linear term w·z_i.
    pub fn linear(&mut self, i: usize, w: f64) {
        self.q[i] += w;
    }

    /// Adds the row Σ aᵢ z_i = b.
    pub fn equal(&mut self, a: &[(usize, f64)], b: f64) {
        let row = self.eq_b.len();
        self.eq.extend(a.iter().map(|&(j, v)| (row, j, v)));
        self.eq_b.push(b);
    }

    /// Adds the row Σ aᵢ z_i ≤ b.
    pub fn at_most(&mut self, a: &[(usize, f64)], b: f64) {
        let row = self.ineq_b.len();
        self.ineq.extend(a.iter().map(|&(j, v)| (row, j, v)));
        self.ineq_b.push(b);
    }

    /// Solves with Clarabel under `time_limit` seconds and tolerance `tol`, reusing the last
    /// solver when the pattern is unchanged.
    pub fn solve(&mut self, time_limit: f64, tol: f64) -> Option<QpResult<'_>> {
        let deadline = Instant::now() + Duration::from_secs_f64(time_limit.max(1e-4));
        self.solve_until(deadline, tol)
    }

    /// Solves with Clarabel, stopping at `deadline` (checked once per interior-point iteration).
    fn solve_until(&mut self, deadline: Instant, tol: f64) -> Option<QpResult<'_>> {
        let fits = self.solver.as_ref().is_some_and(|k| self.fits(k, tol));
        if !(fits && self.update()) {
            self.solver = Some(self.build(tol)?);
            self.builds += 1;
        }
        let k = self.solver.as_mut()?;
        let ns = deadline.saturating_duration_since(k.epoch).as_nanos();
        k.deadline_ns
            .store(u64::try_from(ns).unwrap_or(u64::MAX), Ordering::Relaxed);
        k.solver.solve();
        self.solves += 1;
        let status = match k.solver.solution.status {
            SolverStatus::CallbackTerminated => SolverStatus::MaxTime,
            s => s,
        };
        Some(QpResult {
            z: &k.solver.solution.x,
            status,
        })
    }

    /// Whether this QP has the pattern `k` was built for.
    fn fits(&self, k: &Kept, tol: f64) -> bool {
        let m_eq = self.eq_b.len();
        k.n == self.n
            && k.m_eq == m_eq
            && k.b.len() == m_eq + self.ineq_b.len()
            && k.tol == tol
            && k.p_at.len() == self.p.len()
            && k.a_at.len() == self.eq.len() + self.ineq.len()
            && k.p_at.iter().zip(&self.p).all(|(a, t)| *a == (t.0, t.1))
            && k.a_at
                .iter()
                .zip(self.a_triplets())
                .all(|(a, t)| *a == (t.0, t.1))
    }

    /// Every row of A: equalities first, then inequalities below them.
    fn a_triplets(&self) -> impl Iterator<Item = (usize, usize, f64)> + '_ {
        let m_eq = self.eq_b.len();
        let ineq = self.ineq.iter().map(move |&(r, c, v)| (m_eq + r, c, v));
        self.eq.iter().copied().chain(ineq)
    }

    /// Overwrites the kept solver's data with this QP's values; false if Clarabel refused.
    fn update(&mut self) -> bool {
        let Some(k) = self.solver.as_mut() else {
            return false;
        };
        k.p_val.fill(0.0);
        for (t, &s) in self.p.iter().zip(&k.p_slot) {
            k.p_val[s] += t.2;
        }
        k.a_val.fill(0.0);
        let m_eq = self.eq_b.len();
        let ineq = self.ineq.iter().map(|&(r, c, v)| (m_eq + r, c, v));
        for (t, &s) in self.eq.iter().copied().chain(ineq).zip(&k.a_slot) {
            k.a_val[s] += t.2;
        }
        k.b[..m_eq].copy_from_slice(&self.eq_b);
        k.b[m_eq..].copy_from_slice(&self.ineq_b);
        // The pattern was checked and presolve is off, so Clarabel has no reason to refuse.
        let s = &mut k.solver;
        s.update_P(&k.p_val).is_ok()
            && s.update_q(&self.q).is_ok()
            && s.update_A(&k.a_val).is_ok()
            && s.update_b(&k.b).is_ok()
    }

    /// A solver for this QP's pattern.
    fn build(&self, tol: f64) -> Option<Kept> {
        let (n, m_eq) = (self.n, self.eq_b.len());
        let m = m_eq + self.ineq_b.len();
        let (p, p_slot) = csc(n, n, self.p.iter().copied());
        let (a, a_slot) = csc(m, n, self.a_triplets());
        let mut b = self.eq_b.clone();
        b.extend_from_slice(&self.ineq_b);
        let cones = [
            SupportedConeT::ZeroConeT(m_eq),
            SupportedConeT::NonnegativeConeT(m - m_eq),
        ];
        let settings = DefaultSettings {
            verbose: false,
            tol_gap_abs: tol,
            tol_gap_rel: tol,
            tol_feas: tol,
            max_iter: 50,
            // Data updates need the problem as given: no presolve, no dropped zeros.
            presolve_enable: false,
            input_sparse_dropzeros: false,
            // Refining each KKT solve took a third of the solve time and changed nothing here: on
            // 4934 QPs recorded from S1–S3 the same statuses (all solved) and iterations (7.4).
            iterative_refinement_enable: false,
            ..DefaultSettings::default()
        };
        let mut solver = DefaultSolver::new(&p, &self.q, &a, &b, &cones, settings).ok()?;
        // The deadline changes every solve; Clarabel's time limit is a setting, and replacing
        // the settings allocates, so a callback reads it instead.
        let deadline_ns = Arc::new(AtomicU64::new(u64::MAX));
        let epoch = Instant::now();
        let limit = Arc::clone(&deadline_ns);
        solver.set_termination_callback(move |_| {
            epoch.elapsed().as_nanos() > u128::from(limit.load(Ordering::Relaxed))
        });
        Some(Kept {
            solver,
            n,
            m_eq,
            tol,
            p_at: self.p.iter().map(|t| (t.0, t.1)).collect(),
            a_at: self.a_triplets().map(|t| (t.0, t.1)).collect(),
            p_val: p.nzval.clone(),
            a_val: a.nzval.clone(),
            p_slot,
            a_slot,
            b,
            deadline_ns,
            epoch,
        })
    }
}

/// The m×n CSC matrix of `triplets` (repeats added), and where each triplet landed.
fn csc(
    m: usize,
    n: usize,
    triplets: impl Iterator<Item = (usize, usize, f64)>,
) -> (CscMatrix<f64>, Vec<usize>) {
    let t: Vec<_> = triplets.collect();
    let mut order: Vec<usize> = (0..t.len()).collect();
    order.sort_by_key(|&i| (t[i].1, t[i].0));
    let (mut colptr, mut rowval, mut nzval) = (vec![0; n + 1], Vec::new(), Vec::new());
    let mut slot = vec![0; t.len()];
    let mut last = None;
    for &i in &order {
        let (r, c, v) = t[i];
        if last != Some((r, c)) {
            rowval.push(r);
            nzval.push(0.0);
            colptr[c + 1] += 1;
            last = Some((r, c));
        }
        let s = nzval.len() - 1;
        nzval[s] += v;
        slot[i] = s;
    }
    for c in 0..n {
        colptr[c + 1] += colptr[c];
    }
    (CscMatrix::new(m, n, colptr, rowval, nzval), slot)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn box_constrained_least_squares_by_hand() {
        // min (z0 − 3)² + (z0 + z1 − 1)²  s.t. z0 ≤ 2: z0 = 2, z1 = −1, objective 1.
        let mut qp = Qp::default();
        qp.reset(2);
        qp.square(1.0, &[(0, 1.0)], 3.0);
        qp.square(1.0, &[(0, 1.0), (1, 1.0)], 1.0);
        qp.at_most(&[(0, 1.0)], 2.0);
        let r = qp.solve(1.0, 1e-8).unwrap();
        assert_eq!(r.status, SolverStatus::Solved);
        assert!(
            (r.z[0] - 2.0).abs() < 1e-6 && (r.z[1] + 1.0).abs() < 1e-6,
            "{:?}",
            r.z
        );
    }

    #[test]
    fn quadratic2_is_the_sum_of_its_squares() {
        // 2·((z0 − 1) + (z1 − 2))² with M = [1 1; 1 1], against the same from `square`.
        let (mut a, mut b) = (Qp::default(), Qp::default());
        a.reset(2);
        b.reset(2);
        a.quadratic2(2.0, (0, 1), [[1.0, 1.0], [1.0, 1.0]], DVec2::new(1.0, 2.0));
        b.square(2.0, &[(0, 1.0), (1, 1.0)], 3.0);
        a.at_most(&[(0, 1.0)], 0.0);
        b.at_most(&[(0, 1.0)], 0.0);
        let za = a.solve(1.0, 1e-9).unwrap().z.to_vec();
        let zb = b.solve(1.0, 1e-9).unwrap().z.to_vec();
        assert!((za[0] - zb[0]).abs() < 1e-6 && (za[0] + za[1] - 3.0).abs() < 1e-6);
        assert_eq!(a.q, b.q);
    }

    #[test]
    fn equality_rows_hold() {
        // min z0² + z1² s.t. z0 + z1 = 2: (1, 1).
        let mut qp = Qp::default();
        qp.reset(2);
        qp.square(1.0, &[(0, 1.0)], 0.0);
        qp.square(1.0, &[(1, 1.0)], 0.0);
        qp.equal(&[(0, 1.0), (1, 1.0)], 2.0);
        let r = qp.solve(1.0, 1e-8).unwrap();
        assert!((r.z[0] - 1.0).abs() < 1e-6 && (r.z[1] - 1.0).abs() < 1e-6);
    }

    /// min (z0 − c)² + z1² s.t. z0 + z1 ≤ b, z1 ≥ 0, with an explicit zero in P.
    fn small(qp: &mut Qp, c: f64, b: f64) {
        qp.reset(2);
        qp.square(1.0, &[(0, 1.0)], c);
        qp.square(1.0, &[(1, 1.0)], 0.0);
        qp.square(0.0, &[(0, 1.0), (1, 1.0)], 0.0);
        qp.at_most(&[(0, 1.0), (1, 1.0)], b);
        qp.at_most(&[(1, -1.0)], 0.0);
    }

    #[test]
    fn the_same_pattern_reuses_the_solver_with_the_new_values() {
        let mut qp = Qp::default();
        small(&mut qp, 3.0, 2.0);
        let z0 = qp.solve(1.0, 1e-8).unwrap().z[0];
        assert!((z0 - 2.0).abs() < 1e-6, "{z0}");
        // New values, same pattern: updated, not rebuilt, and the answer moves with them.
        small(&mut qp, 1.0, 5.0);
        let z0 = qp.solve(1.0, 1e-8).unwrap().z[0];
        assert!((z0 - 1.0).abs() < 1e-6, "{z0}");
        assert_eq!(qp.builds(), 1);
        // Another row: a new pattern, a new solver.
        small(&mut qp, 3.0, 5.0);
        qp.at_most(&[(0, 1.0)], 0.5);
        let z0 = qp.solve(1.0, 1e-8).unwrap().z[0];
        assert!((z0 - 0.5).abs() < 1e-6, "{z0}");
        assert_eq!(qp.builds(), 2);
    }

    #[test]
    fn a_deadline_in_the_past_stops_the_solve_as_max_time() {
        let mut qp = Qp::default();
        small(&mut qp, 3.0, 2.0);
        let r = qp.solve_until(Instant::now(), 1e-8).unwrap();
        assert_eq!(r.status, SolverStatus::MaxTime);
        // And the kept solver still solves the next one in full.
        small(&mut qp, 3.0, 2.0);
        assert_eq!(qp.solve(1.0, 1e-8).unwrap().status, SolverStatus::Solved);
        assert_eq!(qp.builds(), 1);
    }
}
