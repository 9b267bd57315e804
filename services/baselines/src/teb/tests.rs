use super::*;
use fonav_shared_types::Polygon;

/// 21 points 0.24 m apart along +x from the origin: 1.2 m/s over 20 ticks of 0.2 s.
fn straight() -> Vec<DVec2> {
    (0..=20).map(|k| DVec2::new(0.24 * k as f64, 0.0)).collect()
}

fn input<'a>(reference: &'a [DVec2], people: &'a [Person], statics: &'a [Polygon]) -> TebInput<'a> {
    TebInput {
        start: Pose::new(0.0, 0.0, 0.0),
        start_speed: 1.2,
        reference,
        speed_limit: 1.2,
        people,
        statics,
    }
}

fn planned(input: &TebInput<'_>) -> Band {
    let mut teb = Teb::new(TebParams::default());
    let band = teb.plan(input).clone();
    assert!(teb.stats().failed == 0, "{:?}", teb.stats());
    band
}

/// Every interval within the speed and turn-rate limits (the cones and rows are hard).
fn within_limits(band: &Band, v_lim: f64, p: &TebParams) {
    for k in 0..band.intervals() {
        let (a, b, dt) = (band.poses[k], band.poses[k + 1], band.dt[k]);
        let d = a.position().distance(b.position());
        assert!(d <= v_lim * dt + 1e-4, "interval {k}: {d} m in {dt} s");
        let turn = (b.theta - a.theta).abs();
        assert!(
            turn <= p.omega_max * dt + 1e-4,
            "interval {k}: {turn} rad in {dt} s"
        );
        assert!(dt >= p.dt_min_s - 1e-6 && dt <= p.dt_max_s + 1e-6, "{dt}");
    }
}

#[test]
fn a_free_straight_band_is_evenly_spaced_at_the_speed_limit() {
    // Nothing in the way, already at 1.2 m/s: 20 steps of 0.24 m in 0.2 s each, on the line.
    let r = straight();
    let band = planned(&input(&r, &[], &[]));
    assert_eq!(band.poses.len(), 21);
    for k in 0..20 {
        let d = band.poses[k + 1].position() - band.poses[k].position();
        assert!(
            (d.x - 0.24).abs() < 0.01 && d.y.abs() < 1e-3,
            "step {k}: {d}"
        );
        assert!((band.dt[k] - 0.2).abs() < 0.01, "ΔT_{k} = {}", band.dt[k]);
        assert!(band.poses[k + 1].theta.abs() < 1e-3);
    }
    within_limits(&band, 1.2, &TebParams::default());
}

#[test]
fn a_slower_limit_stretches_the_intervals() {
    // The same 4.8 m at 0.6 m/s take 8 s: each ΔT_k = 0.24 / 0.6 = 0.4 s (the end trades a few
    // mm of the goal term for time, hence 7.95).
    let r = straight();
    let mut i = input(&r, &[], &[]);
    (i.speed_limit, i.start_speed) = (0.6, 0.6);
    let band = planned(&i);
    within_limits(&band, 0.6, &TebParams::default());
    assert!(band.duration() >= 7.95, "{}", band.duration());
    assert!(
        band.dt.iter().all(|&dt| (dt - 0.4).abs() < 0.02),
        "{:?}",
        band.dt
    );
}

#[test]
fn a_person_standing_on_the_line_pushes_the_band_aside_by_the_clearance() {
    // Someone stands at (2.4, 0), mid-band: every pose keeps the 0.75 m clearance (robot 0.25 +
    // person 0.2 + margin 0.3) from them, passing on the right (y < 0), and the band rejoins
    // the line by its end.
    let r = straight();
    let person = [Person {
        position: DVec2::new(2.4, 0.0),
        velocity: DVec2::ZERO,
    }];
    let band = planned(&input(&r, &person, &[]));
    let clearance = TebParams::default().person_clearance_m;
    for (k, s) in band.poses.iter().enumerate() {
        let d = s.position().distance(person[0].position);
        assert!(d >= clearance - 0.01, "pose {k} at {d} m");
    }
    let abreast = band
        .poses
        .iter()
        .min_by(|a, b| (a.x - 2.4).abs().total_cmp(&(b.x - 2.4).abs()))
        .expect("poses");
    assert!(abreast.y <= -(clearance - 0.05), "{abreast:?}");
    assert!(band.poses[20].position().distance(r[20]) < 0.05);
    within_limits(&band, 1.2, &TebParams::default());
}

#[test]
fn a_crossing_person_is_kept_off_where_they_will_be_when_each_pose_is_reached() {
    // A walker at (2.4, −1.5) heading +y at 1 m/s crosses the line at t = 1.5 s, when the
    // straight band would be at x = 1.8: every pose keeps the clearance from the walker's
    // position at that pose's own time, t_k = Σ_{i<k} ΔT_i.
    let r = straight();
    let person = [Person {
        position: DVec2::new(2.4, -1.5),
        velocity: DVec2::new(0.0, 1.0),
    }];
    let band = planned(&input(&r, &person, &[]));
    let clearance = TebParams::default().person_clearance_m;
    for (k, (s, t)) in band.poses.iter().zip(band.times()).enumerate() {
        let d = s.position().distance(person[0].at(t));
        assert!(d >= clearance - 0.02, "pose {k} at t = {t}: {d} m");
    }
    // ... and at every interval's midpoint, half-way through it in time.
    let times: Vec<f64> = band.times().collect();
    for k in 0..band.intervals() {
        let t = 0.5 * (times[k] + times[k + 1]);
        let d = band.position_at(t).distance(person[0].at(t));
        assert!(d >= clearance - 0.02, "midpoint {k} at t = {t}: {d} m");
    }
    within_limits(&band, 1.2, &TebParams::default());
}

#[test]
fn a_shelf_beside_the_line_keeps_the_static_clearance() {
    // A shelf over x ∈ [1.5, 3], y ∈ [0.2, 1]: the band keeps 0.45 m from it, so y ≤ −0.25 m
    // beside it.
    let r = straight();
    let shelf = [Polygon::rectangle(DVec2::new(1.5, 0.2), DVec2::new(3.0, 1.0)).expect("shelf")];
    let band = planned(&input(&r, &[], &shelf));
    for (k, s) in band.poses.iter().enumerate() {
        let d = shelf[0].distance(s.position());
        assert!(d >= 0.45 - 0.01, "pose {k} {s:?} at {d} m");
    }
}

#[test]
fn a_robot_facing_away_turns_within_the_turn_rate() {
    // Facing +y at rest with the reference along +x: the first 90° take at least
    // (π/2) / 0.5 = 3.1 s of the band, and every interval respects ω_max.
    let r = straight();
    let mut i = input(&r, &[], &[]);
    i.start = Pose::new(0.0, 0.0, std::f64::consts::FRAC_PI_2);
    i.start_speed = 0.0;
    let band = planned(&i);
    let p = TebParams::default();
    within_limits(&band, 1.2, &p);
    let turned = band
        .poses
        .iter()
        .zip(band.times())
        .find(|(s, _)| s.theta.abs() < 0.1)
        .map(|(_, t)| t)
        .expect("comes round to +x");
    assert!(
        turned >= (std::f64::consts::FRAC_PI_2 - 0.1) / 0.5 - 1e-3,
        "{turned}"
    );
}

#[test]
fn sampling_in_time_interpolates_and_holds_the_end() {
    let band = Band {
        poses: vec![
            Pose::new(0.0, 0.0, 0.0),
            Pose::new(1.0, 0.0, 0.0),
            Pose::new(1.0, 2.0, 0.0),
        ],
        dt: vec![1.0, 2.0],
    };
    let mut out = Vec::new();
    band.sample(0.5, 7, &mut out);
    let want = [
        (0.0, 0.0),
        (0.5, 0.0),
        (1.0, 0.0),
        (1.0, 0.5),
        (1.0, 1.0),
        (1.0, 1.5),
        (1.0, 2.0),
        (1.0, 2.0),
    ];
    for (q, w) in out.iter().zip(want) {
        assert!(q.distance(DVec2::new(w.0, w.1)) < 1e-12, "{q} vs {w:?}");
    }
    assert_eq!(band.times().collect::<Vec<_>>(), vec![0.0, 1.0, 3.0]);
}

#[test]
fn the_next_plan_keeps_the_side_it_passed_on() {
    // A person slightly left of the line (y = +0.05) is passed on the right; one tick later,
    // now slightly right of it (y = −0.05), the warm-started band carries its offset over and
    // still passes on the right instead of flipping to the left.
    let r = straight();
    let mut teb = Teb::new(TebParams::default());
    let left = [Person {
        position: DVec2::new(2.4, 0.05),
        velocity: DVec2::ZERO,
    }];
    let first = teb.plan(&input(&r, &left, &[])).clone();
    let low = |b: &Band| b.poses.iter().map(|s| s.y).fold(f64::INFINITY, f64::min);
    assert!(low(&first) < -0.5, "{first:?}");
    let right = [Person {
        position: DVec2::new(2.4, -0.05),
        velocity: DVec2::ZERO,
    }];
    let second = teb.plan(&input(&r, &right, &[])).clone();
    assert!(low(&second) < -0.5, "{second:?}");
}
