//! The fleet a state names: which robots' plans of the previous tick belong to it.

use super::*;

#[test]
fn the_next_states_name_the_robots_that_planned_before_their_command() {
    let mut m = machine(
        Scenario::load("s3").unwrap(),
        lockstep(1),
        WorldTotals::default(),
    );
    open(&mut m);
    assert_eq!((state(&m, 0).fleet, state(&m, 1).fleet), (0, 0));
    // Robot 1 answered with a plan, robot 0 without one.
    let mut planned = command(1, 0, 0.5, 0.0);
    planned.planned = true;
    planned.stand_ins = 2;
    m.on_command(command(0, 0, 0.5, 0.0));
    m.on_command(planned);
    m.step();
    // The fleet is set when a tick is stepped, for the states of the next.
    assert_eq!((state(&m, 0).fleet, state(&m, 1).fleet), (0b10, 0b10));
    // No plan at all in tick 1: tick 2's fleet is empty.
    lockstep_tick(&mut m, &[(0, 0.5, 0.0), (1, 0.5, 0.0)]);
    assert_eq!(state(&m, 0).fleet, 0);
    assert_eq!(m.settle().fleet_stand_ins, 2);
}
