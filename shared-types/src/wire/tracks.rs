//! `Tracks`: the tracker's people, each with a short position history.

use super::{HISTORY, Header, MAX_PEOPLE, WireError, check_capacity, decode_flag};
use crate::domain::Track;
use bytemuck::{Pod, Zeroable};
use glam::DVec2;
use iceoryx2::prelude::ZeroCopySend;

const MESSAGE: &str = "Tracks";

/// One person slot of [`Tracks`].
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default, ZeroCopySend, Pod, Zeroable)]
#[type_name("fonav::wire::TrackSlot")]
pub struct TrackSlot {
    /// Stable identity of the person.
    pub id: u32,
    /// 1 if the slot holds a person, 0 if it is empty (then every other field is ignored).
    pub valid: u32,
    /// How many entries of `history` are used (1..=[`HISTORY`] for a valid slot).
    pub len: u32,
    /// Always 0; keeps `history` 8-byte aligned without compiler-chosen padding.
    pub _pad: u32,
    /// Positions in world metres, `[x, y]`, oldest first; the entry at `len - 1` is the current
    /// position. Entries at `len..` are zero.
    pub history: [[f64; 2]; HISTORY],
}

impl TrackSlot {
    /// The used part of the history.
    pub fn positions(&self) -> &[[f64; 2]] {
        &self.history[..(self.len as usize).min(HISTORY)]
    }

    /// True when every used position is finite (entries at `len..` do not count).
    pub fn is_finite(&self) -> bool {
        self.positions()
            .as_flattened()
            .iter()
            .all(|v| v.is_finite())
    }
}

/// The tracked people of one tick (tracker/world → predictor, MPC).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default, ZeroCopySend, Pod, Zeroable)]
#[type_name("fonav::wire::Tracks")]
pub struct Tracks {
    /// Tick, stamp, schema, source.
    pub header: Header,
    /// Person slots; the valid ones may be anywhere, in any order.
    pub people: [TrackSlot; MAX_PEOPLE],
}

impl Tracks {
    /// Builds the message from domain tracks; see [`fill_from_tracks`](Self::fill_from_tracks).
    pub fn from_tracks(header: Header, tracks: &[Track]) -> Result<Self, WireError> {
        let mut msg = Self::default();
        msg.fill_from_tracks(header, tracks)?;
        Ok(msg)
    }

    /// Overwrites `self` (e.g. a loaned sample) with `tracks`, in order, keeping each track's
    /// last [`HISTORY`] positions. Unused slots are zeroed and marked invalid.
    ///
    /// Fails, leaving `self` unchanged, with `OverCapacity` for more than [`MAX_PEOPLE`] tracks
    /// (people are never dropped silently) and `OutOfRange` for a track with no position.
    pub fn fill_from_tracks(&mut self, header: Header, tracks: &[Track]) -> Result<(), WireError> {
        check_capacity(MESSAGE, "number of tracks", tracks.len(), MAX_PEOPLE)?;
        if let Some(i) = tracks.iter().position(|t| t.history.is_empty()) {
            return Err(WireError::OutOfRange {
                message: MESSAGE,
                field: "history length",
                index: i,
                value: 0.0,
                expected: "at least one position",
            });
        }
        self.header = header;
        for (i, slot) in self.people.iter_mut().enumerate() {
            *slot = TrackSlot::default();
            let Some(track) = tracks.get(i) else { continue };
            let recent = &track.history[track.history.len().saturating_sub(HISTORY)..];
            slot.id = track.id;
            slot.valid = 1;
            slot.len = recent.len() as u32;
            for (dst, p) in slot.history.iter_mut().zip(recent) {
                *dst = [p.x, p.y];
            }
        }
        Ok(())
    }

    /// Checks schema, flags, lengths and unique ids. Empty slots are not inspected. A NaN or
    /// infinite position is not the message's fault but one person's bad measurement:
    /// [`to_tracks`](Self::to_tracks) leaves that person out and keeps the others.
    pub fn validate(&self) -> Result<(), WireError> {
        self.header.validate(MESSAGE)?;
        for (i, slot) in self.people.iter().enumerate() {
            if !decode_flag(MESSAGE, "valid", i, slot.valid)? {
                continue;
            }
            check_capacity(MESSAGE, "history length", slot.len as usize, HISTORY)?;
            if slot.len == 0 {
                return Err(WireError::OutOfRange {
                    message: MESSAGE,
                    field: "history length",
                    index: i,
                    value: 0.0,
                    expected: "at least one position",
                });
            }
            // Quadratic, but over at most 16 slots: cheaper than any set.
            let repeated = self.people[..i]
                .iter()
                .any(|other| other.valid == 1 && other.id == slot.id);
            if repeated {
                return Err(WireError::DuplicateId {
                    message: MESSAGE,
                    id: slot.id,
                });
            }
        }
        Ok(())
    }

    /// The valid slots, in slot order (call [`validate`](Self::validate) first).
    pub fn valid_people(&self) -> impl Iterator<Item = &TrackSlot> {
        self.people.iter().filter(|s| s.valid == 1)
    }

    /// The ids of the valid people whose used history holds a NaN or an infinity.
    pub fn non_finite_ids(&self) -> impl Iterator<Item = u32> + '_ {
        self.valid_people().filter(|s| !s.is_finite()).map(|s| s.id)
    }

    /// Validates, then writes the valid people with finite positions into `out` in slot order,
    /// reusing the `Track`s and their history vectors already there, and returns how many people
    /// it left out for a non-finite position (see [`non_finite_ids`](Self::non_finite_ids)). On
    /// error `out` is left untouched.
    pub fn to_tracks(&self, out: &mut Vec<Track>) -> Result<usize, WireError> {
        self.validate()?;
        let usable = || self.valid_people().filter(|s| s.is_finite());
        let n = usable().count();
        out.truncate(n);
        out.resize_with(n, Track::default);
        for (track, slot) in out.iter_mut().zip(usable()) {
            track.id = slot.id;
            track.history.clear();
            track
                .history
                .extend(slot.positions().iter().map(|&[x, y]| DVec2::new(x, y)));
        }
        Ok(self.valid_people().count() - n)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn track(id: u32, points: &[(f64, f64)]) -> Track {
        Track {
            id,
            history: points.iter().map(|&(x, y)| DVec2::new(x, y)).collect(),
        }
    }

    #[test]
    fn layout_is_stable() {
        // 4 u32 + 8 × 2 f64 = 16 + 128.
        assert_eq!(size_of::<TrackSlot>(), 144);
        // Header 24 + 16 slots × 144.
        assert_eq!(size_of::<Tracks>(), 24 + 16 * 144);
        assert_eq!(size_of::<Tracks>(), 2328);
        assert_eq!(align_of::<Tracks>(), 8);
    }

    #[test]
    fn round_trip_keeps_ids_order_and_last_eight_positions() {
        let long: Vec<(f64, f64)> = (0..10).map(|i| (i as f64, -(i as f64))).collect();
        let tracks = vec![track(7, &[(1.5, 2.0), (1.75, 2.25)]), track(3, &long)];
        let msg = Tracks::from_tracks(Header::at(5, 99, 2), &tracks).unwrap();
        assert_eq!(msg.header.tick, 5);
        assert_eq!(msg.people[0].id, 7);
        assert_eq!(msg.people[0].len, 2);
        assert_eq!(msg.people[0].history[1], [1.75, 2.25]);
        assert_eq!(msg.people[1].len, 8);
        // The oldest two of ten positions are dropped: history starts at (2, -2).
        assert_eq!(msg.people[1].history[0], [2.0, -2.0]);
        assert_eq!(msg.people[1].history[7], [9.0, -9.0]);
        assert_eq!(msg.people[2].valid, 0);

        // Receiving into a buffer with stale content: it is reused and overwritten.
        let mut out = vec![track(1, &[(0.0, 0.0)]); 5];
        assert_eq!(msg.to_tracks(&mut out), Ok(0));
        assert_eq!(out.len(), 2);
        assert_eq!(out[0], tracks[0]);
        assert_eq!(out[1], track(3, &long[2..]));
    }

    #[test]
    fn valid_slots_may_be_sparse() {
        let mut msg = Tracks::from_tracks(Header::at(0, 0, 0), &[track(4, &[(1.0, 1.0)])]).unwrap();
        msg.people.swap(0, 9);
        let mut out = Vec::new();
        msg.to_tracks(&mut out).unwrap();
        assert_eq!(out, vec![track(4, &[(1.0, 1.0)])]);
    }

    #[test]
    fn empty_input_gives_no_people() {
        let msg = Tracks::from_tracks(Header::at(0, 0, 0), &[]).unwrap();
        let mut out = vec![track(1, &[(0.0, 0.0)])];
        msg.to_tracks(&mut out).unwrap();
        assert!(out.is_empty());
    }

    #[test]
    fn too_many_tracks_are_refused_not_dropped() {
        let tracks: Vec<Track> = (0..17).map(|i| track(i, &[(0.0, 0.0)])).collect();
        let err = Tracks::from_tracks(Header::at(0, 0, 0), &tracks).unwrap_err();
        assert!(matches!(
            err,
            WireError::OverCapacity {
                count: 17,
                capacity: 16,
                ..
            }
        ));
        assert!(Tracks::from_tracks(Header::at(0, 0, 0), &tracks[..16]).is_ok());
    }

    #[test]
    fn track_without_position_is_refused() {
        let err = Tracks::from_tracks(
            Header::at(0, 0, 0),
            &[track(1, &[(0.0, 0.0)]), track(2, &[])],
        );
        assert!(matches!(err, Err(WireError::OutOfRange { index: 1, .. })));
    }

    #[test]
    fn bad_messages_are_refused() {
        let good = Tracks::from_tracks(Header::at(0, 0, 0), &[track(1, &[(0.0, 0.0)])]).unwrap();
        assert!(good.validate().is_ok());

        let mut m = good;
        m.header.schema += 1;
        assert!(matches!(
            m.to_tracks(&mut Vec::new()),
            Err(WireError::SchemaMismatch { .. })
        ));

        let mut m = good;
        m.header.schema += 1;
        let mut out = vec![track(9, &[(9.0, 9.0)])];
        assert!(m.to_tracks(&mut out).is_err());
        assert_eq!(out, vec![track(9, &[(9.0, 9.0)])], "untouched on error");

        let mut m = good;
        m.people[0].len = 9;
        assert!(matches!(
            m.validate(),
            Err(WireError::OverCapacity { count: 9, .. })
        ));

        let mut m = good;
        m.people[0].valid = 2;
        assert!(matches!(
            m.validate(),
            Err(WireError::UnknownCode { code: 2, .. })
        ));

        let mut m = good;
        m.people[3] = m.people[0];
        assert!(matches!(
            m.validate(),
            Err(WireError::DuplicateId { id: 1, .. })
        ));

        let mut m = good;
        m.people[0].len = 0;
        assert!(matches!(m.validate(), Err(WireError::OutOfRange { .. })));
    }

    #[test]
    fn a_person_with_a_non_finite_position_is_left_out_and_the_others_kept() {
        let tracks = [
            track(1, &[(0.0, 0.0), (0.5, 0.0)]),
            track(2, &[(3.0, 1.0), (3.0, 1.5)]),
            track(3, &[(6.0, 2.0)]),
        ];
        let mut m = Tracks::from_tracks(Header::at(0, 0, 0), &tracks).unwrap();
        m.people[1].history[0][1] = f64::NAN;
        m.people[2].history[0][0] = f64::NEG_INFINITY;
        assert!(m.validate().is_ok());
        let mut out = Vec::new();
        assert_eq!(m.to_tracks(&mut out), Ok(2));
        assert_eq!(out, vec![tracks[0].clone()]);
        assert_eq!(m.non_finite_ids().collect::<Vec<_>>(), vec![2, 3]);

        // NaN beyond `len` is not part of the message and is ignored.
        let mut m = Tracks::from_tracks(Header::at(0, 0, 0), &tracks).unwrap();
        m.people[0].history[5][0] = f64::NAN;
        assert_eq!(m.to_tracks(&mut out), Ok(0));
        assert_eq!(out.len(), 3);
    }
}
