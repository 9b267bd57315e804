//! The MPC's prediction model (§4): the shared RK4 unicycle of
//! [`fonav_shared_types::kinematics`] (the simulator's base steps with the same function), and
//! its Jacobians for linearising plans.

use fonav_shared_types::kinematics::rk4_step;
use fonav_shared_types::{Command, Pose};

/// ∂step/∂s (3×3, row-major over [x, y, θ]) and ∂step/∂u (3×2) at (s, u), by the chain rule
/// through the stages.
pub fn jacobians(s: Pose, u: Command, ts: f64) -> ([[f64; 3]; 3], [[f64; 2]; 3]) {
    // f depends on θ alone and θ at stage i is exactly θ + c_i·ts·ω, so
    // x' = x + ts/6 Σ w_i v cos θ_i (likewise y) and θ' = θ + ts·ω differentiate in closed form.
    let stages = [(0.0, 1.0), (0.5, 2.0), (0.5, 2.0), (1.0, 1.0)];
    let mut a = [[0.0; 3]; 3];
    let mut b = [[0.0; 2]; 3];
    a[0][0] = 1.0;
    a[1][1] = 1.0;
    a[2][2] = 1.0;
    b[2][1] = ts;
    for (c, w) in stages {
        let th = s.theta + c * ts * u.omega;
        let (sn, cs) = th.sin_cos();
        let g = ts / 6.0 * w;
        // ∂(v cos θ_i)/∂θ = −v sin θ_i · 1 ; ∂/∂ω = −v sin θ_i · c·ts ; ∂/∂v = cos θ_i.
        a[0][2] += g * (-u.v * sn);
        a[1][2] += g * (u.v * cs);
        b[0][0] += g * cs;
        b[1][0] += g * sn;
        b[0][1] += g * (-u.v * sn * c * ts);
        b[1][1] += g * (u.v * cs * c * ts);
    }
    (a, b)
}

/// Rolls `u` out from `s0`: states 0..=N into `out` (`out[0] = s0`).
pub fn rollout(s0: Pose, u: &[Command], ts: f64, out: &mut Vec<Pose>) {
    out.clear();
    out.push(s0);
    let mut s = s0;
    for &c in u {
        s = rk4_step(s, c, ts);
        out.push(s);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    #[allow(clippy::needless_range_loop)] // matrix indices read clearer than iterators here
    fn jacobians_match_finite_differences() {
        let s = Pose::new(1.0, -2.0, 0.7);
        let u = Command::new(1.1, 0.4);
        let ts = 0.2;
        let (a, b) = jacobians(s, u, ts);
        let h = 1e-6;
        let moved = |j: usize, by: f64| {
            let mut v = s.to_array();
            v[j] += by;
            rk4_step(Pose::new(v[0], v[1], v[2]), u, ts).to_array()
        };
        for j in 0..3 {
            let (p, m) = (moved(j, h), moved(j, -h));
            for i in 0..3 {
                let fd = (p[i] - m[i]) / (2.0 * h);
                assert!(
                    (a[i][j] - fd).abs() < 1e-8,
                    "A[{i}][{j}] {} vs {fd}",
                    a[i][j]
                );
            }
        }
        for j in 0..2 {
            let d = |sign: f64| {
                let mut c = u;
                if j == 0 {
                    c.v += sign * h;
                } else {
                    c.omega += sign * h;
                }
                rk4_step(s, c, ts).to_array()
            };
            let (p, m) = (d(1.0), d(-1.0));
            for i in 0..3 {
                let fd = (p[i] - m[i]) / (2.0 * h);
                assert!(
                    (b[i][j] - fd).abs() < 1e-8,
                    "B[{i}][{j}] {} vs {fd}",
                    b[i][j]
                );
            }
        }
    }
}
