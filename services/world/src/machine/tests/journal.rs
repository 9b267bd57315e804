//! The journal of the episode in progress: a world that resumes from it is where the dead one
//! was, and the episode's record is the one an uninterrupted world writes.

use super::*;
use crate::journal::JournalTick;

/// Real-time ticks on s3: robot 0 drives, robot 1 answers every tick but the third and fourth
/// (its base holds the last command, 0.4 s < the 0.5 s timeout), each journaled through JSON as
/// the world writes it.
fn run(m: &mut WorldMachine, ticks: u64, journal: &mut Vec<JournalTick>) {
    for k in 0..ticks {
        let mut cmds = vec![(0, 0.3 + 0.05 * k as f64, 0.1)];
        if !(2..4).contains(&k) {
            cmds.push((1, 0.4, -0.2));
        }
        assert!(real_time_tick(m, &cmds).is_none());
        let line = serde_json::to_string(&m.journal_tick().unwrap()).unwrap();
        journal.push(serde_json::from_str(&line).unwrap());
    }
}

#[test]
fn a_world_resumed_from_the_journal_goes_on_as_if_it_had_not_died() {
    let (mut a, mut journal) = (
        machine(
            Scenario::load("s3").unwrap(),
            real_time(1),
            WorldTotals::default(),
        ),
        Vec::new(),
    );
    run(&mut a, 10, &mut journal);
    assert_eq!(journal[9].tick, 9);
    // Robot 1's base held its command: the journal has the commands as applied.
    assert_eq!(journal[3].commands[1], Command::new(0.4, -0.2));
    assert_eq!(journal[3].outcomes[1], None);
    assert_eq!(journal[9].totals.missed_commands, 2);

    // The successor starts from world.json as saved before the episode (nothing yet).
    let mut b = machine(
        Scenario::load("s3").unwrap(),
        real_time(1),
        WorldTotals::default(),
    );
    assert_eq!(b.resume_episode(&journal), 10);
    assert_eq!(b.tick(), 10);
    // The same totals, but one more world has taken the run over.
    let mut resumed = a.settle().clone();
    resumed.resumed = 1;
    assert_eq!(b.settle(), &resumed);
    // Its first tick is due at its own start, and both robots stand where they stood.
    assert_eq!(open(&mut b), T0);
    open(&mut a);
    for i in 0..2 {
        let (pa, pb) = (state(&a, i).pose, state(&b, i).pose);
        assert_eq!(
            (pa.x.to_bits(), pa.y.to_bits()),
            (pb.x.to_bits(), pb.y.to_bits())
        );
    }
    // The same commands from here on give the same record, all 13 ticks of it.
    for m in [&mut a, &mut b] {
        for cmd in [(0, 0.5, 0.0), (1, 0.5, 0.0)] {
            assert_eq!(
                m.on_command(command(cmd.0, 10, cmd.1, cmd.2)),
                Received::Taken
            );
        }
        assert_eq!(m.poll(u64::MAX).unwrap(), Poll::Complete);
        assert!(m.step().is_none());
        real_time_tick(m, &[(0, 0.5, 0.0), (1, 0.5, 0.0)]);
        real_time_tick(m, &[(0, 0.5, 0.0), (1, 0.5, 0.0)]);
    }
    let (ra, rb) = (a.end_episode().unwrap(), b.end_episode().unwrap());
    assert_eq!(ra.ticks, 13);
    assert_eq!(
        serde_json::to_string(&ra).unwrap(),
        serde_json::to_string(&rb).unwrap()
    );
}

#[test]
fn a_journal_that_does_not_follow_the_saved_totals_is_refused() {
    let (mut a, mut journal) = (
        machine(
            Scenario::load("s3").unwrap(),
            real_time(2),
            WorldTotals::default(),
        ),
        Vec::new(),
    );
    run(&mut a, 3, &mut journal);
    // world.json says one episode is done (ticks 0..=99): episode 0's journal is not its.
    let saved = WorldTotals {
        episodes: 1,
        ticks: 100,
        ..Default::default()
    };
    let mut b = machine(Scenario::load("s3").unwrap(), real_time(2), saved.clone());
    assert_eq!(b.resume_episode(&journal), 0);
    assert_eq!(state_after_open(&mut b), (100, 1, 0));
    // Episode 1's journal, but starting after tick 100 (a gap): refused too.
    let mut shifted = journal.clone();
    for (k, t) in shifted.iter_mut().enumerate() {
        (t.episode, t.tick) = (1, 101 + k as u64);
    }
    let mut b = machine(Scenario::load("s3").unwrap(), real_time(2), saved);
    assert_eq!(b.resume_episode(&shifted), 0);
    assert_eq!(state_after_open(&mut b), (100, 1, 0));
}

/// Opens the next tick; robot 0's (tick, episode, episode tick).
fn state_after_open(m: &mut WorldMachine) -> (u64, u32, u64) {
    open(m);
    let s = state(m, 0);
    (s.header.tick, s.episode, s.episode_tick)
}
