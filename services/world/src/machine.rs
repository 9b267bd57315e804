//! The world's per-tick logic as a plain state machine, with no iceoryx2 and no clock in it:
//! the loop in `lib.rs` hands it decoded commands and the time, and publishes what it returns.
//!
//! One tick k: [`next_tick`](WorldMachine::next_tick) (starting an episode when none runs) gives
//! when k is due; [`open_tick`](WorldMachine::open_tick) then yields the tracks and robot states
//! to publish; [`on_command`](WorldMachine::on_command) books each command that arrives;
//! [`poll`](WorldMachine::poll) says whether k is complete — in lockstep once every robot still
//! driving has answered, in real time also once `scheduled + tick_s` has passed — and
//! [`step`](WorldMachine::step) advances the world, returning the episode's record when it ended.

use crate::error::WorldError;
use crate::journal::{JournalTick, JournalTickRef};
use crate::totals::WorldTotals;
use crate::watchdog::{CommandWatchdog, WatchdogCounts};
use fonav_rt_config::Config;
use fonav_shared_types::wire::{CommandMsg, Header, RobotState, WireError};
use fonav_shared_types::{Command, Intervention, Outcome, Track};
use fonav_sim::{EpisodeRecord, Scenario, Stepper, run_seed};
use std::time::Duration;

/// How long a lockstep world waits on one tick's commands before it calls a peer dead.
const LOCKSTEP_GIVE_UP_NS: u64 = 60_000_000_000;

/// How long a lockstep wait sleeps between looks at the heartbeat and the shutdown flag.
const LOCKSTEP_POLL: Duration = Duration::from_millis(100);

/// What a run does and when it stops.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunPlan {
    /// Lockstep (wait for every command) or real time (a tick every `timing.tick_s`).
    pub lockstep: bool,
    /// The run's seed; episode e draws from `run_seed(seed, e)`.
    pub seed: u64,
    /// Episodes after which the run stops (counting those a resumed run already did).
    pub max_episodes: u32,
    /// Ticks after which the run stops (all episodes, counting a resumed run's), if any.
    pub limit_ticks: Option<u64>,
}

impl RunPlan {
    /// The plan for `--episodes` and `--duration` on a `tick_s` tick: one episode when neither
    /// is given, as many as the duration allows when only it is.
    pub fn new(
        lockstep: bool,
        seed: u64,
        episodes: Option<u32>,
        duration_s: Option<f64>,
        tick_s: f64,
    ) -> Self {
        let max_episodes = episodes.unwrap_or(if duration_s.is_some() { u32::MAX } else { 1 });
        Self {
            lockstep,
            seed,
            max_episodes,
            limit_ticks: duration_s.map(|d| (d / tick_s).round() as u64),
        }
    }
}

/// A robot's command as it came off the wire, decoded.
#[derive(Debug, Clone, PartialEq)]
pub struct CommandIn {
    /// The robot whose command topic it came on.
    pub robot: usize,
    /// The tick it answers.
    pub tick: u64,
    /// The command and its outcome, or why the message was refused.
    pub parts: Result<(Command, Outcome, Intervention), WireError>,
    /// People planned around on the constant-velocity fallback.
    pub degraded: u32,
    /// The MPC's docking index on its reference path.
    pub docking: u32,
    /// The MPC sent its plan of the tick before this command.
    pub planned: bool,
    /// Other robots the MPC planned around from a stand-in.
    pub stand_ins: u32,
}

impl CommandIn {
    /// Decodes a command message that arrived on robot `robot`'s topic.
    pub fn decode(robot: usize, msg: &CommandMsg) -> Self {
        Self {
            robot,
            tick: msg.header.tick,
            parts: msg.to_parts(),
            degraded: msg.degraded,
            docking: msg.docking,
            planned: msg.planned == 1,
            stand_ins: msg.stand_ins,
        }
    }
}

/// What became of a command handed to [`WorldMachine::on_command`].
#[derive(Debug, Clone, PartialEq)]
pub enum Received {
    /// The robot's command for the open tick: it will be applied.
    Taken,
    /// Not for the open tick (an earlier one, or none is open): counted late, dropped.
    Late,
    /// For the open tick, but the robot has its command already (the first wins) or is done.
    Ignored,
    /// For the open tick, but the message is malformed.
    Refused(WireError),
}

/// Whether the open tick can be stepped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Poll {
    /// Every command is in, or (real time) the tick's deadline has passed.
    Complete,
    /// Wait for more commands, at most this long before polling again.
    Wait(Duration),
}

/// The world of a run, one tick at a time (see the module docs).
pub struct WorldMachine {
    scenario: Scenario,
    config: Config,
    plan: RunPlan,
    tick_ns: u64,
    /// When the first tick of this world was due (monotonic ns).
    start_ns: u64,
    totals: WorldTotals,
    /// What earlier worlds of this run counted on their watchdogs (this one counts from zero).
    earlier: WatchdogCounts,
    watchdog: CommandWatchdog,
    /// Each robot's docking index as its MPC last reported it: handed back with the state so
    /// a restarted MPC resumes where the robot is on its route.
    docking: Vec<u32>,
    /// The running episode; `None` between episodes.
    stepper: Option<Stepper>,
    /// The running episode's index, or the next one's between episodes.
    episode: u32,
    /// The first tick of this world (a resumed world goes on from its predecessor's ticks).
    first_tick: u64,
    /// The tick being handled, counted over all episodes of the run.
    tick: u64,
    /// True once an episode ended at `limit_ticks`.
    at_limit: bool,
    /// True while a tick is published and takes commands.
    open: bool,
    /// When the wait on the open tick's commands began (its first poll).
    waited_since: Option<u64>,
    tracks: Vec<Track>,
    cmd: Vec<Command>,
    outcome: Vec<Option<(Outcome, Intervention)>>,
    got: Vec<bool>,
    /// Robots whose taken command of the open tick came after its plan.
    planned: u32,
    /// The same for the last stepped tick: the fleet of the next tick's states.
    fleet: u32,
}

impl WorldMachine {
    /// A world for `scenario` under `config`, going on from `totals` (fresh or resumed), its
    /// first tick due at `start_ns`.
    pub fn new(
        scenario: Scenario,
        config: Config,
        plan: RunPlan,
        totals: WorldTotals,
        start_ns: u64,
    ) -> Self {
        let n = scenario.file.robots.len();
        let tick_s = config.timing.tick_s.get();
        let watchdog = CommandWatchdog::new(n, tick_s, config.deadlines.command_timeout_s.get());
        // A resumed world goes on from the ticks and episodes its predecessor finished: the
        // MPCs see a new episode number and start it afresh.
        let (first_tick, episode) = (totals.ticks, totals.episodes);
        Self {
            scenario,
            plan,
            tick_ns: (tick_s * 1e9) as u64,
            start_ns,
            earlier: totals.watchdog_counts(),
            totals,
            watchdog,
            docking: vec![0; n],
            stepper: None,
            episode,
            first_tick,
            tick: first_tick,
            at_limit: false,
            open: false,
            waited_since: None,
            tracks: Vec::new(),
            cmd: vec![Command::default(); n],
            outcome: vec![None; n],
            got: vec![false; n],
            planned: 0,
            fleet: 0,
            config,
        }
    }

    /// Robots in the scenario.
    pub fn robots(&self) -> usize {
        self.got.len()
    }

    /// The tick being handled (all episodes of the run), or the next one after a step.
    pub fn tick(&self) -> u64 {
        self.tick
    }

    /// When the current tick is due: a tick every `timing.tick_s` from this world's start.
    pub fn scheduled_ns(&self) -> u64 {
        self.start_ns + (self.tick - self.first_tick) * self.tick_ns
    }

    /// Readies the next tick, starting the next episode when none runs (its watchdogs and
    /// docking indices from rest), and returns when it is due; `None` once the run is over.
    /// Commands that arrive before [`open_tick`](Self::open_tick) are late.
    pub fn next_tick(&mut self) -> Option<u64> {
        if self.stepper.is_none() {
            if self.at_limit || self.episode >= self.plan.max_episodes {
                return None;
            }
            let seed = run_seed(self.plan.seed, self.episode);
            let stepper = Stepper::new(&self.scenario, &self.config, self.episode, seed);
            self.stepper = Some(stepper);
            self.watchdog.reset();
            self.docking.iter_mut().for_each(|d| *d = 0);
            self.fleet = 0;
        }
        Some(self.scheduled_ns())
    }

    /// Opens the readied tick: from now on it takes commands. Robots already done need none.
    pub fn open_tick(&mut self) {
        let Some(stepper) = &self.stepper else {
            return;
        };
        stepper.tracks(&mut self.tracks);
        let world = stepper.world();
        for i in 0..self.got.len() {
            self.got[i] = world.is_done(i);
            self.cmd[i] = Command::default();
            self.outcome[i] = None;
        }
        self.planned = 0;
        self.open = true;
        self.waited_since = None;
    }

    /// The tracker's output for the open tick.
    pub fn tracks(&self) -> &[Track] {
        &self.tracks
    }

    /// Robot `i`'s state for the open tick, under `header` (the loop stamps it). `None` between
    /// episodes.
    pub fn robot_state(&self, i: usize, header: Header) -> Option<RobotState> {
        let world = self.stepper.as_ref()?.world();
        let state = RobotState::new(
            header,
            i as u32,
            world.robot_pose(i),
            world.last_command(i),
            world.is_done(i),
        );
        Some(
            state
                .in_episode(self.episode, world.tick())
                .with_docking(self.docking[i])
                .with_fleet(self.fleet, self.finished(world)),
        )
    }

    /// Bit i: robot i is done.
    fn finished(&self, world: &fonav_sim::World) -> u32 {
        (0..self.got.len().min(32))
            .filter(|&i| world.is_done(i))
            .fold(0, |m, i| m | 1 << i)
    }

    /// Books a command that arrived: the first for the open tick per robot is applied, one of
    /// any other tick is counted late.
    pub fn on_command(&mut self, c: CommandIn) -> Received {
        if !self.open || c.tick != self.tick {
            self.totals.late_commands += 1;
            return Received::Late;
        }
        match c.parts {
            Ok((cmd, outcome, safety)) if self.got.get(c.robot) == Some(&false) => {
                let i = c.robot;
                (self.cmd[i], self.outcome[i], self.got[i]) = (cmd, Some((outcome, safety)), true);
                self.totals.degraded_ticks += u64::from(c.degraded > 0);
                self.totals.fleet_stand_ins += u64::from(c.stand_ins);
                self.totals.safety_ticks += u64::from(safety != Intervention::None);
                self.docking[i] = c.docking;
                if c.planned && i < 32 {
                    self.planned |= 1 << i;
                }
                Received::Taken
            }
            Ok(_) => Received::Ignored,
            Err(e) => Received::Refused(e),
        }
    }

    /// Whether the open tick is complete at `now_ns`. In lockstep a tick still missing a
    /// command after 60 s is an error naming the robots.
    pub fn poll(&mut self, now_ns: u64) -> Result<Poll, WorldError> {
        let since = *self.waited_since.get_or_insert(now_ns);
        if self.got.iter().all(|g| *g) {
            return Ok(Poll::Complete);
        }
        if !self.plan.lockstep {
            let deadline = self.scheduled_ns() + self.tick_ns;
            return Ok(match deadline.checked_sub(now_ns) {
                Some(left) if left > 0 => Poll::Wait(Duration::from_nanos(left)),
                _ => Poll::Complete,
            });
        }
        if now_ns.saturating_sub(since) > LOCKSTEP_GIVE_UP_NS {
            return Err(WorldError::NoCommand {
                tick: self.tick,
                robots: (0..self.got.len()).filter(|&i| !self.got[i]).collect(),
            });
        }
        Ok(Poll::Wait(LOCKSTEP_POLL))
    }

    /// Steps the open tick with the commands that arrived. In real time a robot without one
    /// is a missed command, which its base's watchdog resolves (held, then braking). Returns
    /// the episode's record when it ended (its end, or the run's tick limit).
    pub fn step(&mut self) -> Option<EpisodeRecord> {
        let stepper = self.stepper.as_mut()?;
        self.open = false;
        self.totals.missed_commands += self.got.iter().filter(|g| !**g).count() as u64;
        if !self.plan.lockstep {
            let world = stepper.world();
            for i in (0..self.got.len()).filter(|&i| !world.is_done(i)) {
                let fresh = self.got[i].then_some(self.cmd[i]);
                self.cmd[i] = self.watchdog.resolve(i, self.tick, fresh).command();
            }
        }
        stepper.step(&self.cmd, &self.outcome);
        self.fleet = self.planned;
        self.tick += 1;
        self.totals.ticks += 1;
        let at_limit = self.plan.limit_ticks.is_some_and(|l| self.tick >= l);
        if at_limit || stepper.finished() {
            self.at_limit = at_limit;
            return self.end_episode();
        }
        None
    }

    /// The tick [`step`](Self::step) just stepped, for the journal (while the episode runs).
    pub fn journal_tick(&mut self) -> Option<JournalTickRef<'_>> {
        self.stepper.as_ref()?;
        let tick = self.tick.checked_sub(1)?;
        let now = self.watchdog.counts();
        self.totals.settle(self.earlier, now, &self.docking);
        Some(JournalTickRef {
            episode: self.episode,
            tick,
            commands: &self.cmd,
            outcomes: &self.outcome,
            totals: &self.totals,
        })
    }

    /// Steps again the ticks a dead world journaled for the episode that follows the saved
    /// totals, with their commands, and goes on from the state and totals after the last one;
    /// returns how many ticks were stepped. Call it before the first [`next_tick`]; a journal
    /// that does not start at the saved tick count is refused (the episode starts afresh).
    ///
    /// [`next_tick`]: Self::next_tick
    pub fn resume_episode(&mut self, ticks: &[JournalTick]) -> usize {
        let n = self.robots();
        let fits = |t: &JournalTick| t.commands.len() == n && t.outcomes.len() == n;
        let Some(last) = ticks.last() else {
            return 0;
        };
        if self.stepper.is_some()
            || ticks[0].episode != self.episode
            || ticks[0].tick != self.tick
            || !ticks.iter().all(fits)
            || self.next_tick().is_none()
        {
            tracing::warn!("the journal does not follow world.json: the episode starts afresh");
            self.stepper = None;
            return 0;
        }
        let Some(stepper) = self.stepper.as_mut() else {
            return 0;
        };
        for t in ticks {
            stepper.step(&t.commands, &t.outcomes);
        }
        // One more world took this run over than the dead one had counted.
        self.totals = last.totals.clone();
        self.totals.resumed += 1;
        self.earlier = self.totals.watchdog_counts();
        self.docking.clone_from(&self.totals.docking);
        self.docking.resize(n, 0);
        // The first tick of this world is the one after the journal's, due at once.
        self.tick = last.tick + 1;
        self.first_tick = self.tick;
        ticks.len()
    }

    /// Ends the running episode where it stands (also on shutdown) and returns its record.
    pub fn end_episode(&mut self) -> Option<EpisodeRecord> {
        let (record, _) = self.stepper.take()?.finish();
        self.open = false;
        self.totals.episodes += 1;
        self.episode += 1;
        Some(record)
    }

    /// The totals so far, with the watchdog's counts and the docking indices booked (what
    /// `world.json` gets).
    pub fn settle(&mut self) -> &WorldTotals {
        let now = self.watchdog.counts();
        self.totals.settle(self.earlier, now, &self.docking);
        &self.totals
    }
}

#[cfg(test)]
mod tests;
