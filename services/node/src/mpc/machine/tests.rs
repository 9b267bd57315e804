use super::*;
use fonav_mpc::MpcParams;
use fonav_rt_config::Config;
use fonav_shared_types::geometry::Polygon;
use fonav_shared_types::{ControlOutput, Ellipse, ReferenceSample};
use glam::DVec2;

/// What the fake controller was given at one tick.
#[derive(Debug, Clone, PartialEq)]
struct Seen {
    episode_tick: u64,
    /// (robot id, x of its first planned pose) per fleet plan.
    fleet: Vec<(u32, f64)>,
    people: Vec<u32>,
    /// x of the first obstacle per slot.
    obstacles: Vec<f64>,
    /// Radius of the first obstacle per slot.
    radii: Vec<f64>,
}

/// Records what it is given; its docking index is where it resumed plus one per tick planned.
#[derive(Debug, Default)]
struct Fake {
    resets: usize,
    /// Each reset's goal and first reference sample.
    tasks: Vec<(Pose, DVec2)>,
    resumed: Vec<usize>,
    docking: usize,
    seen: Vec<Seen>,
}

impl Controller for Fake {
    fn name(&self) -> &str {
        "fake"
    }

    fn reset(&mut self, task: &RobotTask, _: &StaticMap) {
        self.resets += 1;
        self.tasks.push((task.goal, task.reference[0].position));
        self.docking = 0;
    }

    fn control(&mut self, obs: &Observation<'_>) -> ControlOutput {
        let first = |s: &Vec<Ellipse>| s.first().map_or(f64::NAN, |e| e.centre.x);
        let radius = |s: &Vec<Ellipse>| s.first().map_or(f64::NAN, |e| e.semi_axes.x);
        self.seen.push(Seen {
            episode_tick: obs.tick,
            fleet: obs
                .fleet
                .iter()
                .map(|p| (p.robot_id, p.states[0].x))
                .collect(),
            people: obs.people.iter().map(|t| t.id).collect(),
            obstacles: obs.obstacles.slots.iter().map(first).collect(),
            radii: obs.obstacles.slots.iter().map(radius).collect(),
        });
        self.docking += 1;
        ControlOutput::new(
            Command::new(0.5, 0.0),
            Some(plan(0, obs.pose.x)),
            Outcome::Solved,
        )
    }
}

impl Resumable for Fake {
    fn docking(&self) -> usize {
        self.docking
    }

    fn resume_at(&mut self, docking: usize) {
        self.resumed.push(docking);
        self.docking = docking;
    }
}

const MS: u64 = 1_000_000;
const T0: u64 = 1_000 * MS;

fn task() -> RobotTask {
    // A straight reference along x, one sample per metre.
    let reference = (0..10)
        .map(|i| ReferenceSample {
            position: DVec2::new(i as f64, 0.0),
            heading: 0.0,
            target_node: 1,
        })
        .collect();
    RobotTask {
        robot_id: 0,
        route: vec![DVec2::ZERO, DVec2::new(9.0, 0.0)],
        reference,
        goal: Pose::new(9.0, 0.0, 0.0),
    }
}

fn map() -> StaticMap {
    StaticMap {
        name: "empty".into(),
        boundary: Polygon::rectangle(DVec2::new(-5.0, -5.0), DVec2::new(15.0, 5.0))
            .expect("a rectangle"),
        obstacles: Vec::new(),
    }
}

fn fallback() -> Fallback {
    super::super::fallback::test_fallback()
}

/// Robot 0 of two, waiting 40 ms for late ellipses in real time.
fn machine(lockstep: bool) -> Machine<Fake> {
    Machine::new(Fake::default(), task(), map(), 2, fallback(), lockstep, 40)
}

fn state(tick: u64, episode: u32, episode_tick: u64) -> StateIn {
    StateIn {
        tick,
        episode,
        episode_tick,
        pose: Pose::new(tick as f64, 0.0, 0.0),
        last: Command::default(),
        done: false,
        docking: 0,
        stamp_ns: 1_000 + tick,
        fleet: 0,
        finished: 0,
    }
}

fn plan(robot_id: u32, x: f64) -> Plan {
    Plan {
        robot_id,
        states: vec![Pose::new(x, 0.0, 0.0)],
        margin_m: 0.0,
    }
}

/// An ellipse set whose slot j holds one circle at x = `x0` + j.
fn ellipses(m: &mut Machine<Fake>, tick: u64, x0: f64) {
    let set = (0..4)
        .map(|j| {
            vec![Ellipse {
                centre: DVec2::new(x0 + j as f64, 0.0),
                semi_axes: DVec2::splat(0.3),
                angle: 0.0,
                weight: 1.0,
            }]
        })
        .collect();
    m.on_ellipses(tick, |f| {
        f.slots = set;
        Ok::<_, ()>(())
    })
    .unwrap();
}

fn tracks(m: &mut Machine<Fake>, tick: u64, people: &[(u32, f64)]) {
    let t: Vec<Track> = people
        .iter()
        .map(|&(id, x)| Track {
            id,
            history: vec![DVec2::new(x, 1.0)],
        })
        .collect();
    m.on_tracks(tick, |out| {
        out.clone_from(&t);
        Ok::<_, ()>(())
    })
    .unwrap();
}

/// Robot `robot`'s plan of `tick`, its first pose at x = `x`.
fn give_plan(m: &mut Machine<Fake>, robot: u32, tick: u64, x: f64) {
    m.on_plan(robot as usize, tick, |p| {
        *p = plan(robot, x);
        Ok::<_, ()>(())
    })
    .unwrap();
}

fn send(step: Step) -> Answer {
    match step {
        Step::Send(a) => a,
        other => panic!("expected an answer, got {other:?}"),
    }
}

#[test]
fn lockstep_waits_for_the_ellipses_of_its_tick() {
    let mut m = machine(true);
    ellipses(&mut m, 6, 60.0);
    m.on_state(&state(7, 0, 7), T0);
    // A second later still: lockstep never gives up on the grouper.
    assert_eq!(m.step(T0 + 1_000 * MS), Step::Waiting);
    ellipses(&mut m, 7, 70.0);
    let a = send(m.step(T0 + 1_000 * MS));
    assert_eq!((a.tick, a.degraded, a.docking), (7, 0, 1));
    assert_eq!(a.plan, Some(plan(0, 7.0)));
    assert_eq!(
        m.controller().seen[0].obstacles,
        vec![70.0, 71.0, 72.0, 73.0]
    );
    assert_eq!(m.step(T0 + 1_001 * MS), Step::Idle(7));
}

#[test]
fn real_time_plans_on_the_shifted_set_once_the_wait_is_over() {
    let mut m = machine(false);
    ellipses(&mut m, 6, 0.0);
    m.on_state(&state(7, 0, 7), T0);
    assert_eq!(m.step(T0 + 40 * MS - 1), Step::Waiting);
    let a = send(m.step(T0 + 40 * MS));
    // One tick old (≤ stale_ticks): slot j is the old slot j + 1, the last one repeated.
    assert_eq!((a.tick, a.degraded), (7, 0));
    assert_eq!(m.controller().seen[0].obstacles, vec![1.0, 2.0, 3.0, 3.0]);
}

#[test]
fn a_prediction_older_than_stale_ticks_degrades_to_constant_velocity_for_each_person() {
    let mut m = machine(false);
    ellipses(&mut m, 5, 0.0);
    // No tracks of tick 7: those of tick 6 (one tick old) are used.
    tracks(&mut m, 6, &[(3, 2.0), (8, 4.0)]);
    m.on_state(&state(7, 0, 7), T0);
    let a = send(m.step(T0 + 40 * MS));
    assert_eq!(a.degraded, 2);
    let seen = &m.controller().seen[0];
    assert_eq!(seen.people, vec![3, 8]);
    // Person 3 standing at x = 2, last seen 1 tick ago: radius 0.3 + min(0.1·(1 + j), 0.25).
    assert_eq!(seen.obstacles, vec![2.0; 4]);
    for (r, want) in seen.radii.iter().zip([0.4, 0.5, 0.55, 0.55]) {
        assert!((r - want).abs() < 1e-12, "{:?}", seen.radii);
    }
    // Fresh ellipses again: nobody degraded.
    ellipses(&mut m, 8, 80.0);
    m.on_state(&state(8, 0, 8), T0 + 200 * MS);
    assert_eq!(send(m.step(T0 + 200 * MS)).degraded, 0);
}

#[test]
fn the_fleet_holds_the_plans_of_the_previous_tick_and_none_at_an_episodes_start() {
    let mut m = machine(true);
    give_plan(&mut m, 0, 4, 0.4);
    give_plan(&mut m, 1, 4, 1.4);
    // Robot 1 already planned tick 5 before this one did.
    give_plan(&mut m, 1, 5, 1.5);
    // A robot outside the fleet of two is ignored.
    give_plan(&mut m, 2, 4, 2.4);
    ellipses(&mut m, 5, 0.0);
    m.on_state(&state(5, 0, 5), T0);
    send(m.step(T0));
    assert_eq!(m.controller().seen[0].fleet, vec![(0, 0.4), (1, 1.4)]);
    // Tick 6 is the first of episode 1: the plans of tick 5 belong to the last episode.
    ellipses(&mut m, 6, 0.0);
    m.on_state(&state(6, 1, 0), T0);
    send(m.step(T0));
    assert_eq!(m.controller().seen[1].fleet, vec![]);
}

#[test]
fn lockstep_waits_for_every_plan_the_state_names_and_real_time_does_not() {
    // Robot 1's plan of tick 4 comes from another host after the state of tick 5.
    for lockstep in [true, false] {
        let mut m = machine(lockstep);
        give_plan(&mut m, 0, 4, 0.4);
        ellipses(&mut m, 5, 0.0);
        m.on_state(
            &StateIn {
                fleet: 0b11,
                ..state(5, 0, 5)
            },
            T0,
        );
        if lockstep {
            assert_eq!(m.step(T0 + 1_000 * MS), Step::Waiting);
            give_plan(&mut m, 1, 4, 1.4);
            send(m.step(T0 + 1_000 * MS));
            assert_eq!(m.controller().seen[0].fleet, vec![(0, 0.4), (1, 1.4)]);
        } else {
            send(m.step(T0));
            assert_eq!(m.controller().seen[0].fleet, vec![(0, 0.4)]);
        }
    }
}

#[test]
fn in_real_time_a_robot_whose_plans_stopped_gets_a_stand_in_unless_it_is_done() {
    for finished in [0, 0b10] {
        let mut m = machine(false);
        give_plan(&mut m, 1, 3, 1.3);
        give_plan(&mut m, 0, 6, 0.6);
        ellipses(&mut m, 7, 0.0);
        m.on_state(
            &StateIn {
                finished,
                ..state(7, 0, 7)
            },
            T0,
        );
        let a = send(m.step(T0));
        assert_eq!(a.stand_ins, usize::from(finished == 0));
        let fleet = &m.controller().seen[0].fleet;
        if finished == 0 {
            // Robot 1's plan of tick 3 is 3 ticks late: a constant-velocity stand-in.
            assert_eq!((fleet.len(), fleet[1].0, m.stand_ins()), (2, 1, 1));
        } else {
            assert_eq!((fleet.clone(), m.stand_ins()), (vec![(0, 0.6)], 0));
        }
    }
}

#[test]
fn a_new_episode_resets_and_resumes_at_the_bases_docking_index() {
    let mut m = machine(true);
    // Reset once for the task, once for the first episode seen.
    ellipses(&mut m, 3, 0.0);
    m.on_state(&state(3, 0, 3), T0);
    assert_eq!(send(m.step(T0)).docking, 1);
    assert_eq!(
        (m.controller().resets, &m.controller().resumed[..]),
        (2, &[0][..])
    );
    ellipses(&mut m, 4, 0.0);
    m.on_state(
        &StateIn {
            docking: 17,
            ..state(4, 1, 0)
        },
        T0,
    );
    let a = send(m.step(T0));
    assert_eq!((a.tick, a.docking), (4, 18));
    assert_eq!(
        (m.controller().resets, &m.controller().resumed[..]),
        (3, &[0, 17][..])
    );
    assert_eq!(m.controller().seen[1].episode_tick, 0);
}

#[test]
fn a_replayed_tick_resets_and_is_planned_but_an_answered_one_is_not() {
    let mut m = machine(true);
    ellipses(&mut m, 9, 0.0);
    m.on_state(&state(9, 0, 9), T0);
    send(m.step(T0));
    // The same tick again: already answered, same episode, no reset.
    m.on_state(&state(9, 0, 9), T0);
    assert_eq!(m.step(T0), Step::Idle(9));
    assert_eq!(m.controller().resets, 2);
    // A restarted world replays the episode from tick 5, the base at docking index 4.
    ellipses(&mut m, 5, 0.0);
    m.on_state(
        &StateIn {
            docking: 4,
            ..state(5, 0, 5)
        },
        T0,
    );
    let a = send(m.step(T0));
    assert_eq!((a.tick, a.docking), (5, 5));
    assert_eq!(
        (m.controller().resets, &m.controller().resumed[..]),
        (3, &[0, 4][..])
    );
    // A world that resumed the episode after its death publishes tick 5 again, stamped anew:
    // it is answered again, from the docking index its journal kept.
    m.on_state(
        &StateIn {
            docking: 5,
            stamp_ns: 9_999,
            ..state(5, 0, 5)
        },
        T0,
    );
    let a = send(m.step(T0));
    assert_eq!(a.tick, 5);
    assert_eq!(
        (m.controller().resets, &m.controller().resumed[..]),
        (4, &[0, 4, 5][..])
    );
}

#[test]
fn a_done_robot_is_not_planned() {
    let mut m = machine(false);
    ellipses(&mut m, 3, 0.0);
    m.on_state(
        &StateIn {
            done: true,
            ..state(3, 0, 3)
        },
        T0,
    );
    assert_eq!(m.step(T0 + 1_000 * MS), Step::Idle(0));
    assert!(m.controller().seen.is_empty());
}

#[test]
fn the_mpc_resumes_at_the_docking_index_within_its_reference() {
    let cfg = Config::builder().build().expect("the default config");
    let mpc = Mpc::new(MpcParams::from_config(&cfg));
    let mut m = Machine::new(mpc, task(), map(), 1, fallback(), true, 40);
    let at = |docking| StateIn {
        docking,
        ..state(0, 0, 0)
    };
    m.on_state(&at(3), T0);
    assert_eq!(m.controller().docking(), 3);
    // Past the reference's 10 samples: its last one. (Episode 1 so that it resets again.)
    m.on_state(
        &StateIn {
            episode: 1,
            ..at(50)
        },
        T0,
    );
    assert_eq!(m.controller().docking(), 9);
}

#[test]
fn a_route_from_a_bridge_is_the_task_from_its_episode_on() {
    let mut m = machine(true);
    m.on_state(&state(0, 0, 0), T0);
    // From episode 1: 6 m north, sampled every 0.5 m.
    m.on_route(1, vec![DVec2::ZERO, DVec2::new(0.0, 6.0)], 0.5);
    m.on_state(&state(1, 0, 1), T0);
    m.on_state(&state(2, 1, 0), T0);
    let tasks = &m.controller().tasks;
    // Built with the mission's task, reset at the first state, then the route's at episode 1.
    assert_eq!(tasks.len(), 3);
    assert_eq!(tasks[1].0.position(), DVec2::new(9.0, 0.0));
    let (goal, first) = tasks[2];
    assert_eq!(goal.position(), DVec2::new(0.0, 6.0));
    assert!((goal.theta - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
    assert!(first.distance(DVec2::new(0.0, 0.5)) < 1e-9);
}
