//! The filter: each candidate's braking manoeuvre checked against the bodies and the walls,
//! the command kept if safe, else the nearest safe candidate (see the crate README).

mod evade;

use crate::bodies::{self, Body};
use crate::params::SafetyParams;
use crate::path::{BrakingPath, Sample, Steer};
use fonav_shared_types::{Command, Ellipse, Intervention, Observation, Pose, StaticMap};
use glam::DVec2;

/// A robot moving towards a body's centre faster than this at contact closes on it, m/s.
const CLOSING: f64 = 1e-6;
/// With no safe command, closing speeds within this of each other count as equal, m/s.
const CLOSING_STEP: f64 = 0.05;

/// How one candidate's braking manoeuvre fares.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Assessment {
    /// The first moment the robot would close on a body or touch a wall before it stands, s
    /// (`None`: passively safe).
    pub contact: Option<f64>,
    /// The robot's speed towards what it meets there, m/s.
    pub closing: f64,
}

impl Assessment {
    /// Passively safe: no contact while the robot closes in.
    pub fn is_safe(&self) -> bool {
        self.contact.is_none()
    }

    /// Order among unsafe manoeuvres, smaller better: least closing speed (in steps of
    /// `CLOSING_STEP`), then the latest contact.
    fn rank(&self) -> (f64, f64) {
        (
            (self.closing / CLOSING_STEP).floor(),
            -self.contact.unwrap_or(f64::INFINITY),
        )
    }
}

/// One robot's passive-safety filter (buffers reused between ticks).
#[derive(Debug, Clone)]
pub struct SafetyFilter {
    p: SafetyParams,
    /// The map with obstacles grown by the robot's radius: where its centre may not go.
    walls: Option<StaticMap>,
    /// Indices of the grown obstacles within reach of this tick's manoeuvres.
    near: Vec<usize>,
    check_walls: bool,
    bodies: Vec<Body>,
    touched: Vec<bool>,
    /// The predicted ellipses of steps 1, 2, … (`safety.predictions`), grown by the robot's
    /// radius and the margin, and whether each was touched already.
    predicted: Vec<Vec<Ellipse>>,
    touched_predicted: Vec<Vec<bool>>,
    path: BrakingPath,
    candidates: Vec<Command>,
    evasion: evade::Evasion,
}

impl SafetyFilter {
    /// A filter with these parameters; walls are checked once [`SafetyFilter::reset`] gave a map.
    pub fn new(p: SafetyParams) -> Self {
        Self {
            p,
            walls: None,
            near: Vec::new(),
            check_walls: false,
            bodies: Vec::new(),
            touched: Vec::new(),
            predicted: Vec::new(),
            touched_predicted: Vec::new(),
            path: BrakingPath::default(),
            candidates: Vec::new(),
            evasion: evade::Evasion::default(),
        }
    }

    /// The filter the configuration asks for: `None` when `safety.enabled` is false.
    pub fn from_config(c: &fonav_rt_config::Config) -> Option<Self> {
        c.safety
            .enabled
            .then(|| Self::new(SafetyParams::from_config(c)))
    }

    /// The parameters.
    pub fn params(&self) -> &SafetyParams {
        &self.p
    }

    /// A new episode on `map`.
    pub fn reset(&mut self, map: &StaticMap) {
        // A wall is hit at the robot's radius; the MPC keeps its own (larger) margin, and a
        // filter margin at or beyond it would veto the plans it makes along walls.
        self.walls = Some(map.inflated(self.p.robot_radius));
    }

    /// This tick's command: `proposed` if passively safe, else the nearest safe candidate, else
    /// the candidate that closes in slowest, and of those the gentlest. Then, with
    /// `safety.evade`, unless the robot follows the controller's plan (`planned` and
    /// `proposed` passed), an evasive one if someone walking on would reach it braking and
    /// standing. `me` is the robot's own id in `obs.fleet`.
    pub fn filter(
        &mut self,
        obs: &Observation<'_>,
        me: Option<u32>,
        proposed: Command,
        planned: bool,
    ) -> (Command, Intervention) {
        self.prepare(obs, me);
        let (u, what) = self.passive(obs, proposed);
        // A plan that passes is the controller's way past people (its own constant-velocity
        // discs); second-guessing it made the suites no better (issue 15's notes).
        if !self.p.evade || (planned && what == Intervention::None) {
            self.evasion_off();
            return (u, what);
        }
        let safe = what != Intervention::Unavoidable;
        match self.evade(obs, u, safe) {
            Some(e) => (e, Intervention::Evaded),
            None => (u, what),
        }
    }

    /// The passive-safety part of [`SafetyFilter::filter`], after [`SafetyFilter::prepare`].
    fn passive(&mut self, obs: &Observation<'_>, proposed: Command) -> (Command, Intervention) {
        let (s0, last) = (obs.pose, obs.last_command);
        let clamped = self.p.limits.clamp(proposed, last, self.p.ts);
        if self.assess(s0, clamped).is_safe() {
            return (proposed, Intervention::None);
        }
        self.fill_candidates(last, clamped);
        let (dv, dw) = self.ranges(last);
        let mut nearest: Option<(f64, Command)> = None;
        let mut gentlest: Option<((f64, f64), Command)> = None;
        for i in 0..self.candidates.len() {
            let u = self.candidates[i];
            let a = self.assess(s0, u);
            match a.contact {
                None => {
                    let d =
                        ((u.v - clamped.v) / dv).powi(2) + ((u.omega - clamped.omega) / dw).powi(2);
                    if nearest.is_none_or(|(best, _)| d < best) {
                        nearest = Some((d, u));
                    }
                }
                Some(_) => {
                    let key = a.rank();
                    if gentlest.is_none_or(|(best, _)| key < best) {
                        gentlest = Some((key, u));
                    }
                }
            }
        }
        match (nearest, gentlest) {
            (Some((_, u)), _) => (u, Intervention::Replaced),
            (None, Some((_, u))) => (u, Intervention::Unavoidable),
            // Unreachable: the candidates always include hard braking.
            (None, None) => (
                self.p.limits.brake(last, self.p.ts),
                Intervention::Unavoidable,
            ),
        }
    }

    /// Loads this tick's bodies and the walls within reach of any manoeuvre from `obs`.
    pub fn prepare(&mut self, obs: &Observation<'_>, me: Option<u32>) {
        self.bodies.clear();
        bodies::people(&self.p, obs.people, obs.people_age_s, &mut self.bodies);
        bodies::robots(&self.p, obs.fleet, me, &mut self.bodies);
        let grow = self.p.robot_radius + self.p.margin;
        let slots = if self.p.predictions {
            obs.obstacles.slots.get(1..).unwrap_or(&[])
        } else {
            &[]
        };
        self.predicted.resize_with(slots.len(), Vec::new);
        self.predicted.truncate(slots.len());
        for (mine, slot) in self.predicted.iter_mut().zip(slots) {
            mine.clear();
            mine.extend(slot.iter().map(|e| Ellipse {
                semi_axes: e.semi_axes + DVec2::splat(grow),
                ..*e
            }));
        }
        let pos = obs.pose.position();
        self.near.clear();
        self.check_walls = false;
        if let Some(walls) = &self.walls {
            // Inside already (a margin's worth off a wall): walls would veto every command.
            self.check_walls = walls.is_free(pos);
            let l = &self.p.limits;
            let v = obs.last_command.v.abs() + l.acc_max * self.p.ts;
            let reach = 2.0 * v * self.p.ts + v * v / (2.0 * l.acc_min.abs().min(l.acc_max));
            within(walls, pos, reach, &mut self.near);
        }
    }

    /// `u` from `s0` against the bodies and walls of the last [`SafetyFilter::prepare`]: safe
    /// if braking after it with the turn rate held or released is; else the better of the two.
    pub fn assess(&mut self, s0: Pose, u: Command) -> Assessment {
        let hold = self.assess_braking(s0, u, Steer::Hold);
        if hold.is_safe() {
            return hold;
        }
        let release = self.assess_braking(s0, u, Steer::Release);
        if release.is_safe() || release.rank() < hold.rank() {
            release
        } else {
            hold
        }
    }

    /// One braking manoeuvre of `u` from `s0`.
    pub fn assess_braking(&mut self, s0: Pose, u: Command, steer: Steer) -> Assessment {
        self.path.fill(&self.p, s0, u, steer);
        self.touched.clear();
        self.touched.resize(self.bodies.len(), false);
        self.touched_predicted
            .resize_with(self.predicted.len(), Vec::new);
        for (t, slot) in self.touched_predicted.iter_mut().zip(&self.predicted) {
            t.clear();
            t.resize(slot.len(), false);
        }
        for s in &self.path.samples {
            let speed = s.velocity.length();
            if self.check_walls && speed > CLOSING {
                let walls = self.walls.as_ref().expect("check_walls implies walls");
                if off_free(walls, &self.near, s.position) {
                    return Assessment {
                        contact: Some(s.t),
                        closing: speed,
                    };
                }
            }
            // The predicted ellipses of the step at or after this moment (map-aware turns that
            // a constant velocity misses).
            let k = ((s.t / self.p.ts).ceil() as usize).max(1) - 1;
            if let (Some(slot), Some(touched)) =
                (self.predicted.get(k), self.touched_predicted.get_mut(k))
            {
                for (e, touched) in slot.iter().zip(touched.iter_mut()) {
                    if *touched || !inside(e, s.position) {
                        continue;
                    }
                    *touched = true;
                    if let Some(a) = at_fault(s, e.centre) {
                        return a;
                    }
                }
            }
            for (b, touched) in self.bodies.iter().zip(self.touched.iter_mut()) {
                if *touched {
                    continue;
                }
                let (c, r) = b.at(s.t);
                if c.distance(s.position) > r {
                    continue;
                }
                // The first touch decides: after it the robot is in contact anyway.
                *touched = true;
                if let Some(a) = at_fault(s, c) {
                    return a;
                }
            }
        }
        Assessment {
            contact: None,
            closing: 0.0,
        }
    }

    /// The one-tick reachable speeds and turn rates, as (lo, hi) pairs.
    fn bounds(&self, last: Command) -> ((f64, f64), (f64, f64)) {
        let (l, ts) = (&self.p.limits, self.p.ts);
        let v_lo = (last.v + l.acc_min * ts).clamp(l.v_min, l.v_max);
        let v_hi = (last.v + l.acc_max * ts).clamp(l.v_min, l.v_max);
        let w_lo = (last.omega - l.alpha_max * ts).clamp(-l.omega_max, l.omega_max);
        let w_hi = (last.omega + l.alpha_max * ts).clamp(-l.omega_max, l.omega_max);
        ((v_lo, v_hi), (w_lo, w_hi))
    }

    fn ranges(&self, last: Command) -> (f64, f64) {
        let ((v_lo, v_hi), (w_lo, w_hi)) = self.bounds(last);
        ((v_hi - v_lo).max(1e-6), (w_hi - w_lo).max(1e-6))
    }

    /// The grid across the one-tick box, hard braking with the turn rate held and released.
    fn fill_candidates(&mut self, last: Command, clamped: Command) {
        let ((v_lo, v_hi), (w_lo, w_hi)) = self.bounds(last);
        let spread = |lo: f64, hi: f64, i: usize, n: usize| match n {
            1 => last.omega.clamp(lo, hi),
            _ => lo + (hi - lo) * i as f64 / (n - 1) as f64,
        };
        let (nv, nw) = (self.p.speed_levels, self.p.turn_levels);
        self.candidates.clear();
        for i in 0..nv {
            let v = spread(v_lo, v_hi, i, nv);
            for j in 0..nw {
                self.candidates
                    .push(Command::new(v, spread(w_lo, w_hi, j, nw)));
            }
        }
        // Braking: to the speed nearest zero in reach, turn rate held, then released.
        let v_stop = 0.0f64.clamp(v_lo, v_hi);
        self.candidates
            .push(Command::new(v_stop, last.omega.clamp(w_lo, w_hi)));
        self.candidates.push(self.p.limits.brake(last, self.p.ts));
        self.candidates.push(Command::new(v_stop, clamped.omega));
    }
}

/// Appends the indices of `walls`' obstacles within `reach` of `pos` to `out`.
fn within(walls: &StaticMap, pos: DVec2, reach: f64, out: &mut Vec<usize>) {
    out.extend(
        walls
            .obstacles
            .iter()
            .enumerate()
            .filter(|(_, o)| o.distance(pos) <= reach)
            .map(|(i, _)| i),
    );
}

/// Whether `q` is off the free space of `walls`: outside the boundary or inside one of the
/// obstacles `near` (indices).
fn off_free(walls: &StaticMap, near: &[usize], q: DVec2) -> bool {
    !walls.boundary.contains(q) || near.iter().any(|&i| walls.obstacles[i].contains(q))
}

/// A touch at sample `s` of a body centred at `centre`: at fault (an [`Assessment`] with a
/// contact) if the robot moves towards that centre.
fn at_fault(s: &Sample, centre: DVec2) -> Option<Assessment> {
    let towards = centre - s.position;
    let d = towards.length();
    let closing = if d > 0.0 {
        s.velocity.dot(towards) / d
    } else {
        s.velocity.length()
    };
    (closing > CLOSING).then_some(Assessment {
        contact: Some(s.t),
        closing,
    })
}

/// Whether `q` lies inside (or on) the ellipse `e`.
fn inside(e: &Ellipse, q: DVec2) -> bool {
    let d = DVec2::from_angle(-e.angle).rotate(q - e.centre);
    let (a, b) = (e.semi_axes.x.max(1e-9), e.semi_axes.y.max(1e-9));
    (d.x / a).powi(2) + (d.y / b).powi(2) <= 1.0
}
