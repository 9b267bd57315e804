//! Hand-checkable behaviour of the CGF grouper through its public API.

use fonav_grouper::Cgf;
use fonav_rt_config::{CgfConfig, CgfGrouping, CovarianceModel};
use fonav_shared_types::units::Metres;
use fonav_shared_types::{Ellipse, Grouper, ObstacleForecast, Prediction, Track};
use glam::DVec2;
use proptest::prelude::*;
use std::f64::consts::FRAC_PI_4;

const R: f64 = 0.2;

/// The authors' parameters (reference §7) with the given covariance model.
fn config(covariance: CovarianceModel, grouping: CgfGrouping) -> CgfConfig {
    CgfConfig {
        eps_m: Metres(0.5),
        min_samples: 10,
        k_sigma: 3.0,
        max_ellipses: 15,
        covariance,
        grouping,
    }
}

fn cgf() -> Cgf {
    Cgf::new(&config(CovarianceModel::Full, CgfGrouping::Pooled), R)
}

/// `n` points on a sunflower spiral of radius `spread` around `centre`: dense, deterministic.
fn blob(centre: DVec2, n: usize, spread: f64) -> Vec<DVec2> {
    (0..n)
        .map(|i| {
            let r = spread * ((i as f64 + 0.5) / n as f64).sqrt();
            let a = i as f64 * 2.399_963_229_728_653;
            centre + r * DVec2::new(a.cos(), a.sin())
        })
        .collect()
}

fn mean(points: &[DVec2]) -> DVec2 {
    points.iter().sum::<DVec2>() / points.len() as f64
}

/// A one-step prediction: `people[p]` = person p's samples at step 1.
fn one_step(people: Vec<Vec<DVec2>>) -> Prediction {
    Prediction {
        ids: (0..people.len() as u32).collect(),
        samples: people.into_iter().map(|s| vec![s]).collect(),
    }
}

fn run(cgf: &mut Cgf, tracks: &[Track], prediction: &Prediction) -> ObstacleForecast {
    let mut out = ObstacleForecast::default();
    cgf.group(tracks, prediction, &mut out);
    out
}

fn close(a: DVec2, b: DVec2) -> bool {
    (a - b).length() < 1e-12
}

#[test]
fn two_separated_blobs_give_two_half_weight_ellipses_at_their_means() {
    let a = blob(DVec2::new(1.0, 1.0), 20, 0.3);
    let b = blob(DVec2::new(5.0, 1.0), 20, 0.3);
    let out = run(
        &mut cgf(),
        &[],
        &one_step(vec![[a.clone(), b.clone()].concat()]),
    );
    let s = &out.slots[1];
    assert_eq!(s.len(), 2);
    assert_eq!((s[0].weight, s[1].weight), (0.5, 0.5));
    assert!(
        close(s[0].centre, mean(&a)) && close(s[1].centre, mean(&b)),
        "{s:?}"
    );
}

#[test]
fn diagonal_line_is_rotated_by_full_and_round_for_axis_aligned() {
    let line: Vec<DVec2> = (0..20).map(|i| DVec2::splat(0.05 * i as f64)).collect();
    let p = one_step(vec![line]);
    let full = run(&mut cgf(), &[], &p).slots[1][0];
    assert!((full.angle - FRAC_PI_4).abs() < 1e-9, "{full:?}");
    assert!(full.semi_axes.x > full.semi_axes.y + 0.1);
    let axis = run(
        &mut cgf().with_covariance(CovarianceModel::AxisAligned),
        &[],
        &p,
    )
    .slots[1][0];
    assert_eq!(axis.angle, 0.0);
    assert!(
        (axis.semi_axes.x - axis.semi_axes.y).abs() < 1e-12,
        "{axis:?}"
    );
}

#[test]
fn symmetric_four_point_cluster_has_semi_axes_k_sigma_plus_radius() {
    // Square corners c ± (0.1, ±0.1): σx = σy = 0.1, no covariance → 3 · 0.1 + 0.2 = 0.5.
    let c = DVec2::new(2.0, 3.0);
    let pts = [(1.0, 1.0), (-1.0, 1.0), (1.0, -1.0), (-1.0, -1.0)]
        .map(|(x, y)| c + 0.1 * DVec2::new(x, y));
    for model in [CovarianceModel::Full, CovarianceModel::AxisAligned] {
        let mut g = cgf().with_min_samples(4).with_covariance(model);
        let e = run(&mut g, &[], &one_step(vec![pts.to_vec()])).slots[1][0];
        assert!(close(e.centre, c));
        assert!(
            (e.semi_axes - DVec2::splat(0.5)).abs().max_element() < 1e-12,
            "{model:?}: {e:?}"
        );
        assert_eq!((e.angle, e.weight), (0.0, 1.0));
    }
}

#[test]
fn isolated_points_are_noise_and_do_not_dilute_the_weight() {
    let core = blob(DVec2::new(0.0, 0.0), 20, 0.3);
    let noise = vec![
        DVec2::new(4.0, 0.0),
        DVec2::new(0.0, 4.0),
        DVec2::new(-4.0, -4.0),
    ];
    let out = run(
        &mut cgf(),
        &[],
        &one_step(vec![[core.clone(), noise].concat()]),
    );
    let s = &out.slots[1];
    assert_eq!(s.len(), 1);
    assert_eq!(s[0].weight, 1.0);
    assert!(close(s[0].centre, mean(&core)));
}

#[test]
fn the_cap_keeps_the_heaviest_clusters_without_renormalising() {
    let small = blob(DVec2::new(0.0, 0.0), 10, 0.3);
    let big = blob(DVec2::new(5.0, 0.0), 30, 0.3);
    let mid = blob(DVec2::new(10.0, 0.0), 20, 0.3);
    let out = run(
        &mut cgf().with_max_ellipses(2),
        &[],
        &one_step(vec![[small, big.clone(), mid.clone()].concat()]),
    );
    let s = &out.slots[1];
    assert_eq!(s.len(), 2);
    assert!(close(s[0].centre, mean(&big)) && close(s[1].centre, mean(&mid)));
    assert_eq!((s[0].weight, s[1].weight), (30.0 / 60.0, 20.0 / 60.0));
}

#[test]
fn slot_zero_is_one_unit_weight_circle_per_tracked_person() {
    let tracks = [
        Track {
            id: 1,
            history: vec![DVec2::new(0.0, 0.0), DVec2::new(0.1, 0.0)],
        },
        Track {
            id: 2,
            history: vec![DVec2::new(3.0, 4.0)],
        },
    ];
    let out = run(&mut cgf(), &tracks, &Prediction::default());
    assert_eq!(out.slots.len(), 1);
    let want = [DVec2::new(0.1, 0.0), DVec2::new(3.0, 4.0)].map(|centre| Ellipse {
        centre,
        semi_axes: DVec2::splat(R),
        angle: 0.0,
        weight: 1.0,
    });
    assert_eq!(out.slots[0], want);
}

#[test]
fn per_person_keeps_two_close_people_apart_while_pooled_merges_them() {
    let a = blob(DVec2::new(0.0, 0.0), 20, 0.1);
    let b = blob(DVec2::new(0.3, 0.0), 20, 0.1);
    let p = one_step(vec![a.clone(), b.clone()]);
    let pooled = run(&mut cgf(), &[], &p);
    assert_eq!(pooled.slots[1].len(), 1);
    assert_eq!(pooled.slots[1][0].weight, 1.0);
    let individual = run(&mut cgf().with_grouping(CgfGrouping::PerPerson), &[], &p);
    let s = &individual.slots[1];
    assert_eq!(s.len(), 2);
    assert_eq!((s[0].weight, s[1].weight), (0.5, 0.5));
    assert!(close(s[0].centre, mean(&a)) && close(s[1].centre, mean(&b)));
}

#[test]
fn single_sample_predictions_still_yield_person_sized_circles() {
    // CVM-style: one sample per person per step, far below min_samples.
    let steps = 4;
    let people = [
        DVec2::new(0.0, 0.0),
        DVec2::new(0.1, 0.0),
        DVec2::new(6.0, 2.0),
    ];
    let samples = people
        .iter()
        .map(|p| {
            (1..=steps)
                .map(|k| vec![*p + k as f64 * DVec2::new(0.3, 0.0)])
                .collect()
        })
        .collect();
    let p = Prediction {
        ids: vec![0, 1, 2],
        samples,
    };
    for grouping in [CgfGrouping::Pooled, CgfGrouping::PerPerson] {
        let out = run(&mut cgf().with_grouping(grouping), &[], &p);
        assert_eq!(out.slots.len(), steps + 1);
        for (k, slot) in out.slots.iter().enumerate().skip(1) {
            assert_eq!(slot.len(), 3, "{grouping:?} step {k}");
            for (e, person) in slot.iter().zip(people) {
                assert!(close(e.centre, person + k as f64 * DVec2::new(0.3, 0.0)));
                assert_eq!(
                    (e.semi_axes, e.angle, e.weight),
                    (DVec2::splat(R), 0.0, 1.0 / 3.0)
                );
            }
        }
    }
}

#[test]
fn reusing_the_grouper_and_the_output_gives_the_same_answer() {
    let mut g = cgf();
    let big = one_step(vec![
        blob(DVec2::ZERO, 40, 0.4),
        blob(DVec2::new(3.0, 0.0), 15, 0.2),
    ]);
    let small = one_step(vec![blob(DVec2::new(1.0, 1.0), 12, 0.2)]);
    let fresh = run(&mut cgf(), &[], &small);
    let mut out = ObstacleForecast::default();
    g.group(&[], &big, &mut out);
    g.group(&[], &small, &mut out);
    assert_eq!(out, fresh);
}

#[test]
fn non_finite_samples_are_ignored() {
    let mut s = blob(DVec2::ZERO, 20, 0.3);
    let clean = mean(&s);
    s.push(DVec2::new(f64::NAN, 0.0));
    s.push(DVec2::splat(f64::INFINITY));
    let out = run(
        &mut cgf(),
        &[],
        &one_step(vec![s, vec![DVec2::new(f64::NAN, 1.0)]]),
    );
    assert_eq!(out.slots[1].len(), 1);
    assert!(close(out.slots[1][0].centre, clean));
}

fn arb_point() -> impl Strategy<Value = DVec2> {
    (-3.0..3.0f64, -3.0..3.0f64).prop_map(|(x, y)| DVec2::new(x, y))
}

fn arb_prediction() -> impl Strategy<Value = Prediction> {
    (0usize..6, 1usize..4)
        .prop_flat_map(|(people, steps)| {
            // Some people near a shared centre so that pooled clusters mix several people.
            let person = (
                arb_point(),
                prop::collection::vec(prop::collection::vec(arb_point(), 0..30), steps),
            );
            prop::collection::vec(person, people)
        })
        .prop_map(|people| Prediction {
            ids: (0..people.len() as u32).collect(),
            samples: people
                .into_iter()
                .map(|(c, steps)| {
                    steps
                        .into_iter()
                        .map(|s| s.into_iter().map(|d| c + 0.2 * d).collect())
                        .collect()
                })
                .collect(),
        })
}

proptest! {
    #[test]
    fn weights_never_exceed_one_and_semi_axes_never_undercut_the_radius(
        prediction in arb_prediction(),
        eps in 0.05..1.0f64,
        min_samples in 1usize..12,
        k_sigma in 0.0..4.0f64,
        max_ellipses in 1usize..8,
        full in any::<bool>(),
        pooled in any::<bool>(),
    ) {
        let cfg = CgfConfig {
            eps_m: Metres(eps),
            min_samples,
            k_sigma,
            max_ellipses,
            covariance: if full { CovarianceModel::Full } else { CovarianceModel::AxisAligned },
            grouping: if pooled { CgfGrouping::Pooled } else { CgfGrouping::PerPerson },
        };
        let out = run(&mut Cgf::new(&cfg, R), &[], &prediction);
        let steps = prediction.samples.iter().map(Vec::len).max().unwrap_or(0);
        prop_assert_eq!(out.slots.len(), steps + 1);
        for slot in &out.slots[1..] {
            prop_assert!(slot.len() <= max_ellipses);
            let sum: f64 = slot.iter().map(|e| e.weight).sum();
            prop_assert!(sum <= 1.0 + 1e-9, "weights sum to {}", sum);
            for e in slot {
                prop_assert!(e.weight > 0.0);
                prop_assert!(e.semi_axes.x >= R && e.semi_axes.y >= R, "{:?}", e);
                prop_assert!(e.centre.is_finite() && e.angle.is_finite());
            }
        }
    }
}

#[test]
fn a_person_whose_samples_are_all_noise_is_kept_as_one_ellipse() {
    use fonav_rt_config::Config;
    use fonav_shared_types::{Grouper, ObstacleForecast, Prediction, Track};
    use glam::DVec2;
    let cfg = Config::default_config();
    let mut cgf = fonav_grouper::Cgf::new(&cfg.cgf, 0.2);
    // 20 samples 1 m apart on a line: no two within eps = 0.5, so DBSCAN calls all noise.
    let samples: Vec<DVec2> = (0..20).map(|i| DVec2::new(f64::from(i), 0.0)).collect();
    let prediction = Prediction {
        ids: vec![1],
        samples: vec![vec![samples]],
    };
    let tracks = [Track {
        id: 1,
        history: vec![DVec2::ZERO],
    }];
    let mut out = ObstacleForecast::default();
    cgf.group(&tracks, &prediction, &mut out);
    assert_eq!(out.slots[1].len(), 1);
    let e = out.slots[1][0];
    // Mean x = 9.5; σ_x of 0..19 = √((20² − 1)/12) = 5.766; semi-axis 3σ + 0.2.
    assert!((e.centre - DVec2::new(9.5, 0.0)).length() < 1e-9);
    assert!((e.semi_axes.max_element() - (3.0 * (399.0f64 / 12.0).sqrt() + 0.2)).abs() < 1e-9);
    assert_eq!(e.weight, 1.0);
}
