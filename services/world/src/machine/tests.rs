//! The world's tick logic on real built-in scenarios, with synthetic time: 0.2 s ticks
//! (`ral2025-table1`), the first due at 1 s; a 0.5 s command timeout holds a command 2 ticks.

use super::*;
use fonav_shared_types::wire::{CommandMsg, Header};
use fonav_sim::EndReason;
use fonav_sim::scenario::BUILTIN_SCENARIOS;

/// When the first tick is due.
const T0: u64 = 1_000_000_000;
/// One tick, ns.
const TICK: u64 = 200_000_000;

mod fleet;

fn builtin(name: &str) -> &'static str {
    BUILTIN_SCENARIOS
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, text)| *text)
        .unwrap()
}

/// A built-in scenario with its time limit cut to `limit_s` (a 1 s limit: 6 ticks, 0..=5).
fn short(name: &str, limit_s: f64) -> Scenario {
    let text = builtin(name).replace("time_limit_s = 40.0", &format!("time_limit_s = {limit_s}"));
    Scenario::from_toml(name, &text).unwrap()
}

/// Robot 0 drives s2's route; robot 1 starts on its goal (node 17), so it is done after the
/// first step.
fn parked() -> Scenario {
    let text = r#"
        name = "parked"
        description = "robot 1 starts at its goal"
        map = "warehouse"
        preset = "ral2025-table1"
        time_limit_s = 40.0
        [[robots]]
        start = [10.5, 12.3]
        heading_deg = -90.0
        route = [20, 21, 22]
        [[robots]]
        start = [8.5, -3.2]
        heading_deg = -90.0
        route = [16, 17]
    "#;
    Scenario::from_toml("parked", text).unwrap()
}

/// A machine on `scenario` under the preset it was published with.
fn machine(scenario: Scenario, plan: RunPlan, totals: WorldTotals) -> WorldMachine {
    let preset = scenario.file.preset.clone().unwrap();
    let config = Config::builder().preset(&preset).build().unwrap();
    WorldMachine::new(scenario, config, plan, totals, T0)
}

fn lockstep(episodes: u32) -> RunPlan {
    RunPlan::new(true, 1, Some(episodes), None, 0.2)
}

fn real_time(episodes: u32) -> RunPlan {
    RunPlan::new(false, 1, Some(episodes), None, 0.2)
}

fn command(robot: usize, tick: u64, v: f64, omega: f64) -> CommandIn {
    let msg = CommandMsg::new(
        Header::at(tick, 0, 0),
        robot as u32,
        Command::new(v, omega),
        Outcome::Solved,
    );
    CommandIn::decode(robot, &msg)
}

/// Readies and opens the next tick; returns when it was due.
fn open(m: &mut WorldMachine) -> u64 {
    let due = m.next_tick().unwrap();
    m.open_tick();
    due
}

fn state(m: &WorldMachine, i: usize) -> RobotState {
    m.robot_state(i, Header::at(m.tick(), 0, 0)).unwrap()
}

/// Lockstep: opens a tick, hands in `commands`, checks the tick is complete and steps it.
fn lockstep_tick(m: &mut WorldMachine, commands: &[(usize, f64, f64)]) -> Option<EpisodeRecord> {
    open(m);
    for &(i, v, omega) in commands {
        assert_eq!(
            m.on_command(command(i, m.tick(), v, omega)),
            Received::Taken
        );
    }
    assert_eq!(m.poll(T0).unwrap(), Poll::Complete);
    m.step()
}

/// Real time: opens a tick, hands in `commands`, polls at its deadline and steps it.
fn real_time_tick(m: &mut WorldMachine, commands: &[(usize, f64, f64)]) -> Option<EpisodeRecord> {
    let due = open(m);
    for &(i, v, omega) in commands {
        assert_eq!(
            m.on_command(command(i, m.tick(), v, omega)),
            Received::Taken
        );
    }
    assert_eq!(m.poll(due + TICK).unwrap(), Poll::Complete);
    m.step()
}

const WAIT: Poll = Poll::Wait(Duration::from_millis(100));

#[test]
fn lockstep_completes_a_tick_only_once_both_robots_answered() {
    let mut m = machine(
        Scenario::load("s3").unwrap(),
        lockstep(1),
        WorldTotals::default(),
    );
    assert_eq!(open(&mut m), T0);
    assert_eq!(m.robots(), 2);
    assert_eq!(m.tracks().len(), 4, "s3 has four people");
    assert_eq!(m.poll(T0).unwrap(), WAIT);
    assert_eq!(m.on_command(command(0, 0, 0.5, 0.0)), Received::Taken);
    // Long past the real-time deadline: lockstep still waits for robot 1.
    assert_eq!(m.poll(T0 + 10 * TICK).unwrap(), WAIT);
    assert_eq!(m.on_command(command(1, 0, 0.5, 0.0)), Received::Taken);
    assert_eq!(m.poll(T0 + 10 * TICK).unwrap(), Poll::Complete);
    assert!(m.step().is_none());
    assert_eq!(m.tick(), 1);
    let t = m.settle();
    assert_eq!((t.ticks, t.missed_commands, t.late_commands), (1, 0, 0));
}

#[test]
fn a_command_of_an_earlier_tick_is_late_and_the_first_of_a_robot_wins() {
    // a, b and c see the same ticks 0..=3; at tick 4, a also gets robot 0's command of tick 3
    // and a second one of tick 4, c gets that second one as its first.
    let go = [(0, 0.5, 0.0), (1, 0.5, 0.0)];
    let mut ms: Vec<_> = (0..3)
        .map(|_| {
            machine(
                Scenario::load("s3").unwrap(),
                lockstep(1),
                WorldTotals::default(),
            )
        })
        .collect();
    for m in &mut ms {
        for _ in 0..4 {
            assert!(lockstep_tick(m, &go).is_none());
        }
        open(m);
        assert_eq!(m.tick(), 4);
    }
    let [a, b, c] = &mut ms[..] else {
        unreachable!()
    };
    assert_eq!(a.on_command(command(0, 3, -1.0, 1.0)), Received::Late);
    assert_eq!(a.poll(T0).unwrap(), WAIT, "a late command answers nothing");
    assert_eq!(a.on_command(command(0, 4, 0.5, 0.0)), Received::Taken);
    assert_eq!(a.on_command(command(0, 4, -1.0, 1.0)), Received::Ignored);
    assert_eq!(a.on_command(command(1, 4, 0.5, 0.0)), Received::Taken);
    for (i, v, omega) in go {
        b.on_command(command(i, 4, v, omega));
    }
    c.on_command(command(0, 4, -1.0, 1.0));
    c.on_command(command(1, 4, 0.5, 0.0));
    for m in [&mut *a, &mut *b, &mut *c] {
        assert_eq!(m.poll(T0).unwrap(), Poll::Complete);
        m.step();
    }
    assert_eq!(state(a, 0).pose, state(b, 0).pose);
    assert_ne!(state(a, 0).pose, state(c, 0).pose);
    assert_eq!(a.settle().late_commands, 1);
    assert_eq!(b.settle().late_commands, 0);
}

#[test]
fn a_malformed_command_is_refused_unless_it_is_late() {
    let mut m = machine(
        Scenario::load("s3").unwrap(),
        lockstep(1),
        WorldTotals::default(),
    );
    open(&mut m);
    let mut bad = CommandMsg::new(
        Header::at(0, 0, 0),
        0,
        Command::new(0.5, 0.0),
        Outcome::Solved,
    );
    bad.outcome = 99;
    assert!(matches!(
        m.on_command(CommandIn::decode(0, &bad)),
        Received::Refused(WireError::UnknownCode { code: 99, .. })
    ));
    bad.header.tick = 7;
    assert_eq!(m.on_command(CommandIn::decode(0, &bad)), Received::Late);
    assert_eq!(m.poll(T0).unwrap(), WAIT);
}

#[test]
fn real_time_holds_a_missing_command_below_the_timeout_then_brakes() {
    // Robot 0 commands at tick 0 only, robot 1 never. b is told explicitly what a's watchdog
    // should do for robot 0: hold 0.5 m/s at ticks 1 and 2 (0.2 and 0.4 s old), brake at 3.
    let mut a = machine(
        Scenario::load("s3").unwrap(),
        real_time(1),
        WorldTotals::default(),
    );
    let mut b = machine(
        Scenario::load("s3").unwrap(),
        real_time(1),
        WorldTotals::default(),
    );
    let due = open(&mut a);
    assert_eq!(due, T0);
    assert_eq!(a.on_command(command(0, 0, 0.5, 0.0)), Received::Taken);
    assert_eq!(
        a.poll(T0 + TICK - 1).unwrap(),
        Poll::Wait(Duration::from_nanos(1))
    );
    assert_eq!(a.poll(T0 + TICK).unwrap(), Poll::Complete);
    a.step();
    real_time_tick(&mut b, &[(0, 0.5, 0.0)]);
    for k in 1..4u64 {
        // A command of the tick just stepped, arriving before the next one opens, is late.
        assert_eq!(a.next_tick(), Some(T0 + k * TICK));
        assert_eq!(a.on_command(command(0, k - 1, 0.5, 0.0)), Received::Late);
        a.open_tick();
        assert_eq!(a.poll(T0 + (k + 1) * TICK).unwrap(), Poll::Complete);
        a.step();
        let v = if k < 3 { 0.5 } else { 0.0 };
        real_time_tick(&mut b, &[(0, v, 0.0)]);
        assert_eq!(state(&a, 0).pose, state(&b, 0).pose, "tick {k}");
    }
    let t = a.settle().clone();
    // Missed: robot 1 four times, robot 0 three times; held: robot 0 at ticks 1, 2; brake
    // events: robot 1 at tick 0 (it never had a command), robot 0 at tick 3.
    assert_eq!(t.ticks, 4);
    assert_eq!(t.missed_commands, 7);
    assert_eq!(t.late_commands, 3);
    assert_eq!((t.held_commands, t.brake_events, t.braked_ticks), (2, 2, 5));
    let t = b.settle();
    assert_eq!(
        (
            t.missed_commands,
            t.held_commands,
            t.brake_events,
            t.braked_ticks
        ),
        (4, 0, 1, 4)
    );
}

#[test]
fn a_done_robot_needs_no_command() {
    let mut m = machine(parked(), lockstep(1), WorldTotals::default());
    open(&mut m);
    assert_eq!(state(&m, 1).done, 0);
    m.on_command(command(0, 0, 0.5, 0.0));
    assert_eq!(
        m.poll(T0).unwrap(),
        WAIT,
        "robot 1 is not done before the first step"
    );
    m.on_command(command(1, 0, 0.0, 0.0));
    assert_eq!(m.poll(T0).unwrap(), Poll::Complete);
    m.step();
    open(&mut m);
    assert_eq!(state(&m, 1).done, 1);
    assert_eq!(m.poll(T0).unwrap(), WAIT);
    assert_eq!(m.on_command(command(1, 1, 0.5, 0.0)), Received::Ignored);
    assert_eq!(m.on_command(command(0, 1, 0.5, 0.0)), Received::Taken);
    assert_eq!(m.poll(T0).unwrap(), Poll::Complete);
    m.step();

    // Real time: at the deadline only robot 0 is missing, and only its base brakes.
    let mut m = machine(parked(), real_time(1), WorldTotals::default());
    real_time_tick(&mut m, &[(0, 0.5, 0.0), (1, 0.0, 0.0)]);
    open(&mut m);
    assert_eq!(m.poll(T0 + 2 * TICK).unwrap(), Poll::Complete);
    m.step();
    let t = m.settle();
    assert_eq!(
        (t.missed_commands, t.held_commands, t.braked_ticks),
        (1, 1, 0)
    );
}

#[test]
fn episodes_chain_and_each_starts_with_the_docking_index_reset() {
    let mut m = machine(short("s2", 1.0), lockstep(2), WorldTotals::default());
    open(&mut m);
    let mut docked = command(0, 0, 0.5, 0.0);
    docked.docking = 5;
    assert_eq!(m.on_command(docked), Received::Taken);
    m.step();
    open(&mut m);
    let s = state(&m, 0);
    assert_eq!(
        (s.header.tick, s.episode, s.episode_tick, s.docking),
        (1, 0, 1, 5)
    );
    assert_eq!(m.poll(T0).unwrap(), WAIT);
    m.on_command(command(0, 1, 0.5, 0.0));
    m.step();
    for _ in 2..5 {
        assert!(lockstep_tick(&mut m, &[(0, 0.5, 0.0)]).is_none());
    }
    // A 1 s limit is 6 ticks (0, 0.2, …, 1.0 s inclusive). The base keeps the docking index
    // of the last command taken.
    open(&mut m);
    let mut docked = command(0, 5, 0.5, 0.0);
    docked.docking = 7;
    m.on_command(docked);
    assert_eq!(m.poll(T0).unwrap(), Poll::Complete);
    let first = m.step().unwrap();
    assert_eq!(
        (first.run, first.ticks, first.end),
        (0, 6, EndReason::Timeout)
    );
    assert_eq!(first.seed, run_seed(1, 0));
    assert_eq!(m.settle().docking, vec![7]);
    // The next episode goes on from tick 6, due 6 ticks after the first.
    assert_eq!(open(&mut m), T0 + 6 * TICK);
    let s = state(&m, 0);
    assert_eq!(
        (s.header.tick, s.episode, s.episode_tick, s.docking),
        (6, 1, 0, 0)
    );
    m.on_command(command(0, 6, 0.5, 0.0));
    assert_eq!(m.poll(T0).unwrap(), Poll::Complete);
    m.step();
    for _ in 7..11 {
        assert!(lockstep_tick(&mut m, &[(0, 0.5, 0.0)]).is_none());
    }
    let second = lockstep_tick(&mut m, &[(0, 0.5, 0.0)]).unwrap();
    assert_eq!((second.run, second.ticks), (1, 6));
    assert_eq!(second.seed, run_seed(1, 1));
    assert_eq!(m.next_tick(), None, "--episodes 2");
    let t = m.settle();
    assert_eq!((t.episodes, t.ticks, t.docking.clone()), (2, 12, vec![0]));
}

#[test]
fn a_new_episode_starts_its_watchdogs_from_rest() {
    // Robot 0 commands every tick of episode 0 and none at the first of episode 1: that is a
    // brake, not a hold (a command of the previous episode is never held over).
    let mut m = machine(short("s2", 1.0), real_time(2), WorldTotals::default());
    for _ in 0..5 {
        assert!(real_time_tick(&mut m, &[(0, 0.5, 0.0)]).is_none());
    }
    assert!(real_time_tick(&mut m, &[(0, 0.5, 0.0)]).is_some());
    real_time_tick(&mut m, &[]);
    let t = m.settle();
    assert_eq!((t.episodes, t.ticks, t.missed_commands), (1, 7, 1));
    assert_eq!((t.held_commands, t.brake_events, t.braked_ticks), (0, 1, 1));
}

#[test]
fn the_duration_stops_the_run_at_its_tick_count() {
    assert_eq!(
        RunPlan::new(true, 1, None, None, 0.2),
        RunPlan {
            lockstep: true,
            seed: 1,
            max_episodes: 1,
            limit_ticks: None
        }
    );
    assert_eq!(
        RunPlan::new(false, 1, Some(3), Some(2.0), 0.2).max_episodes,
        3
    );
    // 2 s: 10 ticks, episodes unlimited. Episodes of 6 ticks: the second is cut after 4.
    let plan = RunPlan::new(true, 1, None, Some(2.0), 0.2);
    assert_eq!((plan.max_episodes, plan.limit_ticks), (u32::MAX, Some(10)));
    let mut m = machine(short("s2", 1.0), plan, WorldTotals::default());
    let mut records = Vec::new();
    while m.next_tick().is_some() {
        if let Some(r) = lockstep_tick(&mut m, &[(0, 0.5, 0.0)]) {
            records.push(r);
        }
    }
    let ticks: Vec<_> = records.iter().map(|r| (r.run, r.ticks)).collect();
    assert_eq!(ticks, vec![(0, 6), (1, 4)]);
    let t = m.settle();
    assert_eq!((t.episodes, t.ticks), (2, 10));
}

#[test]
fn a_resumed_world_goes_on_from_the_saved_ticks_and_episodes() {
    let saved = WorldTotals {
        episodes: 2,
        ticks: 412,
        missed_commands: 10,
        held_commands: 3,
        brake_events: 1,
        braked_ticks: 4,
        resumed: 1,
        docking: vec![9],
        ..Default::default()
    };
    // 83 s is 415 ticks, counting the 412 before the restart.
    let plan = RunPlan::new(false, 1, Some(5), Some(83.0), 0.2);
    let mut m = machine(Scenario::load("s2").unwrap(), plan, saved);
    // The first tick of this world is due at its start, not 412 ticks later.
    assert_eq!(open(&mut m), T0);
    let s = state(&m, 0);
    assert_eq!(
        (s.header.tick, s.episode, s.episode_tick, s.docking),
        (412, 2, 0, 0)
    );
    // No command at the deadline: a brake, booked on top of the earlier world's counts.
    assert_eq!(m.poll(T0 + TICK).unwrap(), Poll::Complete);
    assert!(m.step().is_none());
    let t = m.settle();
    assert_eq!((t.ticks, t.missed_commands), (413, 11));
    assert_eq!((t.held_commands, t.brake_events, t.braked_ticks), (3, 2, 5));
    real_time_tick(&mut m, &[(0, 0.5, 0.0)]);
    let record = real_time_tick(&mut m, &[(0, 0.5, 0.0)]).unwrap();
    assert_eq!((record.run, record.ticks), (2, 3));
    assert_eq!(m.next_tick(), None);
    let t = m.settle();
    assert_eq!((t.episodes, t.ticks, t.resumed), (3, 415, 1));
}

#[test]
fn a_resumed_world_whose_episodes_are_done_runs_none() {
    let saved = WorldTotals {
        episodes: 1,
        ticks: 201,
        ..Default::default()
    };
    let mut m = machine(Scenario::load("s2").unwrap(), lockstep(1), saved);
    assert_eq!(m.next_tick(), None);
}

#[test]
fn lockstep_gives_up_after_60_s_naming_the_missing_robots() {
    let mut m = machine(
        Scenario::load("s3").unwrap(),
        lockstep(1),
        WorldTotals::default(),
    );
    open(&mut m);
    m.on_command(command(1, 0, 0.5, 0.0));
    // The wait starts at the first poll.
    assert_eq!(m.poll(T0).unwrap(), WAIT);
    assert_eq!(m.poll(T0 + 60_000_000_000).unwrap(), WAIT);
    let e = m.poll(T0 + 60_000_000_001).unwrap_err();
    assert!(
        matches!(&e, WorldError::NoCommand { tick: 0, robots } if robots == &[0]),
        "{e}"
    );
    assert_eq!(e.exit_code(), 1);
}

#[test]
fn a_stopped_episode_ends_where_it_stands() {
    let mut m = machine(
        Scenario::load("s2").unwrap(),
        lockstep(3),
        WorldTotals::default(),
    );
    assert!(m.end_episode().is_none(), "no episode runs yet");
    lockstep_tick(&mut m, &[(0, 0.5, 0.0)]);
    lockstep_tick(&mut m, &[(0, 0.5, 0.0)]);
    let record = m.end_episode().unwrap();
    assert_eq!(
        (record.run, record.ticks, record.end),
        (0, 2, EndReason::Timeout)
    );
    let t = m.settle();
    assert_eq!((t.episodes, t.ticks), (1, 2));
}

mod journal;
mod safety;
