//! The grid DBSCAN against a brute-force oracle, plus hand-made edge cases.

use super::*;

/// Textbook O(n²) DBSCAN with this module's documented tie rule, as the oracle.
fn reference(points: &[DVec2], eps: f64, min_samples: usize) -> Vec<u32> {
    let n = points.len();
    let near = |i: usize, j: usize| (points[i] - points[j]).length() <= eps;
    let core: Vec<bool> = (0..n)
        .map(|i| (0..n).filter(|&j| near(i, j)).count() >= min_samples)
        .collect();
    let mut labels = vec![NOISE; n];
    let mut next = 0;
    for seed in 0..n {
        if !core[seed] || labels[seed] != NOISE {
            continue;
        }
        let mut stack = vec![seed];
        labels[seed] = next;
        while let Some(i) = stack.pop() {
            for j in 0..n {
                if core[j] && labels[j] == NOISE && near(i, j) {
                    labels[j] = next;
                    stack.push(j);
                }
            }
        }
        next += 1;
    }
    for i in (0..n).filter(|&i| !core[i]) {
        labels[i] = (0..n)
            .filter(|&j| core[j] && near(i, j))
            .map(|j| labels[j])
            .min()
            .unwrap_or(NOISE);
    }
    labels
}

/// A deterministic scatter straddling cell boundaries and negative coordinates, with a
/// dense knot (many points per cell) and exact duplicates.
fn scatter() -> Vec<DVec2> {
    let mut pts: Vec<DVec2> = (0..400)
        .map(|i| {
            let t = i as f64;
            DVec2::new(
                (t * 0.618_034).fract() * 6.0 - 3.0,
                (t * 0.414_214).fract() * 6.0 - 3.0,
            )
        })
        .collect();
    pts.extend(
        (0..60).map(|i| DVec2::new(1.0 + 0.003 * (i % 7) as f64, -1.0 + 0.004 * (i % 5) as f64)),
    );
    pts.extend_from_slice(&[DVec2::new(-2.5, 2.5); 4]);
    pts
}

#[test]
fn matches_the_brute_force_reference() {
    let pts = scatter();
    for (eps, min_samples) in [(0.4, 6), (0.25, 3), (0.7, 15), (0.1, 1), (0.3, 4)] {
        let mut db = Dbscan::new(eps, min_samples);
        db.run(&pts);
        let want = reference(&pts, eps, min_samples);
        assert_eq!(
            db.labels(),
            &want[..],
            "eps {eps}, min_samples {min_samples}"
        );
        assert_eq!(
            db.clusters(),
            want.iter()
                .filter(|&&l| l != NOISE)
                .max()
                .map_or(0, |m| *m as usize + 1)
        );
    }
}

#[test]
fn two_blobs_and_an_isolated_point() {
    let mut pts = Vec::new();
    for i in 0..5 {
        pts.push(DVec2::new(0.1 * i as f64, 0.0));
    }
    pts.push(DVec2::new(50.0, 50.0));
    for i in 0..5 {
        pts.push(DVec2::new(10.0, 0.1 * i as f64));
    }
    let mut db = Dbscan::new(0.25, 3);
    db.run(&pts);
    assert_eq!(db.clusters(), 2);
    assert!(db.labels()[..5].iter().all(|&l| l == 0));
    assert_eq!(db.labels()[5], NOISE);
    assert!(db.labels()[6..].iter().all(|&l| l == 1));
}

#[test]
fn eps_is_inclusive_and_border_points_join() {
    // 0 — 1 — 2 at spacing exactly eps: with min_samples 3 only the middle is core, and it
    // carries both ends into its cluster.
    let pts = [
        DVec2::new(0.0, 0.0),
        DVec2::new(0.5, 0.0),
        DVec2::new(1.0, 0.0),
    ];
    let mut db = Dbscan::new(0.5, 3);
    db.run(&pts);
    assert_eq!(db.clusters(), 1);
    assert_eq!(db.labels(), &[0, 0, 0]);
}

#[test]
fn non_finite_and_off_grid_points_are_noise() {
    let pts = [
        DVec2::new(f64::NAN, 0.0),
        DVec2::ZERO,
        DVec2::new(f64::INFINITY, 1.0),
        DVec2::splat(f64::MAX),
        DVec2::splat(-1e6),
    ];
    let mut db = Dbscan::new(0.5, 1);
    db.run(&pts);
    assert_eq!(db.labels(), &[NOISE, 0, NOISE, NOISE, 1]);
}

#[test]
fn empty_input_has_no_clusters() {
    let mut db = Dbscan::new(0.5, 1);
    db.run(&[]);
    assert_eq!((db.clusters(), db.labels().len()), (0, 0));
}

proptest::proptest! {
    #[test]
    fn grid_agrees_with_the_reference_on_random_points(
        raw in proptest::collection::vec((-2.0..2.0f64, -2.0..2.0f64), 0..120),
        eps in 0.05..1.0f64,
        min_samples in 1usize..8,
    ) {
        let pts: Vec<DVec2> = raw.into_iter().map(|(x, y)| DVec2::new(x, y)).collect();
        let mut db = Dbscan::new(eps, min_samples);
        db.run(&pts);
        proptest::prop_assert_eq!(db.labels(), &reference(&pts, eps, min_samples)[..]);
    }
}

#[test]
fn counting_sort_and_comparison_sort_agree() {
    // The scatter's bounding box is compact (counting sort); one far outlier makes it huge
    // (comparison sort). The outlier is noise and must change nothing else.
    let pts = scatter();
    let mut far = pts.clone();
    far.push(DVec2::new(1e4, -1e4));
    let (mut a, mut b) = (Dbscan::new(0.4, 6), Dbscan::new(0.4, 6));
    a.run(&pts);
    b.run(&far);
    assert_eq!(&b.labels()[..pts.len()], a.labels());
    assert_eq!(b.labels()[pts.len()], NOISE);
}
