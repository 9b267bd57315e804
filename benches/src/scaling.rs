//! How a tick's cost grows with people and robots (`--bin scaling`): the measured points of the
//! real-time pipeline and of in-process (lockstep) episodes, written as markdown tables, JSON
//! and a PNG.
//!
//! - CPU time of a process tree from `/proc` (the pipeline's processes): [`procs`];
//! - `scaling.png`: [`plot`].

pub mod plot;
pub mod procs;

use serde::Serialize;
use std::collections::BTreeMap;
use std::fmt::Write;

/// One point of the real-time pipeline (`fonav run`) sweep.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PipelinePoint {
    /// People in the scenario.
    pub people: usize,
    /// Robots in the scenario.
    pub robots: usize,
    /// World ticks run.
    pub ticks: u64,
    /// Base ticks without a fresh, held or braking command (all robots).
    pub missed_commands: u64,
    /// Tracks → command at the base, median, ms (every robot's commands together).
    pub t2c_p50_ms: f64,
    /// Tracks → command, 99th percentile, ms.
    pub t2c_p99_ms: f64,
    /// CPU time of every process of the run per tick, ms (steady state: after the warm-up).
    pub cpu_ms_per_tick: f64,
    /// CPU time per tick by process kind (`world`, `predictor`, `grouper`, `mpc`: all robots'
    /// MPCs together, `supervisor`), ms.
    pub cpu_by_process: BTreeMap<String, f64>,
    /// Each stage's p99 as `process/stage` (MPC stages: the worst robot's), ms.
    pub stage_p99_ms: BTreeMap<String, f64>,
    /// Each stage's budget, ms, where it has one.
    pub stage_budget_ms: BTreeMap<String, f64>,
}

/// One point of the in-process (lockstep, `fonav eval`) sweep.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EvalPoint {
    /// People in the scenario.
    pub people: usize,
    /// Robots in the scenario.
    pub robots: usize,
    /// Episodes run.
    pub episodes: u32,
    /// Ticks per episode, mean.
    pub ticks_per_episode: f64,
    /// CPU time of the episode's thread per episode, ms, mean.
    pub cpu_ms_per_episode: f64,
    /// Wall time per episode, ms, mean (one episode at a time).
    pub wall_ms_per_episode: f64,
    /// CPU time per tick, ms (all episodes' CPU over all their ticks).
    pub cpu_ms_per_tick: f64,
    /// Predictor + grouper wall time per tick, mean, ms.
    pub predict_ms_per_tick: f64,
    /// MPC wall time per tick, all robots together, mean, ms.
    pub solve_ms_per_tick: f64,
}

/// A whole sweep.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Report {
    /// The CPU it ran on (`lscpu` model name and the flags that matter).
    pub cpu: String,
    /// The seed of the scenarios and runs.
    pub seed: u64,
    /// Seconds of real time per pipeline point.
    pub duration_s: f64,
    /// Seconds at the start of each pipeline point left out of the CPU figures.
    pub warmup_s: f64,
    /// The pipeline's `fonav run --rt-priority` (0: the normal scheduler).
    pub rt_priority: u8,
    /// The tracks → command budget, ms (`deadlines.tracks_to_command_s`).
    pub budget_ms: f64,
    /// The people axis is swept at this many robots.
    pub people_axis_robots: usize,
    /// The robots axis is swept at this many people.
    pub robots_axis_people: usize,
    /// The pipeline's points.
    pub pipeline: Vec<PipelinePoint>,
    /// The in-process points.
    pub eval: Vec<EvalPoint>,
}

/// Two decimals, or `-` for a value that is not a number.
fn f2(v: f64) -> String {
    if v.is_finite() {
        format!("{v:.2}")
    } else {
        "-".into()
    }
}

impl Report {
    /// The report as markdown: a pipeline table, a table of every stage's p99 by point and an
    /// in-process table.
    pub fn markdown(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(
            s,
            "# Scaling: tracks → command and CPU per tick vs people and robots\n\n\
             CPU: {}. Seed {}; {} s per pipeline point, CPU figures after {} s of warm-up; \
             `fonav run --rt-priority {}`; tracks → command budget {} ms.\n",
            self.cpu, self.seed, self.duration_s, self.warmup_s, self.rt_priority, self.budget_ms
        );
        if !self.pipeline.is_empty() {
            self.pipeline_tables(&mut s);
        }
        if !self.eval.is_empty() {
            let _ = writeln!(
                s,
                "## In-process episodes (lockstep, `fonav eval`'s code, one at a time)\n\n\
                 | people | robots | episodes | ticks/episode | CPU/episode ms | wall/episode ms \
                 | CPU/tick ms | predict+group wall ms/tick | MPC wall ms/tick |\n\
                 |---:|---:|---:|---:|---:|---:|---:|---:|---:|"
            );
            for e in &self.eval {
                let _ = writeln!(
                    s,
                    "| {} | {} | {} | {:.1} | {:.0} | {:.0} | {} | {} | {} |",
                    e.people,
                    e.robots,
                    e.episodes,
                    e.ticks_per_episode,
                    e.cpu_ms_per_episode,
                    e.wall_ms_per_episode,
                    f2(e.cpu_ms_per_tick),
                    f2(e.predict_ms_per_tick),
                    f2(e.solve_ms_per_tick)
                );
            }
        }
        s
    }

    fn pipeline_tables(&self, s: &mut String) {
        let kinds: Vec<&String> = {
            let mut k: Vec<&String> = self
                .pipeline
                .iter()
                .flat_map(|p| p.cpu_by_process.keys())
                .collect();
            k.sort();
            k.dedup();
            k
        };
        let _ = write!(
            s,
            "## Real-time pipeline (`fonav run`: processes over iceoryx2)\n\n\
             | people | robots | ticks | missed | t→c p50 ms | t→c p99 ms | CPU/tick ms |"
        );
        for k in &kinds {
            let _ = write!(s, " {k} ms |");
        }
        let _ = write!(s, "\n|---:|---:|---:|---:|---:|---:|---:|");
        for _ in &kinds {
            s.push_str("---:|");
        }
        s.push('\n');
        for p in &self.pipeline {
            let over = if p.t2c_p99_ms > self.budget_ms {
                " **over**"
            } else {
                ""
            };
            let _ = write!(
                s,
                "| {} | {} | {} | {} | {} | {}{over} | {} |",
                p.people,
                p.robots,
                p.ticks,
                p.missed_commands,
                f2(p.t2c_p50_ms),
                f2(p.t2c_p99_ms),
                f2(p.cpu_ms_per_tick)
            );
            for k in &kinds {
                let v = p.cpu_by_process.get(*k).copied().unwrap_or(f64::NAN);
                let _ = write!(s, " {} |", f2(v));
            }
            s.push('\n');
        }
        let mut stages: Vec<&String> = self
            .pipeline
            .iter()
            .flat_map(|p| p.stage_p99_ms.keys())
            .collect();
        stages.sort();
        stages.dedup();
        let _ = write!(
            s,
            "\n### p99 of each stage, ms (people×robots)\n\n| stage | budget |"
        );
        for p in &self.pipeline {
            let _ = write!(s, " {}×{} |", p.people, p.robots);
        }
        let _ = write!(s, "\n|---|---:|");
        for _ in &self.pipeline {
            s.push_str("---:|");
        }
        s.push('\n');
        for st in stages {
            let budget = self
                .pipeline
                .iter()
                .find_map(|p| p.stage_budget_ms.get(st))
                .map_or_else(|| "-".into(), |b| format!("{b}"));
            let _ = write!(s, "| {st} | {budget} |");
            for p in &self.pipeline {
                let v = p.stage_p99_ms.get(st).copied().unwrap_or(f64::NAN);
                let over = p.stage_budget_ms.get(st).is_some_and(|b| v > *b);
                let _ = write!(s, " {}{} |", f2(v), if over { "*" } else { "" });
            }
            s.push('\n');
        }
        s.push_str("\n`*`: over the stage's budget.\n\n");
    }
}

/// The process kind of a process name: `mpc-3` → `mpc`, `world` → `world`.
pub fn process_kind(name: &str) -> &str {
    match name.rsplit_once('-') {
        Some((kind, n)) if !n.is_empty() && n.bytes().all(|b| b.is_ascii_digit()) => kind,
        _ => name,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn point(people: usize, robots: usize, p99: f64) -> PipelinePoint {
        PipelinePoint {
            people,
            robots,
            ticks: 100,
            missed_commands: 0,
            t2c_p50_ms: 10.0,
            t2c_p99_ms: p99,
            cpu_ms_per_tick: 40.5,
            cpu_by_process: BTreeMap::from([("mpc".into(), 12.25), ("world".into(), 3.0)]),
            stage_p99_ms: BTreeMap::from([("predictor/hop_tracks".into(), 1.5)]),
            stage_budget_ms: BTreeMap::from([("predictor/hop_tracks".into(), 1.0)]),
        }
    }

    pub(super) fn report() -> Report {
        Report {
            cpu: "test CPU".into(),
            seed: 1,
            duration_s: 20.0,
            warmup_s: 4.0,
            rt_priority: 10,
            budget_ms: 30.0,
            people_axis_robots: 1,
            robots_axis_people: 4,
            pipeline: vec![point(1, 1, 12.0), point(4, 2, 31.0)],
            eval: vec![EvalPoint {
                people: 1,
                robots: 1,
                episodes: 2,
                ticks_per_episode: 150.0,
                cpu_ms_per_episode: 1500.0,
                wall_ms_per_episode: 1600.0,
                cpu_ms_per_tick: 10.0,
                predict_ms_per_tick: 4.0,
                solve_ms_per_tick: 5.0,
            }],
        }
    }

    #[test]
    fn markdown_has_a_row_per_point_and_flags_what_is_over_budget() {
        let md = report().markdown();
        assert!(md.contains("CPU: test CPU."), "{md}");
        // Columns: people, robots, ticks, missed, p50, p99, CPU/tick, then mpc and world.
        assert!(
            md.contains("| 1 | 1 | 100 | 0 | 10.00 | 12.00 | 40.50 | 12.25 | 3.00 |"),
            "{md}"
        );
        assert!(md.contains("| 31.00 **over** |"), "{md}");
        // The stage table: the 1.5 ms hop is over its 1 ms budget at both points.
        assert!(
            md.contains("| predictor/hop_tracks | 1 | 1.50* | 1.50* |"),
            "{md}"
        );
        assert!(
            md.contains("| 1 | 1 | 2 | 150.0 | 1500 | 1600 | 10.00 | 4.00 | 5.00 |"),
            "{md}"
        );
    }

    #[test]
    fn instance_numbers_are_stripped_from_process_names() {
        assert_eq!(process_kind("mpc-3"), "mpc");
        assert_eq!(process_kind("mpc-12"), "mpc");
        assert_eq!(process_kind("world"), "world");
        assert_eq!(process_kind("tick-"), "tick-");
    }
}
