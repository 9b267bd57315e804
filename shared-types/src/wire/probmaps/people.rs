//! The decoded side of a stack header: [`PersonMaps`] per track in, [`PersonMaps`] per track
//! out, and the [`MapStack`] view of the slice behind it.

use super::{
    CropGeometry, MESSAGE, ProbMapStackHeader, TRACK_CONSTANT_VELOCITY, TRACK_DROPPED,
    TRACK_MAPPED, TRACK_STANDING, out_of_range,
};
use crate::domain::Track;
use crate::map_stack::{MapStack, PersonMaps};
use crate::raster::Grid;
use crate::wire::{Header, MAX_PEOPLE, WireError, check_capacity};
use glam::DVec2;

impl CropGeometry {
    /// Person `id`'s crop on `grid`; `slot` is for the error when a side does not fit a `u32`.
    fn from_grid(id: u32, grid: &Grid, slot: usize) -> Result<Self, WireError> {
        let side = |n: usize| {
            u32::try_from(n).map_err(|_| out_of_range("width/height", slot, n as f64, "< 2^32"))
        };
        Ok(Self {
            id,
            width: side(grid.width)?,
            height: side(grid.height)?,
            _pad: 0,
            min_x: grid.min.x,
            min_y: grid.min.y,
            resolution: grid.resolution,
        })
    }

    /// The crop's grid (call [`ProbMapStackHeader::validate`] first: this does not check it).
    pub fn grid(&self) -> Grid {
        Grid {
            min: DVec2::new(self.min_x, self.min_y),
            resolution: self.resolution,
            width: self.width as usize,
            height: self.height as usize,
        }
    }
}

impl ProbMapStackHeader {
    /// Builds the header; see [`fill_from_people`](Self::fill_from_people).
    pub fn from_people(
        header: Header,
        maps_per_person: usize,
        people: &[PersonMaps],
        tracks: &[Track],
    ) -> Result<Self, WireError> {
        let mut msg = Self::default();
        msg.fill_from_people(header, maps_per_person, people, tracks)?;
        Ok(msg)
    }

    /// Overwrites `self` with what became of each of `tracks` (`people[i]` of `tracks[i]`):
    /// one status per track and, for every [`PersonMaps::Mapped`] one, its crop in the next
    /// slot of `people`, named by the track's id. `maps_per_person` is N of the slice.
    ///
    /// Fails, leaving `self` unchanged, with `OverCapacity` for more than [`MAX_PEOPLE`]
    /// tracks, `OutOfRange` when `people` and `tracks` differ in length, and whatever
    /// [`validate`](Self::validate) refuses (crops of different shapes, a bad resolution, two
    /// crops of one id): the receiver would refuse the stack anyway.
    pub fn fill_from_people(
        &mut self,
        header: Header,
        maps_per_person: usize,
        people: &[PersonMaps],
        tracks: &[Track],
    ) -> Result<(), WireError> {
        check_capacity(MESSAGE, "number of tracks", people.len(), MAX_PEOPLE)?;
        if people.len() != tracks.len() {
            return Err(out_of_range(
                "n_tracks",
                0,
                people.len() as f64,
                "one PersonMaps per track",
            ));
        }
        let maps_per_person = u32::try_from(maps_per_person)
            .map_err(|_| out_of_range("maps_per_person", 0, maps_per_person as f64, "< 2^32"))?;
        let mut msg = Self {
            header,
            maps_per_person,
            n_tracks: people.len() as u32,
            ..Self::default()
        };
        let mut k = 0;
        for (i, (p, t)) in people.iter().zip(tracks).enumerate() {
            msg.track_status[i] = match p {
                PersonMaps::Dropped => TRACK_DROPPED,
                PersonMaps::Standing => TRACK_STANDING,
                PersonMaps::ConstantVelocity => TRACK_CONSTANT_VELOCITY,
                PersonMaps::Mapped(g) => {
                    msg.people[k] = CropGeometry::from_grid(t.id, g, k)?;
                    k += 1;
                    TRACK_MAPPED
                }
            };
        }
        msg.n_people = k as u32;
        msg.validate()?;
        *self = msg;
        Ok(())
    }

    /// Inference failed: every mapped track falls back to constant velocity and the stack
    /// carries no maps (an empty slice), so the consumer still predicts everyone.
    pub fn drop_maps(&mut self) {
        for s in &mut self.track_status[..(self.n_tracks as usize).min(MAX_PEOPLE)] {
            if *s == TRACK_MAPPED {
                *s = TRACK_CONSTANT_VELOCITY;
            }
        }
        self.n_people = 0;
        self.people = [CropGeometry::default(); MAX_PEOPLE];
    }

    /// Decodes what became of each of the `n_tracks` tracks into `out` (cleared first, its
    /// allocation kept), after [`validate`](Self::validate).
    pub fn to_people(&self, out: &mut Vec<PersonMaps>) -> Result<(), WireError> {
        self.validate()?;
        self.decode_people(out)
    }

    /// A received stack in one check: [`validate_with_payload`](Self::validate_with_payload),
    /// then the tracks' [`PersonMaps`] into `out` (as [`to_people`](Self::to_people)) and the
    /// slice as a [`MapStack`].
    pub fn decode<'a>(
        &self,
        payload: &'a [f32],
        out: &mut Vec<PersonMaps>,
    ) -> Result<MapStack<'a>, WireError> {
        self.validate_with_payload(payload.len())?;
        self.decode_people(out)?;
        Ok(self.map_stack(payload))
    }

    /// The decoding behind [`to_people`](Self::to_people), on a validated header.
    fn decode_people(&self, out: &mut Vec<PersonMaps>) -> Result<(), WireError> {
        out.clear();
        let mut crops = self.used_people().iter();
        for (index, &code) in self.track_status[..self.n_tracks as usize]
            .iter()
            .enumerate()
        {
            let unknown = WireError::UnknownCode {
                message: MESSAGE,
                field: "track_status",
                index,
                code,
            };
            out.push(match code {
                TRACK_DROPPED => PersonMaps::Dropped,
                TRACK_STANDING => PersonMaps::Standing,
                TRACK_CONSTANT_VELOCITY => PersonMaps::ConstantVelocity,
                // `validate` checked that there is one crop per mapped track.
                TRACK_MAPPED => PersonMaps::Mapped(crops.next().ok_or(unknown)?.grid()),
                _ => return Err(unknown),
            });
        }
        Ok(())
    }

    /// The slice behind this header as a [`MapStack`] (check it with
    /// [`validate_with_payload`](Self::validate_with_payload) first).
    pub fn map_stack<'a>(&self, payload: &'a [f32]) -> MapStack<'a> {
        let (h, w) = self.map_shape();
        MapStack {
            maps: payload,
            maps_per_person: self.maps_per_person as usize,
            map_len: h * w,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn track(id: u32) -> Track {
        Track {
            id,
            history: vec![DVec2::new(f64::from(id), 0.0)],
        }
    }

    fn grid(min_x: f64, min_y: f64) -> Grid {
        Grid::new(DVec2::new(min_x, min_y), 0.2, 64, 64)
    }

    /// Tracks 3, 8, 5: 3 and 5 have maps, 8 stands still.
    fn three() -> (Vec<PersonMaps>, Vec<Track>) {
        let people = vec![
            PersonMaps::Mapped(grid(-6.4, 0.0)),
            PersonMaps::Standing,
            PersonMaps::Mapped(grid(10.0, 2.5)),
        ];
        (people, vec![track(3), track(8), track(5)])
    }

    #[test]
    fn mapped_tracks_own_the_crops_in_order() {
        let (people, tracks) = three();
        let h = ProbMapStackHeader::from_people(Header::at(4, 9, 2), 20, &people, &tracks).unwrap();
        assert_eq!(h.header, Header::at(4, 9, 2));
        assert_eq!((h.n_tracks, h.n_people, h.maps_per_person), (3, 2, 20));
        assert_eq!(
            h.track_status[..4],
            [TRACK_MAPPED, TRACK_STANDING, TRACK_MAPPED, 0]
        );
        assert_eq!(
            h.people[0],
            CropGeometry {
                id: 3,
                width: 64,
                height: 64,
                _pad: 0,
                min_x: -6.4,
                min_y: 0.0,
                resolution: 0.2
            }
        );
        assert_eq!((h.people[1].id, h.people[1].min_x), (5, 10.0));
        assert_eq!(h.people[2], CropGeometry::default());
        // 2 people × 20 maps × 64 × 64.
        assert_eq!(h.slice_len(), 163_840);
        let stack = h.map_stack(&[0.0; 163_840]);
        assert_eq!((stack.maps_per_person, stack.map_len), (20, 4096));

        let mut out = vec![PersonMaps::Dropped; 7];
        h.to_people(&mut out).unwrap();
        assert_eq!(out, people);
    }

    #[test]
    fn failed_inference_sends_constant_velocity_and_no_maps() {
        let (people, tracks) = three();
        let mut h =
            ProbMapStackHeader::from_people(Header::at(4, 0, 0), 20, &people, &tracks).unwrap();
        h.drop_maps();
        assert_eq!(
            h.track_status[..3],
            [
                TRACK_CONSTANT_VELOCITY,
                TRACK_STANDING,
                TRACK_CONSTANT_VELOCITY
            ]
        );
        assert_eq!((h.n_tracks, h.n_people, h.slice_len()), (3, 0, 0));
        assert_eq!(h.validate_with_payload(0), Ok(()));
        let mut out = Vec::new();
        h.to_people(&mut out).unwrap();
        assert_eq!(
            out,
            [
                PersonMaps::ConstantVelocity,
                PersonMaps::Standing,
                PersonMaps::ConstantVelocity
            ]
        );
    }

    #[test]
    fn inconsistent_people_are_refused_and_leave_the_header_alone() {
        let (people, tracks) = three();
        let before =
            ProbMapStackHeader::from_people(Header::at(1, 0, 0), 20, &people, &tracks).unwrap();
        let mut h = before;
        let refused = h.fill_from_people(Header::at(2, 0, 0), 20, &people[..2], &tracks);
        assert!(matches!(
            refused,
            Err(WireError::OutOfRange {
                field: "n_tracks",
                ..
            })
        ));
        // Crops of two shapes would not be a dense K×N×H×W tensor.
        let mut odd = people.clone();
        odd[2] = PersonMaps::Mapped(Grid::new(DVec2::ZERO, 0.2, 32, 64));
        assert!(matches!(
            h.fill_from_people(Header::at(2, 0, 0), 20, &odd, &tracks),
            Err(WireError::OutOfRange {
                field: "width",
                index: 1,
                ..
            })
        ));
        // Two crops named by one id.
        let twins = [track(3), track(8), track(3)];
        assert!(matches!(
            h.fill_from_people(Header::at(2, 0, 0), 20, &people, &twins),
            Err(WireError::DuplicateId { id: 3, .. })
        ));
        let many = vec![PersonMaps::Standing; MAX_PEOPLE + 1];
        let crowd: Vec<Track> = (0..=MAX_PEOPLE as u32).map(track).collect();
        assert!(matches!(
            h.fill_from_people(Header::at(2, 0, 0), 20, &many, &crowd),
            Err(WireError::OverCapacity { count: 17, .. })
        ));
        assert_eq!(h, before);
    }

    #[test]
    fn decode_checks_the_payload_once_and_gives_people_and_stack() {
        let tracks = [track(3), track(4)];
        let people = [
            PersonMaps::Standing,
            PersonMaps::Mapped(Grid::new(DVec2::new(1.0, 2.0), 0.2, 4, 4)),
        ];
        let h = ProbMapStackHeader::from_people(Header::at(7, 0, 1), 2, &people, &tracks).unwrap();
        // One mapped person, 2 maps of 4×4: 32 values.
        let payload = [0.5f32; 32];
        let mut out = Vec::new();
        let stack = h.decode(&payload, &mut out).unwrap();
        assert_eq!(out, people);
        assert_eq!(
            (stack.maps.len(), stack.maps_per_person, stack.map_len),
            (32, 2, 16)
        );
        assert!(matches!(
            h.decode(&payload[..31], &mut out),
            Err(WireError::PayloadLength {
                expected: 32,
                found: 31,
                ..
            })
        ));
    }
}
