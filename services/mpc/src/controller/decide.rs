//! The MPC near people: one problem per decision (go, pass right, pass left, yield), solved in
//! parallel, the cheapest on the route's own problem followed (see [`crate::decisions`]).

use super::{Mpc, RESEED_SPEED, record, warm_start};
use crate::cost::merit;
use crate::decisions::{self, Candidate, Decision, Job, Scene};
use crate::detour;
use crate::encounter::encounter;
use crate::neighbours::{Lean, Neighbours};
use crate::problem::{Fleet, TickProblem};
use crate::reference::LocalReference;
use fonav_shared_types::{ControlOutput, Observation, Outcome, Plan};
use std::time::Instant;

impl Mpc {
    /// Near people: every decision's problem solved (in parallel), the cheapest followed.
    pub(super) fn decide(
        &mut self,
        obs: &Observation<'_>,
        deadline: Instant,
        standing: &[detour::Standing],
        fleet: Fleet<'_>,
    ) -> ControlOutput {
        let pos = obs.pose.position();
        let Some(free) = self.free.as_ref() else {
            return self.brake(obs.last_command);
        };
        let scene = Scene {
            walkers: &self.neighbours.walkers,
            lane: &self.p.keep_aside,
            free,
            yield_gap: self.p.cfg.yield_gap_m.get(),
            contact: self.p.contact,
            horizon_s: self.p.n as f64 * self.p.ts,
        };
        let mut active = [false; Decision::ALL.len()];
        let mut had = [false; Decision::ALL.len()];
        for (i, d) in Decision::ALL.into_iter().enumerate() {
            let c = &mut self.candidates[i];
            let mut lean = Lean::Right;
            active[i] = decisions::reference_for(
                d,
                &self.local,
                &scene,
                &mut self.lane,
                &mut c.local,
                &mut lean,
            );
            if !active[i] {
                (c.previous, c.outcome) = (None, None);
                continue;
            }
            detour::around_standing(&mut c.local.points, pos, standing, free);
            c.neighbours.clone_from(&self.neighbours);
            c.neighbours.lean = lean;
            // Its own last plan, else the one followed, else steer along its reference.
            let prev = c.previous.as_deref().or(self.previous.as_deref());
            had[i] = prev.is_some();
            let tp = TickProblem {
                s0: obs.pose,
                last: obs.last_command,
                local: &c.local,
                forecast: obs.obstacles,
                statics: &self.statics[..self.near],
                fleet,
                neighbours: &c.neighbours,
            };
            warm_start(prev, &tp, &self.p, &mut c.warm);
        }
        if let Some(rec) = &self.recorder {
            let go = &self.candidates[0];
            let tp = self.problem(obs, &go.local, &go.neighbours, fleet);
            record(rec, self.robot_id, obs, &tp, &go.warm, had[0]);
        }
        // Nearly standing, go is also solved from a fresh start (see `RESEED_SPEED`).
        let reseed = had[0] && obs.last_command.v.abs() < RESEED_SPEED;
        if reseed {
            let (go, f) = (&self.candidates[0], &mut self.fresh);
            f.local.clone_from(&go.local);
            f.neighbours.clone_from(&go.neighbours);
            f.local
                .steer_along(obs.pose, obs.last_command, &self.p, &mut f.warm);
        }
        let statics = &self.statics[..self.near];
        let fresh = reseed.then_some(&mut self.fresh);
        let jobs: Vec<Job<'_>> = self
            .candidates
            .iter_mut()
            .enumerate()
            .filter(|(i, _)| active[*i])
            .chain(fresh.map(|f| (usize::MAX, f)))
            .map(|(i, c)| {
                let Candidate {
                    local,
                    neighbours,
                    warm,
                    work,
                    outcome,
                    ..
                } = c;
                Job {
                    tp: TickProblem {
                        s0: obs.pose,
                        last: obs.last_command,
                        local,
                        forecast: obs.obstacles,
                        statics,
                        fleet,
                        neighbours,
                    },
                    had_previous: had.get(i).copied().unwrap_or(false),
                    warm,
                    work,
                    outcome,
                }
            })
            .collect();
        decisions::solve_all(&self.p, jobs, deadline, self.p.cfg.decision_threads);
        if reseed && self.fresh.outcome.is_some_and(|o| o != Outcome::Brake) {
            let (f, go) = (&mut self.fresh, &mut self.candidates[0]);
            if go.outcome == Some(Outcome::Brake) || f.work.best_merit < go.work.best_merit {
                std::mem::swap(&mut go.work, &mut f.work);
                go.outcome = f.outcome;
            }
        }
        // Judged on the route's own problem (the go candidate's reference and speed), plus how
        // deep each plan runs into where the walkers will be (`mpc.q_encounter`).
        let go = &self.candidates[0];
        let judge = self.problem(obs, &go.local, &go.neighbours, fleet);
        let judged: Vec<(Decision, f64)> = Decision::ALL
            .into_iter()
            .zip(&self.candidates)
            .filter(|(_, c)| c.outcome.is_some_and(|o| o != Outcome::Brake))
            .map(|(d, c)| {
                let m = merit(&self.p, &judge, &c.work.best_u, &c.work.best_x);
                let e = encounter(&self.p, &self.neighbours.walkers, &c.work.best_x);
                (d, m + self.p.cfg.q_encounter * e)
            })
            .collect();
        let chosen = decisions::choose(&judged, self.chosen, self.p.cfg.decision_hysteresis);
        for c in &mut self.candidates {
            match c.outcome {
                Some(o) if o != Outcome::Brake => match &mut c.previous {
                    Some(prev) => prev.clone_from(&c.work.best_u),
                    None => c.previous = Some(c.work.best_u.clone()),
                },
                _ => c.previous = None,
            }
        }
        self.chosen = chosen;
        let Some(d) = chosen else {
            self.previous = None;
            return self.brake(obs.last_command);
        };
        let c = &self.candidates[Decision::ALL.iter().position(|x| *x == d).unwrap_or(0)];
        let outcome = c.outcome.unwrap_or(Outcome::Brake);
        self.previous.clone_from(&c.previous);
        let plan = Plan {
            robot_id: self.robot_id,
            states: c.work.best_x.clone(),
            margin_m: 0.0,
        };
        let mut out = ControlOutput::new(c.work.best_u[0], Some(plan), outcome);
        out.decision = Some(d);
        out
    }

    fn problem<'a>(
        &'a self,
        obs: &'a Observation<'_>,
        local: &'a LocalReference,
        neighbours: &'a Neighbours,
        fleet: Fleet<'a>,
    ) -> TickProblem<'a> {
        TickProblem {
            s0: obs.pose,
            last: obs.last_command,
            local,
            forecast: obs.obstacles,
            statics: &self.statics[..self.near],
            fleet,
            neighbours,
        }
    }
}
