//! What a warm MPC tick allocates: a counting global allocator around `Mpc::control` in a
//! closed loop down an aisle of shelves, a person walking at the robot and another robot's plan
//! in view. With the Clarabel solvers built for the problem's pattern, QP assembly and data
//! updates allocate nothing; what is left is the plan the tick publishes, and one allocation
//! per QP inside Clarabel's `solve` (its timers), which fonav cannot reach.

use fonav_mpc::{Mpc, MpcParams};
use fonav_rt_config::Config;
use fonav_shared_types::kinematics::rk4_step;
use fonav_shared_types::{
    Command, Controller, Ellipse, Observation, ObstacleForecast, Plan, Polygon, Pose, Prediction,
    ReferenceSample, RobotTask, StaticMap, Track,
};
use glam::DVec2;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

/// Counts the allocations of the thread that switched counting on (the test harness's other
/// threads keep allocating freely).
struct Counting;

thread_local! {
    static ON: Cell<bool> = const { Cell::new(false) };
    static COUNT: Cell<usize> = const { Cell::new(0) };
}

fn count() {
    if ON.with(Cell::get) {
        COUNT.with(|c| c.set(c.get() + 1));
    }
}

// SAFETY: every call is forwarded to the system allocator unchanged; only a counter moves.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        // SAFETY: the caller's contract, passed on.
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        count();
        // SAFETY: as above.
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        // SAFETY: as above.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: as above.
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

/// Allocations `f` made on this thread, and its result.
fn allocations<R>(f: impl FnOnce() -> R) -> (usize, R) {
    COUNT.with(|c| c.set(0));
    ON.with(|o| o.set(true));
    let r = f();
    ON.with(|o| o.set(false));
    (COUNT.with(Cell::get), r)
}

/// A 30 m aisle along x between two rows of shelves (|y| ≥ 1.2).
fn scene() -> (RobotTask, StaticMap) {
    let reference = (0..=300)
        .map(|i| ReferenceSample {
            position: DVec2::new(0.1 * i as f64, 0.0),
            heading: 0.0,
            target_node: 1,
        })
        .collect();
    let task = RobotTask {
        robot_id: 0,
        route: vec![DVec2::ZERO, DVec2::new(30.0, 0.0)],
        reference,
        goal: Pose::new(30.0, 0.0, 0.0),
    };
    let shelf = |x: f64, y0: f64, y1: f64| {
        Polygon::rectangle(DVec2::new(x, y0), DVec2::new(x + 2.0, y1)).expect("shelf")
    };
    let obstacles = (0..10)
        .flat_map(|i| {
            [
                shelf(3.0 * i as f64, 1.2, 2.0),
                shelf(3.0 * i as f64, -2.0, -1.2),
            ]
        })
        .collect();
    let map = StaticMap {
        name: "aisle".into(),
        boundary: Polygon::rectangle(DVec2::new(-5.0, -5.0), DVec2::new(35.0, 5.0))
            .expect("boundary"),
        obstacles,
    };
    (task, map)
}

/// The person at tick t: walking down the aisle at the robot, 0.5 m off its line.
fn person(t: f64) -> DVec2 {
    DVec2::new(14.0 - 0.8 * t, 0.5)
}

/// What one tick did: allocations, solvers built, QPs solved, whether it published a plan.
struct Tick {
    allocations: usize,
    built: usize,
    qps: usize,
    plan: bool,
}

/// One 12 s episode down the aisle from the start, the person walking at the robot and the
/// other robot's plan in the next lane.
fn episode(mpc: &mut Mpc, p: &MpcParams) -> (Vec<Tick>, Pose) {
    let (task, map) = scene();
    mpc.reset(&task, &map);
    let (mut pose, mut last) = (Pose::default(), Command::default());
    let mut tracks = vec![Track {
        id: 1,
        history: Vec::with_capacity(16),
    }];
    let mut forecast = ObstacleForecast {
        slots: vec![Vec::with_capacity(1); p.n + 1],
    };
    let fleet = [Plan {
        robot_id: 1,
        states: (0..=p.n)
            .map(|k| Pose::new(20.0 - 0.1 * k as f64, -0.6, std::f64::consts::PI))
            .collect(),
        margin_m: 0.0,
    }];
    let prediction = Prediction::default();
    let mut ticks = Vec::with_capacity(60);
    for tick in 0..60u64 {
        let t = tick as f64 * p.ts;
        let h = &mut tracks[0].history;
        h.clear();
        h.extend((0..8).rev().map(|j| person(t - j as f64 * p.ts)));
        for (k, slot) in forecast.slots.iter_mut().enumerate() {
            slot.clear();
            slot.push(Ellipse {
                centre: person(t + k as f64 * p.ts),
                semi_axes: DVec2::splat(0.25 + 0.02 * k as f64),
                angle: 0.0,
                weight: 1.0,
            });
        }
        let obs = Observation {
            tick,
            pose,
            last_command: last,
            people: &tracks,
            obstacles: &forecast,
            prediction: &prediction,
            fleet: &fleet,
            people_age_s: 0.0,
        };
        let (built, solved) = mpc.qp_counts();
        let (allocations, out) = allocations(|| mpc.control(&obs));
        let (now_built, now_solved) = mpc.qp_counts();
        ticks.push(Tick {
            allocations,
            built: now_built - built,
            qps: now_solved - solved,
            plan: out.plan.is_some(),
        });
        last = out.command;
        pose = rk4_step(pose, last, p.ts);
    }
    (ticks, pose)
}

#[test]
fn a_warm_tick_allocates_only_the_plan_it_publishes_and_clarabels_timers() {
    let p = MpcParams::from_config(&Config::default_config());
    let mut mpc = Mpc::new(p.clone());
    // The first drive grows every buffer and builds the solvers; the second is warm.
    let (first, _) = episode(&mut mpc, &p);
    let (second, end) = episode(&mut mpc, &p);
    assert!(end.x > 10.0, "the robot drove {:.1} m", end.x);
    let builds = |e: &[Tick]| e.iter().map(|t| t.built).sum::<usize>();
    assert!(builds(&first) > 0, "the first drive built no solver");
    // Solvers are built when the rows' shape changes (a band of steps needs more slots, or
    // many stand idle): 6 ticks of 60 here; before, every QP built one.
    let building = second.iter().filter(|t| t.built > 0).count();
    assert!(building <= 10, "{building} of 60 warm ticks built a solver");
    // Tick 0 follows `reset`, which drops the last plan and other buffers of an episode.
    for (i, t) in second
        .iter()
        .enumerate()
        .skip(1)
        .filter(|(_, t)| t.built == 0)
    {
        // The plan's states in the output (a `Vec` the caller owns), and one per QP inside
        // Clarabel's solve: its timers drop and rebuild a nested map each call.
        assert_eq!(t.allocations, usize::from(t.plan) + t.qps, "tick {i}");
    }
}
