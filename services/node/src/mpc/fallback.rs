//! What an MPC plans around when the ellipses of this tick are missing: the last set shifted in
//! time while it is at most `deadlines.stale_prediction_ticks` old, else a constant-velocity
//! forecast from the tracks with circles that grow with the look-ahead and the tracks' age —
//! the robot keeps going, more cautiously, with the predictor or the grouper down.

use fonav_rt_config::Config;
use fonav_shared_types::{Ellipse, ObstacleForecast, Track};
use glam::DVec2;

/// The constant-velocity fallback (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fallback {
    /// Person radius, metres (every circle is at least this).
    pub radius_m: f64,
    /// Growth of the circles per second of look-ahead and of track age, m/s.
    pub growth_m_s: f64,
    /// Most the circles grow beyond the radius, metres.
    pub max_growth_m: f64,
    /// Seconds per tick (= per forecast step).
    pub tick_s: f64,
    /// Forecast steps N (the forecast has N + 1 slots).
    pub horizon: usize,
    /// Ticks after which a forecast is stale (`deadlines.stale_prediction_ticks`).
    pub stale_ticks: u64,
    /// Ticks after which another robot's plan is stale (`deadlines.stale_plan_ticks`).
    pub stale_plan_ticks: u64,
}

/// How a tick's obstacles were obtained.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Freshness {
    /// The ellipses of this tick.
    Fresh,
    /// A recent set shifted by its age in ticks.
    Shifted(u64),
    /// Constant velocity from the tracks: the prediction is stale or missing.
    ConstantVelocity,
}

impl Fallback {
    /// The fallback of a configuration.
    pub fn from_config(cfg: &Config) -> Self {
        Self {
            radius_m: cfg.pedestrian.radius_m.get(),
            growth_m_s: cfg.deadlines.fallback_growth_m_s.get(),
            max_growth_m: cfg.deadlines.fallback_max_growth_m.get(),
            tick_s: cfg.timing.tick_s.get(),
            horizon: cfg.timing.horizon_steps,
            stale_ticks: cfg.deadlines.stale_prediction_ticks as u64,
            stale_plan_ticks: cfg.deadlines.stale_plan_ticks as u64,
        }
    }

    /// Makes `forecast` (the latest set received, of tick `made`, or none) fit for tick `now`:
    /// unchanged when fresh, shifted when at most `stale_ticks` old, else replaced by
    /// [`constant_velocity`](Self::constant_velocity) from `tracks` (of tick `tracks_tick`).
    pub fn apply(
        &self,
        now: u64,
        made: Option<u64>,
        forecast: &mut ObstacleForecast,
        tracks: &[Track],
        tracks_tick: u64,
    ) -> Freshness {
        match made.map(|m| now.saturating_sub(m)) {
            Some(0) => Freshness::Fresh,
            Some(age) if age <= self.stale_ticks => {
                shift(forecast, age as usize);
                Freshness::Shifted(age)
            }
            _ => {
                self.constant_velocity(tracks, now.saturating_sub(tracks_tick), forecast);
                Freshness::ConstantVelocity
            }
        }
    }

    /// A forecast of N + 1 slots from tracks whose latest position is `track_age` ticks old:
    /// each person walks on with their last per-tick displacement, as a circle of radius
    /// `radius + min(growth · t, max_growth)` with t the seconds since that position.
    pub fn constant_velocity(&self, tracks: &[Track], track_age: u64, out: &mut ObstacleForecast) {
        out.slots.resize_with(self.horizon + 1, Vec::new);
        out.slots.iter_mut().for_each(Vec::clear);
        for t in tracks {
            let Some(&now) = t.history.last() else {
                continue;
            };
            let d = t.last_step();
            if !now.is_finite() || !d.is_finite() {
                continue;
            }
            for (j, slot) in out.slots.iter_mut().enumerate() {
                let steps = (track_age + j as u64) as f64;
                let r =
                    self.radius_m + (self.growth_m_s * self.tick_s * steps).min(self.max_growth_m);
                slot.push(Ellipse {
                    centre: now + d * steps,
                    semi_axes: DVec2::splat(r),
                    angle: 0.0,
                    weight: 1.0,
                });
            }
        }
    }
}

/// Moves a forecast made `age` ticks ago to now: slot j becomes the old slot j + age, and the
/// last slots repeat the old last one. Reuses the slots' allocations.
fn shift(forecast: &mut ObstacleForecast, age: usize) {
    let len = forecast.slots.len();
    if len == 0 || age == 0 {
        return;
    }
    let a = age.min(len - 1);
    forecast.slots.rotate_left(a);
    let (kept, stale) = forecast.slots.split_at_mut(len - a);
    let last = &kept[len - a - 1];
    stale.iter_mut().for_each(|s| s.clone_from(last));
}

/// The tests' fallback: stale after one tick (plans: two); circles of 0.3 m growing 0.1 m per
/// tick up to 0.25 m; horizon 3.
#[cfg(test)]
pub(super) fn test_fallback() -> Fallback {
    Fallback {
        radius_m: 0.3,
        growth_m_s: 0.5,
        max_growth_m: 0.25,
        tick_s: 0.2,
        horizon: 3,
        stale_ticks: 1,
        stale_plan_ticks: 2,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fallback() -> Fallback {
        test_fallback()
    }

    fn circle(x: f64) -> Ellipse {
        Ellipse {
            centre: DVec2::new(x, 0.0),
            semi_axes: DVec2::splat(0.3),
            angle: 0.0,
            weight: 1.0,
        }
    }

    #[test]
    fn constant_velocity_walks_on_and_grows_to_the_cap() {
        // Walking +x at 0.2 m per tick, last seen one tick ago.
        let tracks = [Track {
            id: 4,
            history: vec![DVec2::new(0.8, 1.0), DVec2::new(1.0, 1.0)],
        }];
        let mut out = ObstacleForecast::default();
        fallback().constant_velocity(&tracks, 1, &mut out);
        assert_eq!(out.slots.len(), 4);
        // Slot j is (1 + j) ticks after the position: centre 1.0 + 0.2·(1 + j), radius
        // 0.3 + min(0.5·0.2·(1 + j), 0.25) = 0.4, 0.5, 0.55 (capped), 0.55.
        let xs: Vec<f64> = out.slots.iter().map(|s| s[0].centre.x).collect();
        let rs: Vec<f64> = out.slots.iter().map(|s| s[0].semi_axes.x).collect();
        for (x, want) in xs.iter().zip([1.2, 1.4, 1.6, 1.8]) {
            assert!((x - want).abs() < 1e-12, "{xs:?}");
        }
        for (r, want) in rs.iter().zip([0.4, 0.5, 0.55, 0.55]) {
            assert!((r - want).abs() < 1e-12, "{rs:?}");
        }
        assert!(out.slots.iter().all(|s| s[0].centre.y == 1.0));
    }

    #[test]
    fn fresh_is_kept_one_tick_old_is_shifted_older_falls_back() {
        let f = fallback();
        let original = ObstacleForecast {
            slots: (0..4).map(|j| vec![circle(j as f64)]).collect(),
        };
        let tracks = [Track {
            id: 1,
            history: vec![DVec2::new(5.0, 0.0)],
        }];
        let mut fc = original.clone();
        assert_eq!(f.apply(7, Some(7), &mut fc, &tracks, 7), Freshness::Fresh);
        assert_eq!(fc, original);
        assert_eq!(
            f.apply(8, Some(7), &mut fc, &tracks, 8),
            Freshness::Shifted(1)
        );
        let xs: Vec<f64> = fc.slots.iter().map(|s| s[0].centre.x).collect();
        assert_eq!(xs, vec![1.0, 2.0, 3.0, 3.0]);
        assert_eq!(
            f.apply(9, Some(7), &mut fc, &tracks, 9),
            Freshness::ConstantVelocity
        );
        // A standing person (one position): circles at 5 growing 0.3, 0.4, 0.5, 0.55.
        assert!(
            fc.slots
                .iter()
                .all(|s| s.len() == 1 && s[0].centre.x == 5.0)
        );
        assert_eq!(
            f.apply(9, None, &mut fc, &tracks, 9),
            Freshness::ConstantVelocity
        );
    }

    #[test]
    fn shifting_past_the_end_repeats_the_last_slot_and_nan_people_are_left_out() {
        let mut fc = ObstacleForecast {
            slots: (0..3).map(|j| vec![circle(j as f64)]).collect(),
        };
        shift(&mut fc, 5);
        let xs: Vec<f64> = fc.slots.iter().map(|s| s[0].centre.x).collect();
        assert_eq!(xs, vec![2.0, 2.0, 2.0]);
        let tracks = [Track {
            id: 1,
            history: vec![DVec2::new(f64::NAN, 0.0)],
        }];
        fallback().constant_velocity(&tracks, 0, &mut fc);
        assert!(fc.slots.iter().all(Vec::is_empty));
    }
}
