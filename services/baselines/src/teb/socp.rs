//! A small second-order-cone QP on Clarabel: minimise ½zᵀPz + qᵀz subject to rows aᵀz ≤ b and
//! three-row cones e_0(z) ≥ ‖(e_1(z), e_2(z))‖ with e_i affine, built from triplets each step.
//!
//! Every step builds a fresh solver: the band's QP changes its obstacle rows from step to
//! step, and at ~100 variables the set-up is a small part of a solve.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};

/// Triplet buffers of one QP and the solution of the last solve.
#[derive(Debug, Default)]
pub(super) struct Socp {
    n: usize,
    p: Vec<(usize, usize, f64)>,
    q: Vec<f64>,
    /// Inequality rows (row, column, value) and right-hand sides.
    ineq: Vec<(usize, usize, f64)>,
    ineq_b: Vec<f64>,
    /// Cone rows, three per cone, numbered after the inequalities.
    cone: Vec<(usize, usize, f64)>,
    cone_b: Vec<f64>,
    z: Vec<f64>,
}

/// An affine expression Σ aᵢ z_i + c.
pub(super) type Affine<'a> = (&'a [(usize, f64)], f64);

impl Socp {
    /// Empties the problem for `n` variables.
    pub fn reset(&mut self, n: usize) {
        self.n = n;
        self.p.clear();
        self.q.clear();
        self.q.resize(n, 0.0);
        self.ineq.clear();
        self.ineq_b.clear();
        self.cone.clear();
        self.cone_b.clear();
    }

    /// Appends a variable (a slack) and returns its index.
    pub fn new_var(&mut self) -> usize {
        self.n += 1;
        self.q.push(0.0);
        self.n - 1
    }

    /// Adds w·(Σ aᵢ z_i − c)² to the objective; indices must be distinct within `a`.
    pub fn square(&mut self, w: f64, a: &[(usize, f64)], c: f64) {
        for (i, &(ii, ai)) in a.iter().enumerate() {
            self.q[ii] -= 2.0 * w * c * ai;
            for &(jj, aj) in &a[i..] {
                // ½zᵀPz = w(aᵀz)² ⇒ P += 2w·aaᵀ, upper triangle only (a pair i < j once).
                let (r, col) = if ii <= jj { (ii, jj) } else { (jj, ii) };
                self.p.push((r, col, 2.0 * w * ai * aj));
            }
        }
    }

    /// Adds w·z_i to the objective.
    pub fn linear(&mut self, i: usize, w: f64) {
        self.q[i] += w;
    }

    /// Adds the row Σ aᵢ z_i ≤ b.
    pub fn at_most(&mut self, a: &[(usize, f64)], b: f64) {
        let row = self.ineq_b.len();
        self.ineq.extend(a.iter().map(|&(j, v)| (row, j, v)));
        self.ineq_b.push(b);
    }

    /// Adds the cone e_0 ≥ ‖(e_1, e_2)‖.
    pub fn cone3(&mut self, e: [Affine<'_>; 3]) {
        // Clarabel's form: s = b − Az ∈ K, so the row of e = aᵀz + c is (−a, c).
        for (a, c) in e {
            let row = self.cone_b.len();
            self.cone.extend(a.iter().map(|&(j, v)| (row, j, -v)));
            self.cone_b.push(c);
        }
    }

    /// Solves; the primal solution, or `None` if Clarabel did not solve it.
    pub fn solve(&mut self) -> Option<&[f64]> {
        let (n, m_in) = (self.n, self.ineq_b.len());
        let m = m_in + self.cone_b.len();
        let p = csc(n, n, self.p.iter().copied());
        let rows = self.ineq.iter().copied();
        let a = csc(
            m,
            n,
            rows.chain(self.cone.iter().map(|&(r, c, v)| (m_in + r, c, v))),
        );
        let mut b = self.ineq_b.clone();
        b.extend_from_slice(&self.cone_b);
        let mut cones = vec![SupportedConeT::NonnegativeConeT(m_in)];
        cones.extend((0..self.cone_b.len() / 3).map(|_| SupportedConeT::SecondOrderConeT(3)));
        let settings = DefaultSettings {
            verbose: false,
            tol_gap_abs: 1e-6,
            tol_gap_rel: 1e-6,
            tol_feas: 1e-7,
            max_iter: 50,
            // As in the MPC's QPs: refining each KKT solve costs a third of the time here too.
            iterative_refinement_enable: false,
            ..DefaultSettings::default()
        };
        let mut solver = DefaultSolver::new(&p, &self.q, &a, &b, &cones, settings).ok()?;
        solver.solve();
        match solver.solution.status {
            SolverStatus::Solved | SolverStatus::AlmostSolved => {
                self.z.clone_from(&solver.solution.x);
                Some(&self.z)
            }
            _ => None,
        }
    }
}

/// The m×n CSC matrix of `triplets`, repeats added.
fn csc(m: usize, n: usize, triplets: impl Iterator<Item = (usize, usize, f64)>) -> CscMatrix<f64> {
    let mut t: Vec<_> = triplets.collect();
    t.sort_by_key(|&(r, c, _)| (c, r));
    let (mut colptr, mut rowval, mut nzval) = (vec![0; n + 1], Vec::new(), Vec::<f64>::new());
    let mut last = None;
    for (r, c, v) in t {
        if last == Some((r, c)) {
            if let Some(x) = nzval.last_mut() {
                *x += v;
            }
            continue;
        }
        rowval.push(r);
        nzval.push(v);
        colptr[c + 1] += 1;
        last = Some((r, c));
    }
    for c in 0..n {
        colptr[c + 1] += colptr[c];
    }
    CscMatrix::new(m, n, colptr, rowval, nzval)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_cone_bounds_the_distance() {
        // min (x − 3)² + (y − 4)² s.t. ‖(x, y)‖ ≤ 2.5: the point of the disc nearest (3, 4),
        // (1.5, 2).
        let mut s = Socp::default();
        s.reset(2);
        s.square(1.0, &[(0, 1.0)], 3.0);
        s.square(1.0, &[(1, 1.0)], 4.0);
        s.cone3([(&[], 2.5), (&[(0, 1.0)], 0.0), (&[(1, 1.0)], 0.0)]);
        let z = s.solve().expect("solved");
        assert!(
            (z[0] - 1.5).abs() < 1e-5 && (z[1] - 2.0).abs() < 1e-5,
            "{z:?}"
        );
    }

    #[test]
    fn rows_and_linear_terms() {
        // min z0² + z1 s.t. z0 ≥ 1 (−z0 ≤ −1), z1 ≥ −2: (1, −2).
        let mut s = Socp::default();
        s.reset(1);
        s.square(1.0, &[(0, 1.0)], 0.0);
        let z1 = s.new_var();
        s.linear(z1, 1.0);
        s.at_most(&[(0, -1.0)], -1.0);
        s.at_most(&[(z1, -1.0)], 2.0);
        let z = s.solve().expect("solved");
        assert!(
            (z[0] - 1.0).abs() < 1e-5 && (z[1] + 2.0).abs() < 1e-5,
            "{z:?}"
        );
    }
}
