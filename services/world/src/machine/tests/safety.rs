//! The safety filter's intervention as the world books it.

use super::*;
use fonav_shared_types::Intervention;

#[test]
fn a_filtered_command_is_counted_and_booked_in_the_record() {
    // Robot 0's command was replaced by its safety filter, robot 1's not: one safety tick in
    // the totals, and the record books it on robot 0 only.
    let mut m = machine(short("s3", 1.0), lockstep(1), WorldTotals::default());
    open(&mut m);
    let filtered = CommandMsg::new(
        Header::at(0, 0, 0),
        0,
        Command::new(0.1, 0.0),
        Outcome::Solved,
    )
    .with_safety(Intervention::Replaced);
    assert_eq!(
        m.on_command(CommandIn::decode(0, &filtered)),
        Received::Taken
    );
    assert_eq!(m.on_command(command(1, 0, 0.5, 0.0)), Received::Taken);
    assert_eq!(m.poll(T0).unwrap(), Poll::Complete);
    let mut record = m.step();
    while record.is_none() {
        record = lockstep_tick(&mut m, &[(0, 0.1, 0.0), (1, 0.5, 0.0)]);
    }
    let record = record.expect("the 1 s episode ends");
    assert_eq!(m.settle().safety_ticks, 1);
    assert_eq!(
        record.robots[0].safety.get(&Intervention::Replaced),
        Some(&1)
    );
    assert!(record.robots[1].safety.is_empty());
}
