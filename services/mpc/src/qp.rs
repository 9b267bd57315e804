//! A small QP assembler over Clarabel: minimise ½zᵀPz + qᵀz subject to equality rows and
//! inequality rows (`aᵀz ≤ b`), built from triplets each SCP iteration. The triplet buffers are
//! kept between ticks, so building a QP allocates nothing once warm; solving it does. Each solve
//! converts to CSC and sets up a fresh Clarabel solver (about 130 allocations per QP, measured
//! with a counting allocator). Clarabel's `update_*` calls would avoid that only for an unchanged
//! sparsity pattern, and ours changes between SCP iterations: half-planes beyond the trust region
//! are pruned, and zero Jacobian entries are left out.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};

/// Triplet buffers for one QP.
#[derive(Debug, Default)]
pub struct Qp {
    n: usize,
    p: Vec<(usize, usize, f64)>,
    q: Vec<f64>,
    eq: Vec<(usize, usize, f64)>,
    eq_b: Vec<f64>,
    ineq: Vec<(usize, usize, f64)>,
    ineq_b: Vec<f64>,
}

/// What a solve returned.
#[derive(Debug, Clone, PartialEq)]
pub struct QpResult {
    /// Primal solution.
    pub z: Vec<f64>,
    /// Clarabel's status.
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

    /// Appends a fresh variable (a slack) and returns its index.
    pub fn new_var(&mut self) -> usize {
        self.n += 1;
        self.q.push(0.0);
        self.n - 1
    }

    /// Adds w·(Σ aᵢ z_i − c)² to the objective.
    pub fn square(&mut self, w: f64, a: &[(usize, f64)], c: f64) {
        if w == 0.0 {
            return;
        }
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

    /// Solves with Clarabel under `time_limit` seconds and tolerance `tol`.
    pub fn solve(&self, time_limit: f64, tol: f64) -> Option<QpResult> {
        let n = self.n;
        let (m_eq, m_in) = (self.eq_b.len(), self.ineq_b.len());
        let (pi, pj, pv) = unzip3(&self.p);
        let p = CscMatrix::new_from_triplets(n, n, pi, pj, pv);
        let mut ai = Vec::with_capacity(self.eq.len() + self.ineq.len());
        let mut aj = Vec::with_capacity(ai.capacity());
        let mut av = Vec::with_capacity(ai.capacity());
        for &(r, c, v) in &self.eq {
            ai.push(r);
            aj.push(c);
            av.push(v);
        }
        for &(r, c, v) in &self.ineq {
            ai.push(m_eq + r);
            aj.push(c);
            av.push(v);
        }
        let a = CscMatrix::new_from_triplets(m_eq + m_in, n, ai, aj, av);
        let mut b = self.eq_b.clone();
        b.extend_from_slice(&self.ineq_b);
        let cones = [
            SupportedConeT::ZeroConeT(m_eq),
            SupportedConeT::NonnegativeConeT(m_in),
        ];
        let settings = DefaultSettings {
            verbose: false,
            time_limit: time_limit.max(1e-4),
            tol_gap_abs: tol,
            tol_gap_rel: tol,
            tol_feas: tol,
            max_iter: 50,
            ..DefaultSettings::default()
        };
        let mut solver = DefaultSolver::new(&p, &self.q, &a, &b, &cones, settings).ok()?;
        solver.solve();
        Some(QpResult {
            z: solver.solution.x.clone(),
            status: solver.solution.status,
        })
    }
}

fn unzip3(t: &[(usize, usize, f64)]) -> (Vec<usize>, Vec<usize>, Vec<f64>) {
    let mut i = Vec::with_capacity(t.len());
    let mut j = Vec::with_capacity(t.len());
    let mut v = Vec::with_capacity(t.len());
    for &(a, b, c) in t {
        i.push(a);
        j.push(b);
        v.push(c);
    }
    (i, j, v)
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
}
