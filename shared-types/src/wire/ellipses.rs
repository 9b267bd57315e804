//! `EllipseSet`: the grouper's weighted ellipses for every horizon slot.

use super::{Header, MAX_ELLIPSES, SLOTS, WireError, check_capacity, check_finite};
use crate::domain::{Ellipse, ObstacleForecast};
use bytemuck::{Pod, Zeroable};
use glam::DVec2;
use iceoryx2::prelude::ZeroCopySend;

const MESSAGE: &str = "EllipseSet";

/// One weighted, rotated ellipse on the wire (the `#[repr(C)]` twin of [`Ellipse`]).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default, ZeroCopySend, Pod, Zeroable)]
#[type_name("fonav::wire::Ellipse")]
pub struct WireEllipse {
    /// Centre `[x, y]`, world metres.
    pub centre: [f64; 2],
    /// Semi-axes `[a, b]` along the rotated axes, metres (> 0; include the person's radius).
    pub semi_axes: [f64; 2],
    /// Rotation of the first axis from +x, radians.
    pub angle: f64,
    /// Mode weight α_m (≥ 0).
    pub weight: f64,
}

impl From<&Ellipse> for WireEllipse {
    fn from(e: &Ellipse) -> Self {
        Self {
            centre: e.centre.to_array(),
            semi_axes: e.semi_axes.to_array(),
            angle: e.angle,
            weight: e.weight,
        }
    }
}

impl From<&WireEllipse> for Ellipse {
    fn from(e: &WireEllipse) -> Self {
        Self {
            centre: DVec2::from_array(e.centre),
            semi_axes: DVec2::from_array(e.semi_axes),
            angle: e.angle,
            weight: e.weight,
        }
    }
}

impl WireEllipse {
    /// Checks finiteness, positive semi-axes and a non-negative weight; `slot` is for the error.
    fn validate(&self, slot: usize) -> Result<(), WireError> {
        check_finite(MESSAGE, "centre", slot, &self.centre)?;
        check_finite(MESSAGE, "semi_axes", slot, &self.semi_axes)?;
        check_finite(MESSAGE, "angle", slot, &[self.angle])?;
        check_finite(MESSAGE, "weight", slot, &[self.weight])?;
        // A zero semi-axis would make the MPC's ellipse constraint divide by zero.
        if let Some(&a) = self.semi_axes.iter().find(|&&a| a <= 0.0) {
            return Err(WireError::OutOfRange {
                message: MESSAGE,
                field: "semi_axes",
                index: slot,
                value: a,
                expected: "> 0 m",
            });
        }
        if self.weight < 0.0 {
            return Err(WireError::OutOfRange {
                message: MESSAGE,
                field: "weight",
                index: slot,
                value: self.weight,
                expected: ">= 0",
            });
        }
        Ok(())
    }
}

/// Predicted obstacles over the horizon (grouper → every MPC): slot 0 holds the people now,
/// slot k the ellipses k ticks ahead.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default, ZeroCopySend, Pod, Zeroable)]
#[type_name("fonav::wire::EllipseSet")]
pub struct EllipseSet {
    /// Tick, stamp, schema, source.
    pub header: Header,
    /// How many of the [`SLOTS`] slots are used (0 when the pipeline runs without prediction).
    pub n_slots: u32,
    /// Ellipses used in each slot (`counts[k] ≤ MAX_ELLIPSES`; 0 for slots ≥ `n_slots`).
    pub counts: [u32; SLOTS],
    /// `ellipses[k][..counts[k]]` are slot k's ellipses; the rest are zero.
    pub ellipses: [[WireEllipse; MAX_ELLIPSES]; SLOTS],
}

impl EllipseSet {
    /// Builds the message from a forecast; see [`fill_from_forecast`](Self::fill_from_forecast).
    pub fn from_forecast(header: Header, forecast: &ObstacleForecast) -> Result<Self, WireError> {
        let mut msg = Self::default();
        msg.fill_from_forecast(header, forecast)?;
        Ok(msg)
    }

    /// Overwrites `self` (e.g. a loaned sample) with `forecast`. Fails with `OverCapacity`,
    /// leaving `self` unchanged, when the forecast has more than [`SLOTS`] slots or a slot more
    /// than [`MAX_ELLIPSES`] ellipses: an obstacle is never dropped silently.
    pub fn fill_from_forecast(
        &mut self,
        header: Header,
        forecast: &ObstacleForecast,
    ) -> Result<(), WireError> {
        check_capacity(MESSAGE, "number of slots", forecast.slots.len(), SLOTS)?;
        for slot in &forecast.slots {
            check_capacity(MESSAGE, "ellipses in a slot", slot.len(), MAX_ELLIPSES)?;
        }
        self.header = header;
        self.n_slots = forecast.slots.len() as u32;
        for k in 0..SLOTS {
            let src = forecast.slots.get(k).map_or(&[][..], Vec::as_slice);
            self.counts[k] = src.len() as u32;
            for (i, dst) in self.ellipses[k].iter_mut().enumerate() {
                *dst = src
                    .get(i)
                    .map_or_else(WireEllipse::default, WireEllipse::from);
            }
        }
        Ok(())
    }

    /// The used ellipses of slot `k` (empty for unused or out-of-range slots; call
    /// [`validate`](Self::validate) first, otherwise a corrupt count is clamped).
    pub fn slot(&self, k: usize) -> &[WireEllipse] {
        if k >= (self.n_slots as usize).min(SLOTS) {
            return &[];
        }
        &self.ellipses[k][..(self.counts[k] as usize).min(MAX_ELLIPSES)]
    }

    /// Checks schema, counts (including zero counts past `n_slots`) and every used ellipse.
    pub fn validate(&self) -> Result<(), WireError> {
        self.header.validate(MESSAGE)?;
        let n_slots = self.n_slots as usize;
        check_capacity(MESSAGE, "number of slots", n_slots, SLOTS)?;
        for (k, &count) in self.counts.iter().enumerate() {
            check_capacity(MESSAGE, "ellipses in a slot", count as usize, MAX_ELLIPSES)?;
            if k >= n_slots && count != 0 {
                return Err(WireError::OutOfRange {
                    message: MESSAGE,
                    field: "counts (slot past n_slots)",
                    index: k,
                    value: f64::from(count),
                    expected: "0",
                });
            }
        }
        for k in 0..n_slots {
            for e in self.slot(k) {
                e.validate(k)?;
            }
        }
        Ok(())
    }

    /// Validates, then writes the forecast into `out`, reusing its slot vectors. On error `out`
    /// is left untouched.
    pub fn to_forecast(&self, out: &mut ObstacleForecast) -> Result<(), WireError> {
        self.validate()?;
        let n = self.n_slots as usize;
        out.slots.truncate(n);
        out.slots.resize_with(n, Vec::new);
        for (k, dst) in out.slots.iter_mut().enumerate() {
            dst.clear();
            dst.extend(self.slot(k).iter().map(Ellipse::from));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ellipse(x: f64, y: f64, a: f64, b: f64, angle: f64, weight: f64) -> Ellipse {
        Ellipse {
            centre: DVec2::new(x, y),
            semi_axes: DVec2::new(a, b),
            angle,
            weight,
        }
    }

    fn forecast() -> ObstacleForecast {
        let mut slots = vec![Vec::new(); SLOTS];
        slots[0] = vec![ellipse(1.0, 2.0, 0.5, 0.5, 0.0, 1.0)];
        slots[3] = vec![
            ellipse(3.0, -1.0, 0.75, 0.5, 0.25, 0.625),
            ellipse(4.0, -1.5, 1.0, 0.5, -0.5, 0.375),
        ];
        ObstacleForecast { slots }
    }

    #[test]
    fn layout_is_stable() {
        assert_eq!(size_of::<WireEllipse>(), 48);
        // Header 24 + n_slots 4 + 21 counts × 4 = 112, then 21 × 16 ellipses × 48.
        assert_eq!(size_of::<EllipseSet>(), 112 + 21 * 16 * 48);
        assert_eq!(size_of::<EllipseSet>(), 16_240);
        assert_eq!(align_of::<EllipseSet>(), 8);
    }

    #[test]
    fn round_trip_is_exact() {
        let f = forecast();
        let msg = EllipseSet::from_forecast(Header::at(2, 0, 0), &f).unwrap();
        assert_eq!(msg.n_slots, 21);
        assert_eq!(msg.counts[0], 1);
        assert_eq!(msg.counts[3], 2);
        assert_eq!(msg.counts[4], 0);
        assert_eq!(msg.ellipses[3][1].centre, [4.0, -1.5]);
        assert_eq!(msg.ellipses[3][1].angle, -0.5);

        let mut out = ObstacleForecast {
            slots: vec![vec![ellipse(9.0, 9.0, 1.0, 1.0, 0.0, 1.0); 3]; 30],
        };
        msg.to_forecast(&mut out).unwrap();
        assert_eq!(out, f);
    }

    #[test]
    fn empty_forecast_round_trips() {
        let msg =
            EllipseSet::from_forecast(Header::at(0, 0, 0), &ObstacleForecast::default()).unwrap();
        assert_eq!(msg.n_slots, 0);
        assert!(msg.slot(0).is_empty());
        let mut out = forecast();
        msg.to_forecast(&mut out).unwrap();
        assert!(out.slots.is_empty());
    }

    #[test]
    fn refill_clears_the_previous_tick() {
        let mut msg = EllipseSet::from_forecast(Header::at(0, 0, 0), &forecast()).unwrap();
        let small = ObstacleForecast {
            slots: vec![vec![ellipse(0.5, 0.5, 0.25, 0.25, 0.0, 1.0)]],
        };
        msg.fill_from_forecast(Header::at(1, 0, 0), &small).unwrap();
        assert_eq!(msg.counts[3], 0);
        assert_eq!(msg.ellipses[3][0], WireEllipse::default());
        assert!(msg.validate().is_ok());
    }

    #[test]
    fn over_capacity_is_refused() {
        let too_long = ObstacleForecast {
            slots: vec![Vec::new(); SLOTS + 1],
        };
        assert!(matches!(
            EllipseSet::from_forecast(Header::at(0, 0, 0), &too_long),
            Err(WireError::OverCapacity { count: 22, .. })
        ));
        let mut crowded = forecast();
        crowded.slots[5] = vec![ellipse(0.0, 0.0, 1.0, 1.0, 0.0, 0.1); MAX_ELLIPSES + 1];
        assert!(matches!(
            EllipseSet::from_forecast(Header::at(0, 0, 0), &crowded),
            Err(WireError::OverCapacity { count: 17, .. })
        ));
    }

    #[test]
    fn bad_messages_are_refused() {
        let good = EllipseSet::from_forecast(Header::at(0, 0, 0), &forecast()).unwrap();
        assert!(good.validate().is_ok());

        let mut m = good;
        m.header.schema = 99;
        assert!(matches!(
            m.validate(),
            Err(WireError::SchemaMismatch { found: 99, .. })
        ));

        let mut m = good;
        m.ellipses[3][1].angle = f64::NAN;
        let mut out = ObstacleForecast::default();
        assert!(matches!(
            m.to_forecast(&mut out),
            Err(WireError::NonFinite { index: 3, .. })
        ));
        assert!(out.slots.is_empty(), "untouched on error");

        let mut m = good;
        m.ellipses[0][0].centre[0] = f64::INFINITY;
        assert!(matches!(m.validate(), Err(WireError::NonFinite { .. })));

        let mut m = good;
        m.ellipses[0][0].semi_axes[1] = 0.0;
        assert!(matches!(m.validate(), Err(WireError::OutOfRange { .. })));

        let mut m = good;
        m.ellipses[0][0].weight = -0.1;
        assert!(matches!(m.validate(), Err(WireError::OutOfRange { .. })));

        let mut m = good;
        m.counts[2] = 17;
        assert!(matches!(
            m.validate(),
            Err(WireError::OverCapacity { count: 17, .. })
        ));

        let mut m = good;
        m.n_slots = 22;
        assert!(matches!(m.validate(), Err(WireError::OverCapacity { .. })));

        let mut m = good;
        m.n_slots = 2;
        assert!(matches!(
            m.validate(),
            Err(WireError::OutOfRange { index: 3, .. })
        ));
    }
}
