//! `ProbMapStackHeader`: the predictor's probability maps, as a slice service.
//!
//! A stack is K people × N horizon maps × H rows × W columns of `f32`, far too large and too
//! variable for a fixed struct (64×64 crops: 16 × 20 × 64 × 64 × 4 B = 5.2 MB; full maps more).
//! It travels as `publish_subscribe::<[f32]>().user_header::<ProbMapStackHeader>()`: this header
//! describes the slice, person-major in the order of [`people`](ProbMapStackHeader::people), then
//! step, row (y), column (x) — the predictor's ONNX output layout, so it is copied in one go.
//!
//! The header is written from, and read back into, what became of each track
//! ([`PersonMaps`](crate::PersonMaps)): see `fill_from_people` and `to_people`.

use super::{Header, MAX_PEOPLE, WireError, check_capacity, check_finite};
use iceoryx2::prelude::ZeroCopySend;

mod people;

const MESSAGE: &str = "ProbMapStack";

/// Where one person's maps lie in the world.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default, ZeroCopySend)]
#[type_name("fonav::wire::CropGeometry")]
pub struct CropGeometry {
    /// The person's id (as in [`Tracks`](super::Tracks)).
    pub id: u32,
    /// Columns (cells along x).
    pub width: u32,
    /// Rows (cells along y).
    pub height: u32,
    /// Always 0; keeps the f64s 8-byte aligned without compiler-chosen padding.
    pub _pad: u32,
    /// World x of the crop's minimum corner (edge of cell column 0), metres.
    pub min_x: f64,
    /// World y of the crop's minimum corner (edge of cell row 0), metres.
    pub min_y: f64,
    /// Cell size, metres per cell (> 0).
    pub resolution: f64,
}

/// The user header in front of every probability-map stack sample.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default, ZeroCopySend)]
#[type_name("fonav::wire::ProbMapStackHeader")]
pub struct ProbMapStackHeader {
    /// Tick, stamp, schema, source.
    pub header: Header,
    /// K: people in the stack (`people[..n_people]` are used).
    pub n_people: u32,
    /// N: maps per person (one per horizon step).
    pub maps_per_person: u32,
    /// Geometry per person. All used entries share `width` and `height`, so the slice is a
    /// dense K×N×H×W tensor.
    pub people: [CropGeometry; MAX_PEOPLE],
    /// Tracks the stack answers (the [`Tracks`](super::Tracks) of the same tick, in order).
    pub n_tracks: u32,
    /// Per track, what the predictor did with it: one of the `TRACK_*` codes. The
    /// [`TRACK_MAPPED`] tracks own `people[..n_people]`, in order.
    pub track_status: [u32; MAX_PEOPLE],
    /// Always 0 (keeps the size a multiple of 8 without compiler-chosen padding).
    pub _pad: u32,
}

/// Track status: not predicted (a non-finite or off-map position).
pub const TRACK_DROPPED: u32 = 0;
/// Track status: standing still, predicted to stay put (no maps).
pub const TRACK_STANDING: u32 = 1;
/// Track status: has maps in the stack.
pub const TRACK_MAPPED: u32 = 2;
/// Track status: the network failed this tick; extrapolate at constant velocity.
pub const TRACK_CONSTANT_VELOCITY: u32 = 3;

impl ProbMapStackHeader {
    /// Elements (not bytes) of a stack of `people × maps × height × width`, or `None` on
    /// overflow. Use it with `MAX_PEOPLE` to size a publisher's `initial_max_slice_len`.
    pub fn slice_len_for(people: usize, maps: usize, height: usize, width: usize) -> Option<usize> {
        people
            .checked_mul(maps)?
            .checked_mul(height)?
            .checked_mul(width)
    }

    /// The used geometry entries (clamped; call [`validate`](Self::validate) first).
    pub fn used_people(&self) -> &[CropGeometry] {
        &self.people[..(self.n_people as usize).min(MAX_PEOPLE)]
    }

    /// (height, width) of every map; (0, 0) for an empty stack.
    pub fn map_shape(&self) -> (usize, usize) {
        self.used_people()
            .first()
            .map_or((0, 0), |p| (p.height as usize, p.width as usize))
    }

    /// Elements in the slice this header describes (K×N×H×W; 0 for an empty stack).
    pub fn slice_len(&self) -> usize {
        let (h, w) = self.map_shape();
        Self::slice_len_for(
            self.used_people().len(),
            self.maps_per_person as usize,
            h,
            w,
        )
        .unwrap_or(usize::MAX)
    }

    /// Elements per person (N×H×W): person `k`'s maps are
    /// `payload[k * person_stride()..][..person_stride()]`.
    pub fn person_stride(&self) -> usize {
        let (h, w) = self.map_shape();
        Self::slice_len_for(1, self.maps_per_person as usize, h, w).unwrap_or(usize::MAX)
    }

    /// Checks schema, counts, a common map shape, geometry and unique ids.
    pub fn validate(&self) -> Result<(), WireError> {
        self.header.validate(MESSAGE)?;
        check_capacity(
            MESSAGE,
            "number of people",
            self.n_people as usize,
            MAX_PEOPLE,
        )?;
        let (h, w) = self.map_shape();
        for (i, p) in self.used_people().iter().enumerate() {
            check_finite(MESSAGE, "min_x/min_y", i, &[p.min_x, p.min_y])?;
            check_finite(MESSAGE, "resolution", i, &[p.resolution])?;
            if p.resolution <= 0.0 {
                return Err(out_of_range(
                    "resolution",
                    i,
                    p.resolution,
                    "> 0 m per cell",
                ));
            }
            if p.width == 0 || p.height == 0 {
                let value = f64::from(p.width.min(p.height));
                return Err(out_of_range("width/height", i, value, "> 0 cells"));
            }
            if (p.height as usize, p.width as usize) != (h, w) {
                let value = f64::from(p.width);
                return Err(out_of_range(
                    "width",
                    i,
                    value,
                    "the same shape as person 0",
                ));
            }
            if self.people[..i].iter().any(|q| q.id == p.id) {
                return Err(WireError::DuplicateId {
                    message: MESSAGE,
                    id: p.id,
                });
            }
        }
        check_capacity(
            MESSAGE,
            "number of tracks",
            self.n_tracks as usize,
            MAX_PEOPLE,
        )?;
        let statuses = &self.track_status[..self.n_tracks as usize];
        if let Some((i, &code)) = statuses
            .iter()
            .enumerate()
            .find(|(_, c)| **c > TRACK_CONSTANT_VELOCITY)
        {
            return Err(out_of_range("track_status", i, f64::from(code), "0..=3"));
        }
        let mapped = statuses.iter().filter(|c| **c == TRACK_MAPPED).count();
        if mapped != self.n_people as usize {
            return Err(out_of_range(
                "n_people",
                0,
                f64::from(self.n_people),
                "the number of tracks with status TRACK_MAPPED",
            ));
        }
        let people = self.used_people().len();
        if people > 0 && self.maps_per_person == 0 {
            return Err(out_of_range("maps_per_person", 0, 0.0, "> 0"));
        }
        if Self::slice_len_for(people, self.maps_per_person as usize, h, w).is_none() {
            // Only reachable with absurd u32 dimensions; report the product that overflowed.
            let product = people as f64 * f64::from(self.maps_per_person) * (h * w) as f64;
            return Err(out_of_range(
                "K×N×H×W",
                0,
                product,
                "a length that fits in usize",
            ));
        }
        Ok(())
    }

    /// [`validate`](Self::validate), plus that the received slice has exactly
    /// [`slice_len`](Self::slice_len) elements. Finiteness of the maps themselves is left to
    /// the consumer: scanning 5 MB every tick would cost a millisecond for a rare fault.
    pub fn validate_with_payload(&self, payload_len: usize) -> Result<(), WireError> {
        self.validate()?;
        let expected = self.slice_len();
        if payload_len == expected {
            Ok(())
        } else {
            Err(WireError::PayloadLength {
                message: MESSAGE,
                expected,
                found: payload_len,
            })
        }
    }
}

fn out_of_range(
    field: &'static str,
    index: usize,
    value: f64,
    expected: &'static str,
) -> WireError {
    WireError::OutOfRange {
        message: MESSAGE,
        field,
        index,
        value,
        expected,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn crop(id: u32, min_x: f64, min_y: f64) -> CropGeometry {
        CropGeometry {
            id,
            width: 64,
            height: 64,
            _pad: 0,
            min_x,
            min_y,
            resolution: 0.2,
        }
    }

    fn two_people() -> ProbMapStackHeader {
        let mut h = ProbMapStackHeader {
            header: Header::at(4, 0, 0),
            n_people: 2,
            maps_per_person: 20,
            ..Default::default()
        };
        h.n_tracks = 3;
        h.track_status[..3].copy_from_slice(&[TRACK_MAPPED, TRACK_STANDING, TRACK_MAPPED]);
        h.people[0] = crop(3, -6.4, 0.0);
        h.people[1] = crop(8, 10.0, 2.5);
        h
    }

    #[test]
    fn layout_is_stable() {
        assert_eq!(size_of::<CropGeometry>(), 40);
        // Header 24 + 2 u32 + 16 × 40 + n_tracks + 16 statuses + padding.
        assert_eq!(
            size_of::<ProbMapStackHeader>(),
            24 + 8 + 16 * 40 + 4 + 16 * 4 + 4
        );
        assert_eq!(size_of::<ProbMapStackHeader>(), 744);
        assert_eq!(align_of::<ProbMapStackHeader>(), 8);
    }

    #[test]
    fn slice_length_is_k_n_h_w() {
        let h = two_people();
        assert!(h.validate().is_ok());
        assert_eq!(h.map_shape(), (64, 64));
        assert_eq!(h.slice_len(), 2 * 20 * 64 * 64);
        assert_eq!(h.slice_len(), 163_840);
        assert_eq!(h.person_stride(), 81_920);
        // Worst case for a publisher: 16 people of 330×293 full maps.
        assert_eq!(
            ProbMapStackHeader::slice_len_for(MAX_PEOPLE, 20, 293, 330),
            Some(30_940_800)
        );
        assert_eq!(ProbMapStackHeader::slice_len_for(usize::MAX, 2, 1, 1), None);
        assert!(h.validate_with_payload(163_840).is_ok());
        assert!(matches!(
            h.validate_with_payload(163_839),
            Err(WireError::PayloadLength {
                expected: 163_840,
                found: 163_839,
                ..
            })
        ));
    }

    #[test]
    fn empty_stack_has_empty_slice() {
        let h = ProbMapStackHeader {
            header: Header::at(0, 0, 0),
            ..Default::default()
        };
        assert!(h.validate_with_payload(0).is_ok());
        assert_eq!(h.slice_len(), 0);
    }

    #[test]
    fn bad_headers_are_refused() {
        let mut h = two_people();
        h.header.schema = 0;
        assert!(matches!(
            h.validate(),
            Err(WireError::SchemaMismatch { .. })
        ));

        let mut h = two_people();
        h.n_people = 17;
        assert!(matches!(
            h.validate(),
            Err(WireError::OverCapacity { count: 17, .. })
        ));

        let mut h = two_people();
        h.people[1].min_y = f64::NAN;
        assert!(matches!(
            h.validate(),
            Err(WireError::NonFinite { index: 1, .. })
        ));

        let mut h = two_people();
        h.people[0].resolution = 0.0;
        assert!(matches!(h.validate(), Err(WireError::OutOfRange { .. })));

        let mut h = two_people();
        h.people[1].width = 32;
        assert!(matches!(
            h.validate(),
            Err(WireError::OutOfRange { index: 1, .. })
        ));

        let mut h = two_people();
        h.people[1].id = 3;
        assert!(matches!(
            h.validate(),
            Err(WireError::DuplicateId { id: 3, .. })
        ));

        // Two stacks of maps but only one track that owns maps.
        let mut h = two_people();
        h.track_status[2] = TRACK_DROPPED;
        assert!(matches!(
            h.validate(),
            Err(WireError::OutOfRange {
                field: "n_people",
                ..
            })
        ));

        let mut h = two_people();
        h.track_status[1] = 4;
        assert!(matches!(
            h.validate(),
            Err(WireError::OutOfRange {
                field: "track_status",
                index: 1,
                ..
            })
        ));

        let mut h = two_people();
        h.maps_per_person = 0;
        assert!(matches!(h.validate(), Err(WireError::OutOfRange { .. })));
    }
}
