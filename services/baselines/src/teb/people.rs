//! The people's rows: each person at constant velocity must be at least the clearance R from
//! the band at every pose and at every interval's midpoint, each at the time the band gets
//! there, t = Σ ΔT_i (a crossing person can be waited for as well as swerved round).

use super::Person;
use super::TebParams;
use super::band::{Band, dt_var};
use glam::DVec2;

/// A point of the band where the people are checked: p = Σ w·p_pose at t = Σ_{i<upto} ΔT_i
/// (+ ½ΔT_half at a midpoint).
struct Sample {
    q: DVec2,
    t: f64,
    tangent: DVec2,
    pos: [(usize, f64); 2],
    upto: usize,
    half: Option<usize>,
}

/// Every person's row at every pose (1…M) and interval midpoint: `sink(∂g/∂z, g, need)`.
pub(super) fn rows(
    band: &Band,
    people: &[Person],
    p: &TebParams,
    jac: &mut Vec<(usize, f64)>,
    sink: &mut impl FnMut(&[(usize, f64)], f64, f64),
) {
    if people.is_empty() {
        return;
    }
    let m = band.intervals();
    let mut t = 0.0;
    for k in 0..m {
        let (a, b, dt) = (band.poses[k], band.poses[k + 1], band.dt[k]);
        let dir = (b.position() - a.position())
            .try_normalize()
            .unwrap_or(DVec2::new(a.theta.cos(), a.theta.sin()));
        let mid = Sample {
            q: a.position().lerp(b.position(), 0.5),
            t: t + 0.5 * dt,
            tangent: dir,
            pos: [(k, 0.5), (k + 1, 0.5)],
            upto: k,
            half: Some(k),
        };
        t += dt;
        let pose = Sample {
            q: b.position(),
            t,
            tangent: tangent_at(band, k + 1),
            pos: [(k + 1, 1.0), (0, 0.0)],
            upto: k + 1,
            half: None,
        };
        for s in [mid, pose] {
            for person in people {
                row(&s, person, p, m, jac, sink);
            }
        }
    }
}

/// One person's row at one sample: g = ‖p − c − u·t‖ ≥ R, linearised.
fn row(
    s: &Sample,
    person: &Person,
    p: &TebParams,
    m: usize,
    j: &mut Vec<(usize, f64)>,
    sink: &mut impl FnMut(&[(usize, f64)], f64, f64),
) {
    let d = s.q - person.at(s.t);
    let dist = d.length();
    let r = p.person_clearance_m;
    if dist >= r + p.cutoff_m {
        return;
    }
    // Abreast of someone (|along| < R) the gap is lateral, |lat| ≥ √(R² − along²) (the same
    // circle), pushed sideways: a radial normal there would push the pose along the band, into
    // its neighbours, and never round the person. Exactly on the line they are passed on the
    // right, as the MPC leans.
    let (along, lat) = (d.dot(s.tangent), d.dot(s.tangent.perp()));
    let (n, g, need) = if along.abs() < r {
        let side = if lat.abs() > 1e-3 { lat.signum() } else { -1.0 };
        let need = (r * r - along * along).sqrt();
        (side * s.tangent.perp(), lat.abs(), need)
    } else {
        (d / dist, dist, r)
    };
    j.clear();
    for &(k, w) in &s.pos {
        // Pose 0 (the robot) is fixed; the unused slot has weight 0.
        if k > 0 && w != 0.0 {
            j.push((3 * (k - 1), w * n.x));
            j.push((3 * (k - 1) + 1, w * n.y));
        }
    }
    // ∂g/∂ΔT_i = −n·u for every interval before the sample (half of the one it is in).
    let dn = -n.dot(person.velocity);
    j.extend((0..s.upto).map(|i| (dt_var(m, i), dn)));
    if let Some(k) = s.half {
        j.push((dt_var(m, k), 0.5 * dn));
    }
    sink(j, g, need);
}

/// The band's unit direction at pose k (from pose k − 1 to k + 1; the heading where they meet).
fn tangent_at(band: &Band, k: usize) -> DVec2 {
    let a = band.poses[k.saturating_sub(1)].position();
    let b = band.poses[(k + 1).min(band.intervals())].position();
    let theta = band.poses[k].theta;
    (b - a)
        .try_normalize()
        .unwrap_or(DVec2::new(theta.cos(), theta.sin()))
}
