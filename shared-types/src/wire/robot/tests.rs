//! Layouts, round trips and refusals of the per-robot messages.

use super::*;

#[test]
fn layouts_are_stable() {
    assert_eq!(size_of::<WirePose>(), 24);
    // Header 24 + 2 u32 + pose 24 + 2 f64 + 2 u32 + u64 + 2 u32.
    assert_eq!(size_of::<RobotState>(), 96);
    // Header 24 + 2 u32 + 21 poses × 24.
    assert_eq!(size_of::<PlanMsg>(), 32 + 21 * 24);
    assert_eq!(size_of::<PlanMsg>(), 536);
    // Header 24 + 8 u32 + 2 f64: no padding (bytemuck's Pod derive refuses any).
    assert_eq!(size_of::<CommandMsg>(), 72);
    for align in [
        align_of::<RobotState>(),
        align_of::<PlanMsg>(),
        align_of::<CommandMsg>(),
    ] {
        assert_eq!(align, 8);
    }
}

#[test]
fn robot_state_round_trip() {
    let h = Header::at(11, 0, 0);
    let pose = Pose::new(1.5, -2.25, 0.5);
    let msg = RobotState::new(h, 3, pose, Command::new(0.8, -0.125), true);
    assert_eq!(msg.done, 1);
    assert_eq!(msg.to_parts(), Ok((pose, Command::new(0.8, -0.125), true)));

    let mut bad = msg;
    bad.done = 7;
    assert!(matches!(
        bad.validate(),
        Err(WireError::UnknownCode { code: 7, .. })
    ));
    let mut bad = msg;
    bad.pose.theta = f64::NAN;
    assert!(matches!(bad.validate(), Err(WireError::NonFinite { .. })));
    let mut bad = msg;
    bad.header.schema = super::super::SCHEMA_VERSION + 1;
    assert!(matches!(
        bad.validate(),
        Err(WireError::SchemaMismatch { .. })
    ));
}

#[test]
fn plan_round_trip() {
    let states: Vec<Pose> = (0..SLOTS)
        .map(|i| Pose::new(i as f64 * 0.25, 1.0, -0.5))
        .collect();
    let plan = Plan {
        robot_id: 2,
        states,
        margin_m: 0.0,
    };
    let msg = PlanMsg::from_plan(Header::at(1, 0, 0), &plan).unwrap();
    assert_eq!(msg.n_states, 21);
    assert_eq!(
        msg.states[20],
        WirePose {
            x: 5.0,
            y: 1.0,
            theta: -0.5
        }
    );
    let mut out = Plan {
        robot_id: 0,
        states: vec![Pose::default(); 40],
        margin_m: 0.0,
    };
    msg.to_plan(&mut out).unwrap();
    assert_eq!(out, plan);

    // A short plan keeps its length.
    let short = Plan {
        robot_id: 5,
        states: vec![Pose::new(1.0, 2.0, 3.0)],
        margin_m: 0.0,
    };
    let msg = PlanMsg::from_plan(Header::at(1, 0, 0), &short).unwrap();
    msg.to_plan(&mut out).unwrap();
    assert_eq!(out, short);
}

#[test]
fn bad_plans_are_refused() {
    let long = Plan {
        robot_id: 1,
        states: vec![Pose::default(); SLOTS + 1],
        margin_m: 0.0,
    };
    assert!(matches!(
        PlanMsg::from_plan(Header::at(0, 0, 0), &long),
        Err(WireError::OverCapacity { count: 22, .. })
    ));
    let good = PlanMsg::from_plan(
        Header::at(0, 0, 0),
        &Plan {
            robot_id: 1,
            states: vec![Pose::default(); 3],
            margin_m: 0.0,
        },
    )
    .unwrap();
    let mut m = good;
    m.n_states = 30;
    assert!(matches!(m.validate(), Err(WireError::OverCapacity { .. })));
    let mut m = good;
    m.states[2].y = f64::NEG_INFINITY;
    let mut out = Plan::default();
    assert!(matches!(
        m.to_plan(&mut out),
        Err(WireError::NonFinite { index: 2, .. })
    ));
    assert_eq!(out, Plan::default(), "untouched on error");
    // Garbage beyond n_states is not part of the plan.
    let mut m = good;
    m.states[10].x = f64::NAN;
    assert!(m.validate().is_ok());
    let mut m = good;
    m.header.schema = 0;
    assert!(matches!(
        m.validate(),
        Err(WireError::SchemaMismatch { .. })
    ));
}

#[test]
fn outcome_codes_round_trip() {
    let all = [
        Outcome::Solved,
        Outcome::IterationLimit,
        Outcome::DeadlineBestIterate,
        Outcome::ShiftedPlan,
        Outcome::Brake,
        Outcome::TurnInPlace,
    ];
    for (i, o) in all.into_iter().enumerate() {
        assert_eq!(outcome_code(o), i as u32);
        assert_eq!(outcome_from_code(i as u32), Some(o));
    }
    assert_eq!(outcome_from_code(6), None);
}

#[test]
fn command_round_trip() {
    let msg = CommandMsg::new(
        Header::at(42, 0, 0),
        4,
        Command::new(0.5, 0.25),
        Outcome::ShiftedPlan,
    );
    assert_eq!(msg.outcome, 3);
    assert_eq!(msg.header.tick, 42);
    assert_eq!(
        msg.to_parts(),
        Ok((
            Command::new(0.5, 0.25),
            Outcome::ShiftedPlan,
            Intervention::None
        ))
    );
    let filtered = msg.with_safety(Intervention::Unavoidable);
    assert_eq!(filtered.safety, 2);
    assert_eq!(
        filtered.to_parts().map(|p| p.2),
        Ok(Intervention::Unavoidable)
    );
    let evaded = msg.with_safety(Intervention::Evaded);
    assert_eq!(evaded.safety, 3);
    assert_eq!(evaded.to_parts().map(|p| p.2), Ok(Intervention::Evaded));
    let mut bad = msg;
    bad.outcome = 9;
    assert!(matches!(
        bad.validate(),
        Err(WireError::UnknownCode { code: 9, .. })
    ));
    let mut bad = msg;
    bad.safety = 4;
    assert!(matches!(
        bad.validate(),
        Err(WireError::UnknownCode {
            field: "safety",
            code: 4,
            ..
        })
    ));
    // SCP unless marked; PANOC is code 1; an unknown solver is refused.
    assert_eq!(msg.solver(), Ok(MpcSolver::ScpClarabel));
    let panoc = msg.with_solver(MpcSolver::Panoc);
    assert_eq!((panoc.solver, panoc.solver()), (1, Ok(MpcSolver::Panoc)));
    let mut bad = msg;
    bad.solver = 2;
    assert!(matches!(
        bad.validate(),
        Err(WireError::UnknownCode {
            field: "solver",
            code: 2,
            ..
        })
    ));
    assert_eq!((msg.planned, msg.with_plan_sent(true).planned), (0, 1));
    let mut bad = msg;
    bad.planned = 2;
    assert!(matches!(
        bad.validate(),
        Err(WireError::UnknownCode {
            field: "planned",
            code: 2,
            ..
        })
    ));
    let mut bad = msg;
    bad.v = f64::NAN;
    assert!(matches!(bad.validate(), Err(WireError::NonFinite { .. })));
    let mut bad = msg;
    bad.header.schema = 0;
    assert!(matches!(
        bad.validate(),
        Err(WireError::SchemaMismatch { .. })
    ));
}

#[test]
fn messages_cross_a_link_as_their_bytes() {
    // A link between hosts sends `bytes_of` and rebuilds with `pod_read_unaligned`: every byte
    // pattern is a valid message (no bool, no enum), and validation then decides.
    let state = RobotState::new(
        Header::at(7, 99, 3),
        2,
        Pose::new(1.0, 2.0, 0.5),
        Command::new(0.4, 0.1),
        false,
    )
    .with_fleet(0b101, 0b010);
    let bytes = bytemuck::bytes_of(&state);
    assert_eq!(bytes.len(), 96);
    let back: RobotState = bytemuck::pod_read_unaligned(bytes);
    assert_eq!(back, state);
    assert_eq!((back.fleet, back.finished), (5, 2));
    let cmd = CommandMsg::new(
        Header::at(7, 0, 1),
        2,
        Command::new(0.3, 0.0),
        Outcome::Solved,
    )
    .with_plan_sent(true);
    let back: CommandMsg = bytemuck::pod_read_unaligned(bytemuck::bytes_of(&cmd));
    assert_eq!(back.to_parts(), cmd.to_parts());
    assert_eq!(back.planned, 1);
}
