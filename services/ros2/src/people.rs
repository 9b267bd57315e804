//! People in: a tracker's message → fonav's [`Track`]s, one position per tick.
//!
//! A ROS 2 tracker publishes at its own rate, but the predictor wants positions at tick spacing
//! (`timing.tick_s`); the bridge therefore samples the latest message once per tick. A person
//! seen for the first time gets a history extrapolated back along the tracker's velocity, so
//! the predictor sees their motion at once instead of a standing person for the first second.

use crate::msg::{People, RosMessage};
use fonav_shared_types::Track;
use fonav_shared_types::wire::{HISTORY, MAX_PEOPLE};
use glam::DVec2;
use serde::de::DeserializeOwned;
use std::collections::HashMap;

/// One person as a tracker reports them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PersonIn<'m> {
    /// The tracker's identity (stable while the person stays tracked).
    pub key: &'m str,
    /// Position in the message's frame, m.
    pub position: DVec2,
    /// Velocity, m/s.
    pub velocity: DVec2,
}

/// Turns one tracker message type into people: implement it to take another tracker's
/// messages (e.g. `spencer_tracking_msgs`, `hunav_msgs`) without touching the bridge.
pub trait PeopleAdapter {
    /// The message type on the people topic.
    type Message: RosMessage + DeserializeOwned + 'static;

    /// The frame the message's positions are in.
    fn frame<'m>(&self, msg: &'m Self::Message) -> &'m str;

    /// Calls `each` for every person in the message.
    fn for_each_person<'m>(&self, msg: &'m Self::Message, each: &mut dyn FnMut(PersonIn<'m>));
}

/// `people_msgs/msg/People`: a person's `name` is their key.
#[derive(Debug, Clone, Copy, Default)]
pub struct PeopleMsgAdapter;

impl PeopleAdapter for PeopleMsgAdapter {
    type Message = People;

    fn frame<'m>(&self, msg: &'m People) -> &'m str {
        &msg.header.frame_id
    }

    fn for_each_person<'m>(&self, msg: &'m People, each: &mut dyn FnMut(PersonIn<'m>)) {
        for p in &msg.people {
            each(PersonIn {
                key: &p.name,
                position: DVec2::new(p.position.x, p.position.y),
                velocity: DVec2::new(p.velocity.x, p.velocity.y),
            });
        }
    }
}

/// What one tick's sample of people did.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Sampled {
    /// People left out for a non-finite position or velocity.
    pub non_finite: usize,
    /// People left out beyond [`MAX_PEOPLE`] (the farthest from the robot).
    pub over_capacity: usize,
    /// People left out because their key came twice in one message (the first is kept).
    pub duplicate: usize,
}

/// Per-person histories at tick spacing, keyed by the tracker's identity.
#[derive(Debug, Default)]
pub struct PeopleTracks {
    ids: HashMap<String, u32>,
    next_id: u32,
    tracks: Vec<Track>,
    /// Last tick's tracks while a sample takes their histories (a reused buffer).
    previous: Vec<Track>,
}

impl PeopleTracks {
    /// No one tracked yet.
    pub fn new() -> Self {
        Self {
            next_id: 1,
            ..Self::default()
        }
    }

    /// This tick's tracks (after [`sample`](Self::sample) or [`clear`](Self::clear)).
    pub fn tracks(&self) -> &[Track] {
        &self.tracks
    }

    /// Nobody this tick (stale or no tracker): the histories are forgotten too, since a gap
    /// would put two positions a tick apart that are not.
    pub fn clear(&mut self) {
        self.previous.clear();
        self.tracks.clear();
    }

    /// Takes this tick's positions from `people`: a known person's history grows by one
    /// position, a new person's is extrapolated back along their velocity (`tick_s` apart),
    /// and someone no longer reported is dropped. At most [`MAX_PEOPLE`], the nearest to
    /// `robot` first.
    pub fn sample<'m>(
        &mut self,
        people: impl IntoIterator<Item = PersonIn<'m>>,
        robot: DVec2,
        tick_s: f64,
    ) -> Sampled {
        let mut out = Sampled::default();
        std::mem::swap(&mut self.tracks, &mut self.previous);
        self.tracks.clear();
        for p in people {
            if !(p.position.is_finite() && p.velocity.is_finite()) {
                out.non_finite += 1;
                continue;
            }
            let id = match self.ids.get(p.key) {
                Some(&id) => id,
                None => {
                    let id = self.next_id;
                    self.next_id = self.next_id.wrapping_add(1).max(1);
                    self.ids.insert(p.key.to_owned(), id);
                    id
                }
            };
            if self.tracks.iter().any(|t| t.id == id) {
                out.duplicate += 1;
                continue;
            }
            let known = self.previous.iter_mut().find(|t| t.id == id);
            let history = match known.map(|t| std::mem::take(&mut t.history)) {
                Some(mut h) if !h.is_empty() => {
                    if h.len() == HISTORY {
                        h.remove(0);
                    }
                    h.push(p.position);
                    h
                }
                _ => (0..HISTORY)
                    .map(|j| p.position - p.velocity * (tick_s * (HISTORY - 1 - j) as f64))
                    .collect(),
            };
            self.tracks.push(Track { id, history });
        }
        if self.tracks.len() > MAX_PEOPLE {
            let d = |t: &Track| t.current().map_or(f64::INFINITY, |c| c.distance(robot));
            self.tracks.sort_by(|a, b| d(a).total_cmp(&d(b)));
            out.over_capacity = self.tracks.len() - MAX_PEOPLE;
            self.tracks.truncate(MAX_PEOPLE);
        }
        self.previous.clear();
        // Names never seen again would pile up over a long run; keep only the current ones.
        if self.ids.len() > 4 * MAX_PEOPLE {
            let live: std::collections::HashSet<u32> = self.tracks.iter().map(|t| t.id).collect();
            self.ids.retain(|_, id| live.contains(id));
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn person(key: &str, x: f64, vx: f64) -> PersonIn<'_> {
        PersonIn {
            key,
            position: DVec2::new(x, 0.0),
            velocity: DVec2::new(vx, 0.0),
        }
    }

    #[test]
    fn a_new_walker_gets_a_history_back_along_their_velocity() {
        let mut t = PeopleTracks::new();
        t.sample([person("a", 5.0, 1.0)], DVec2::ZERO, 0.2);
        let h = &t.tracks()[0].history;
        assert_eq!(h.len(), HISTORY);
        // 1 m/s at 0.2 s ticks: 0.2 m apart, ending where they are now.
        assert!((h[HISTORY - 1].x - 5.0).abs() < 1e-12);
        assert!((h[HISTORY - 2].x - 4.8).abs() < 1e-12);
        assert!((h[0].x - (5.0 - 0.2 * (HISTORY - 1) as f64)).abs() < 1e-12);
    }

    #[test]
    fn a_known_walker_keeps_their_id_and_grows_one_position_per_tick() {
        let mut t = PeopleTracks::new();
        t.sample(
            [person("a", 0.0, 0.0), person("b", 3.0, 0.0)],
            DVec2::ZERO,
            0.2,
        );
        let id_b = t.tracks()[1].id;
        t.sample([person("b", 3.5, 0.0)], DVec2::ZERO, 0.2);
        assert_eq!(t.tracks().len(), 1, "a is no longer reported");
        assert_eq!(t.tracks()[0].id, id_b);
        let h = &t.tracks()[0].history;
        assert_eq!(h.len(), HISTORY);
        assert_eq!(h[HISTORY - 1].x, 3.5);
        assert_eq!(h[HISTORY - 2].x, 3.0);
    }

    #[test]
    fn non_finite_and_repeated_people_are_left_out_and_the_farthest_beyond_capacity() {
        let mut t = PeopleTracks::new();
        let keys: Vec<String> = (0..MAX_PEOPLE + 2).map(|i| format!("p{i}")).collect();
        let mut people: Vec<PersonIn> = keys
            .iter()
            .enumerate()
            .map(|(i, k)| person(k, i as f64, 0.0))
            .collect();
        people.push(person("bad", f64::NAN, 0.0));
        people.push(person("p0", 0.5, 0.0));
        let s = t.sample(people, DVec2::ZERO, 0.2);
        assert_eq!(
            s,
            Sampled {
                non_finite: 1,
                over_capacity: 2,
                duplicate: 1,
            }
        );
        assert_eq!(t.tracks().len(), MAX_PEOPLE);
        let farthest = t.tracks().iter().filter_map(|t| t.current()).map(|c| c.x);
        assert_eq!(farthest.fold(0.0, f64::max), (MAX_PEOPLE - 1) as f64);
    }
}
