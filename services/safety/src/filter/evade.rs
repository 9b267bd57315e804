//! Evasion (`safety.evade`): a passively safe robot can still be walked into. When the robot
//! has no plan to follow (the controller brakes, or the filter replaced its command) and
//! someone walking on at constant velocity would reach it, braking and standing, within the
//! horizon, the command becomes the first tick of the motion primitive (a speed and turn rate
//! held, then braking) that keeps clear of everyone longest.

use super::{CLOSING, SafetyFilter, off_free, within};
use crate::bodies::Body;
use crate::path::{SUBSTEPS, Steer};
use fonav_shared_types::kinematics::rk4_step;
use fonav_shared_types::{Command, Observation, Pose};
use glam::DVec2;

/// Target speeds, as fractions of v_min (negative) and v_max (positive).
const SPEEDS: [f64; 5] = [-1.0, 0.0, 1.0 / 3.0, 2.0 / 3.0, 1.0];
/// Target turn rates, as fractions of ω_max.
const TURNS: [f64; 5] = [-1.0, -0.5, 0.0, 0.5, 1.0];
/// How long a primitive holds its target before it brakes, as fractions of the horizon.
const HOLDS: [f64; 3] = [1.0 / 3.0, 2.0 / 3.0, 1.0];
/// The primitives in the grid.
const PRIMITIVES: usize = SPEEDS.len() * TURNS.len() * HOLDS.len();
/// Clearance beyond this counts the same: further out, nearness to the proposal decides, m.
const ENOUGH: f64 = 0.3;
/// Clearances within this of each other count as equal, m.
const CLEARANCE_STEP: f64 = 0.05;

/// How a motion fares against everyone's constant-velocity disc, gathered sample by sample.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Fate {
    /// The first moment someone's disc reaches the robot, s (`None`: clear to the horizon).
    contact: Option<f64>,
    /// The least gap between the robot's centre and a disc's edge before then, m.
    clearance: f64,
}

/// A speed and turn rate held for `hold` s, then braking with the turn straightened.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Primitive {
    v: f64,
    omega: f64,
    hold: f64,
}

/// The evasion's buffers, kept between ticks.
#[derive(Debug, Clone, Default)]
pub(super) struct Evasion {
    /// Everyone as a constant-velocity disc (no growth), the evasion margin beyond the radii.
    bodies: Vec<Body>,
    /// Indices of the grown obstacles within the horizon's reach.
    near: Vec<usize>,
    /// The primitive sent last tick: kept while it stays clear (no dithering).
    kept: Option<usize>,
}

impl SafetyFilter {
    /// The evasive command replacing `sent` (the passive filter's answer, which the robot
    /// brakes after), or `None` to send `sent`.
    pub(super) fn evade(
        &mut self,
        obs: &Observation<'_>,
        sent: Command,
        sent_safe: bool,
    ) -> Option<Command> {
        let (s0, last) = (obs.pose, obs.last_command);
        self.evasion_bodies();
        let Some(hit) = self.braking_fate(s0, sent).contact else {
            self.evasion.kept = None;
            return None;
        };
        self.evasion_walls(s0.position(), last);
        if let Some(k) = self.evasion.kept {
            let m = self.primitive(k);
            if self
                .primitive_fate(s0, last, m)
                .is_some_and(|f| f.contact.is_none())
                && let Some(u) = self.admissible(s0, last, m, sent_safe)
            {
                return (u != sent).then_some(u);
            }
        }
        let (l, ts) = (&self.p.limits, self.p.ts);
        let (dv, dw) = ((l.v_max - l.v_min).max(1e-6), (2.0 * l.omega_max).max(1e-6));
        let mut best: Option<((i64, i64, f64), usize, Command)> = None;
        for i in 0..PRIMITIVES {
            let m = self.primitive(i);
            let Some(f) = self.primitive_fate(s0, last, m) else {
                continue;
            };
            // Clear longest, then with the most clearance (up to enough), then nearest the
            // proposal and shortest.
            let lasts = f.contact.map_or(i64::MAX, |t| (t / ts).floor() as i64);
            let room = (f.clearance.min(ENOUGH) / CLEARANCE_STEP).floor() as i64;
            let near = ((m.v - sent.v) / dv).powi(2)
                + ((m.omega - sent.omega) / dw).powi(2)
                + 0.01 * m.hold / self.p.evade_horizon;
            let key = (lasts, room, -near);
            if best.as_ref().is_some_and(|(b, _, _)| key <= *b) {
                continue;
            }
            if let Some(u) = self.admissible(s0, last, m, sent_safe) {
                best = Some((key, i, u));
            }
        }
        // Only a primitive clear for longer than the fallback is worth it.
        match best {
            Some((key, i, u)) if key.0 > (hit / ts).floor() as i64 => {
                self.evasion.kept = Some(i);
                (u != sent).then_some(u)
            }
            _ => {
                self.evasion.kept = None;
                None
            }
        }
    }

    /// Drops the primitive kept from earlier ticks.
    pub(super) fn evasion_off(&mut self) {
        self.evasion.kept = None;
    }

    /// The filter's bodies as constant-velocity discs: no growth, and the evasion margin in
    /// place of the filter's.
    fn evasion_bodies(&mut self) {
        let (p, e) = (&self.p, &mut self.evasion);
        e.bodies.clear();
        e.bodies.extend(self.bodies.iter().map(|b| Body {
            radius: b.radius - p.margin + p.evade_margin,
            growth: 0.0,
            ..*b
        }));
    }

    /// The walls within the horizon's reach (only once the fallback is threatened).
    fn evasion_walls(&mut self, pos: DVec2, last: Command) {
        let (p, e) = (&self.p, &mut self.evasion);
        e.near.clear();
        if let Some(walls) = &self.walls {
            let reach = (last.v.abs() + p.limits.v_max) * p.evade_horizon;
            within(walls, pos, reach, &mut e.near);
        }
    }

    /// Primitive `i` of the grid across the robot's speed and turn limits.
    fn primitive(&self, i: usize) -> Primitive {
        let l = &self.p.limits;
        let (h, rest) = (i % HOLDS.len(), i / HOLDS.len());
        let (w, s) = (rest % TURNS.len(), rest / TURNS.len());
        let s = SPEEDS[s];
        Primitive {
            v: if s < 0.0 { -s * l.v_min } else { s * l.v_max },
            omega: TURNS[w] * l.omega_max,
            hold: HOLDS[h] * self.p.evade_horizon,
        }
    }

    /// The first tick of `m` if it is passively safe (or nothing sent is), else `None`.
    fn admissible(
        &mut self,
        s0: Pose,
        last: Command,
        m: Primitive,
        sent_safe: bool,
    ) -> Option<Command> {
        let u = self
            .p
            .limits
            .clamp(Command::new(m.v, m.omega), last, self.p.ts);
        (!sent_safe || self.assess(s0, u).is_safe()).then_some(u)
    }

    /// How `sent` followed by braking fares, the robot standing where it stops after it.
    fn braking_fate(&mut self, s0: Pose, sent: Command) -> Fate {
        self.path.fill(&self.p, s0, sent, Steer::Hold);
        let dt = self.p.ts / SUBSTEPS as f64;
        let steps = (self.p.evade_horizon / dt).round() as usize;
        let stop = self.path.stop().unwrap_or(s0.position());
        let path = &self.path.samples;
        self.fate((1..=steps).map(|i| {
            let at = path.get(i - 1).map_or(stop, |s| s.position);
            (i as f64 * dt, at)
        }))
    }

    /// How `m` from `s0` fares; `None` if it runs into a wall before it meets anyone.
    fn primitive_fate(&self, s0: Pose, last: Command, m: Primitive) -> Option<Fate> {
        let (l, ts) = (&self.p.limits, self.p.ts);
        let dt = ts / SUBSTEPS as f64;
        let ticks = (self.p.evade_horizon / ts).ceil() as usize;
        let (mut pose, mut cmd) = (s0, last);
        let mut fate = Fate::default();
        for k in 0..ticks {
            let target = if k as f64 * ts < m.hold {
                Command::new(m.v, m.omega)
            } else {
                Command::new(0.0, 0.0)
            };
            cmd = l.clamp(target, cmd, ts);
            for j in 1..=SUBSTEPS {
                pose = rk4_step(pose, cmd, dt);
                if cmd.v.abs() > CLOSING && self.in_wall(pose.position()) {
                    return None;
                }
                let t = (k * SUBSTEPS + j) as f64 * dt;
                if fate.meets(&self.evasion.bodies, t, pose.position()) {
                    return Some(fate);
                }
            }
        }
        Some(fate)
    }

    /// Whether the robot's centre at `q` is off the free space (with walls checked at all).
    fn in_wall(&self, q: DVec2) -> bool {
        self.walls
            .as_ref()
            .filter(|_| self.check_walls)
            .is_some_and(|walls| off_free(walls, &self.evasion.near, q))
    }

    /// The fate of a motion given as (time, centre) samples.
    fn fate(&self, samples: impl Iterator<Item = (f64, DVec2)>) -> Fate {
        let mut fate = Fate::default();
        for (t, q) in samples {
            if fate.meets(&self.evasion.bodies, t, q) {
                break;
            }
        }
        fate
    }
}

impl Default for Fate {
    fn default() -> Self {
        Self {
            contact: None,
            clearance: f64::INFINITY,
        }
    }
}

impl Fate {
    /// Takes the robot's centre `q` at `t`; true once someone's disc reaches it.
    fn meets(&mut self, bodies: &[Body], t: f64, q: DVec2) -> bool {
        for b in bodies {
            let (c, r) = b.at(t);
            let gap = c.distance(q) - r;
            if gap < 0.0 {
                self.contact = Some(t);
                return true;
            }
            self.clearance = self.clearance.min(gap);
        }
        false
    }
}
