//! `--record`: episodes as MCAP files that Foxglove opens with no set-up. Messages are JSON
//! (schema encoding `jsonschema`, message encoding `json`), every entity in frame `map`, and
//! the log time of tick k is k × `timing.tick_s`: simulated time, so a file is a function of
//! (configuration, scenario, seed) like the episode's record.
//!
//! Topics: `/map` (`foxglove.SceneUpdate`, once per episode: walls and obstacles as outlines,
//! each robot's reference route), `/scene` (`foxglove.SceneUpdate`, every tick 0..=ticks: robots
//! with their heading, people and — for an episode watched in-process — each robot's plan and
//! the forecast ellipses its controller saw), `/robot_<i>/cmd` (`fonav.Command`, one per
//! command the robot applied) and, only when asked (wall-clock, so not reproducible),
//! `/latency/predict` and `/latency/robot_<i>` (`fonav.Latency`).

mod foxglove;
pub(crate) mod pipeline;
mod scene;
mod schemas;

use fonav_rt_config::Config;
use fonav_shared_types::{Ellipse, Plan, RobotTask};
use fonav_sim::{EpisodeRecord, EpisodeTiming, Frame, Scenario};
use foxglove::{CommandMsg, LatencyMsg, Time};
use mcap::records::{MessageHeader, Metadata};
use std::collections::BTreeMap;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// Why a recording could not be written; each names the file.
#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    /// The file could not be created or written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The recording.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// The MCAP writer failed.
    #[error("{}: writing MCAP: {source}", path.display())]
    Mcap {
        /// The recording.
        path: PathBuf,
        /// The writer's error.
        source: Box<mcap::McapError>,
    },
}

/// What the controllers saw and answered in one tick of an episode watched in-process.
#[derive(Debug, Clone, Default, PartialEq)]
pub(crate) struct Seen {
    /// The plans the controllers returned.
    pub(crate) plans: Vec<Plan>,
    /// The forecast they planned around (slot 0: the people now).
    pub(crate) forecast: Vec<Vec<Ellipse>>,
}

/// An observer for `run_episode` that keeps what each tick's controllers saw, in tick order
/// (a frame reports the tick just completed, so frame k + 1 holds tick k's plans).
pub(crate) fn watch(seen: &mut Vec<Seen>) -> impl FnMut(&Frame<'_>) + '_ {
    |f: &Frame<'_>| {
        seen.push(Seen {
            plans: f.plans.to_vec(),
            forecast: f.forecast.slots.clone(),
        });
    }
}

/// One episode to record.
pub(crate) struct EpisodeView<'a> {
    /// Its scenario (the map).
    pub(crate) scenario: &'a Scenario,
    /// Its configuration (tick, radii).
    pub(crate) config: &'a Config,
    /// The robots' tasks (the reference routes).
    pub(crate) tasks: &'a [RobotTask],
    /// The record: poses, commands and people per tick.
    pub(crate) record: &'a EpisodeRecord,
    /// Plans and forecasts per tick, where the episode was watched in-process.
    pub(crate) seen: Option<&'a [Seen]>,
    /// Wall-clock timings, for the latency topics.
    pub(crate) timing: Option<&'a EpisodeTiming>,
}

/// Which schema a channel uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum Kind {
    Scene,
    Command,
    Latency,
}

/// An MCAP file being written.
pub(crate) struct Recorder {
    path: PathBuf,
    writer: mcap::Writer<BufWriter<File>>,
    tick_ns: u64,
    schemas: BTreeMap<Kind, u16>,
    channels: BTreeMap<String, (u16, u32)>,
    /// Ticks taken by the episodes written so far (the next one starts after them).
    next_tick: u64,
}

impl Recorder {
    /// Creates (or replaces) `path`; ticks are `tick_s` apart.
    pub(crate) fn create(path: &Path, tick_s: f64) -> Result<Self, RecordError> {
        let io = |source| RecordError::Io {
            path: path.to_path_buf(),
            source,
        };
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(io)?;
        }
        let file = File::create(path).map_err(io)?;
        // One compression thread: the same bytes whatever the machine.
        let writer = mcap::WriteOptions::new()
            .compression(Some(mcap::Compression::Zstd))
            .compression_threads(0)
            .create(BufWriter::new(file))
            .map_err(|e| mcap_error(path, e))?;
        Ok(Self {
            path: path.to_path_buf(),
            writer,
            tick_ns: (tick_s * 1e9).round() as u64,
            schemas: BTreeMap::new(),
            channels: BTreeMap::new(),
            next_tick: 0,
        })
    }

    /// Appends an episode; it starts one tick after the previous one ended.
    pub(crate) fn episode(&mut self, ep: &EpisodeView<'_>) -> Result<(), RecordError> {
        let first = self.next_tick;
        let record = ep.record;
        let end = serde_json::to_value(record.end)
            .ok()
            .and_then(|v| v.as_str().map(str::to_string))
            .unwrap_or_default();
        let meta = [
            ("scenario", ep.scenario.file.name.clone()),
            ("run", record.run.to_string()),
            ("seed", record.seed.to_string()),
            ("ticks", record.ticks.to_string()),
            ("end", end),
            ("first_tick", first.to_string()),
            ("tick_s", ep.config.timing.tick_s.get().to_string()),
            (
                "contents",
                if ep.seen.is_some() {
                    "in-process: plans and forecasts included"
                } else {
                    "from the run's records: no plans or forecasts"
                }
                .to_string(),
            ),
        ];
        self.writer
            .write_metadata(&Metadata {
                name: "fonav.episode".into(),
                metadata: meta.into_iter().map(|(k, v)| (k.to_string(), v)).collect(),
            })
            .map_err(|e| mcap_error(&self.path, e))?;
        let tick_ns = self.tick_ns;
        let time = |k: u64| Time::from_ns((first + k) * tick_ns);
        self.put("/map", Kind::Scene, first, &scene::map_update(ep, time(0)))?;
        let latency = ep.timing.map(|t| latency_by_tick(record, t));
        for k in 0..=record.ticks {
            let (tick, t) = (first + k, time(k));
            self.put(
                "/scene",
                Kind::Scene,
                tick,
                &scene::scene_update(ep, k as usize, t),
            )?;
            for (i, trace) in record.robots.iter().enumerate() {
                if let Some(c) = trace.commands.get(k as usize) {
                    let msg = CommandMsg {
                        timestamp: t,
                        v: c.v,
                        omega: c.omega,
                    };
                    self.put(&format!("/robot_{i}/cmd"), Kind::Command, tick, &msg)?;
                }
            }
            let Some((predict, solve)) = latency.as_ref() else {
                continue;
            };
            let ms = |s: f64| LatencyMsg {
                timestamp: t,
                ms: s * 1e3,
            };
            if let Some(&s) = predict.get(k as usize) {
                self.put("/latency/predict", Kind::Latency, tick, &ms(s))?;
            }
            for &(i, s) in solve.get(k as usize).map_or(&[][..], Vec::as_slice) {
                self.put(&format!("/latency/robot_{i}"), Kind::Latency, tick, &ms(s))?;
            }
        }
        self.next_tick = first + record.ticks + 1;
        Ok(())
    }

    /// Writes the summary and closes the file.
    pub(crate) fn finish(mut self) -> Result<(), RecordError> {
        self.writer
            .finish()
            .map_err(|e| mcap_error(&self.path, e))?;
        let path = self.path;
        self.writer
            .into_inner()
            .flush()
            .map_err(|source| RecordError::Io { path, source })
    }

    /// Writes `msg` on `topic` at `tick`, adding the channel (and its schema) on first use.
    fn put<T: serde::Serialize>(
        &mut self,
        topic: &str,
        kind: Kind,
        tick: u64,
        msg: &T,
    ) -> Result<(), RecordError> {
        // Plain data with string keys: serialising cannot fail.
        let data = serde_json::to_vec(msg).unwrap_or_default();
        let (channel_id, sequence) = match self.channels.get_mut(topic) {
            Some((id, seq)) => {
                *seq += 1;
                (*id, *seq)
            }
            None => {
                let schema = self.schema(kind)?;
                let id = self
                    .writer
                    .add_channel(schema, topic, "json", &BTreeMap::new())
                    .map_err(|e| mcap_error(&self.path, e))?;
                self.channels.insert(topic.to_string(), (id, 0));
                (id, 0)
            }
        };
        let t = tick * self.tick_ns;
        self.writer
            .write_to_known_channel(
                &MessageHeader {
                    channel_id,
                    sequence,
                    log_time: t,
                    publish_time: t,
                },
                &data,
            )
            .map_err(|e| mcap_error(&self.path, e))
    }

    fn schema(&mut self, kind: Kind) -> Result<u16, RecordError> {
        if let Some(&id) = self.schemas.get(&kind) {
            return Ok(id);
        }
        let (name, schema) = match kind {
            Kind::Scene => (schemas::SCENE_UPDATE, schemas::scene_update()),
            Kind::Command => (schemas::COMMAND, schemas::command()),
            Kind::Latency => (schemas::LATENCY, schemas::latency()),
        };
        let text = serde_json::to_vec(&schema).unwrap_or_default();
        let id = self
            .writer
            .add_schema(name, "jsonschema", &text)
            .map_err(|e| mcap_error(&self.path, e))?;
        self.schemas.insert(kind, id);
        Ok(id)
    }
}

fn mcap_error(path: &Path, e: mcap::McapError) -> RecordError {
    RecordError::Mcap {
        path: path.to_path_buf(),
        source: Box::new(e),
    }
}

/// Prediction time per tick, and per tick each active robot's solve time with its id:
/// `solve_s` is robot-major within a tick over the robots still driving, and robot i drives
/// in tick k while k < its number of commands.
fn latency_by_tick(
    record: &EpisodeRecord,
    timing: &EpisodeTiming,
) -> (Vec<f64>, Vec<Vec<(usize, f64)>>) {
    let mut solve = timing.solve_s.iter().copied();
    let per_tick = (0..record.ticks as usize)
        .map(|k| {
            record
                .robots
                .iter()
                .enumerate()
                .filter(|(_, r)| k < r.commands.len())
                .filter_map(|(i, _)| solve.next().map(|s| (i, s)))
                .collect()
        })
        .collect();
    (timing.predict_s.clone(), per_tick)
}

/// Writes `episodes` into one file at `path`, one after the other.
pub(crate) fn write_file(path: &Path, episodes: &[EpisodeView<'_>]) -> Result<(), RecordError> {
    let tick_s = episodes
        .first()
        .map_or(0.2, |e| e.config.timing.tick_s.get());
    let mut rec = Recorder::create(path, tick_s)?;
    for ep in episodes {
        rec.episode(ep)?;
    }
    rec.finish()
}

#[cfg(test)]
mod tests;
