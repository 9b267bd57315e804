//! A warmed-up grouper allocates nothing per tick. Its own test binary, so that the counting
//! allocator sees no other test's allocations; it counts per thread, so that the test harness's
//! own threads (which allocate now and then on a loaded machine) are not counted either.

use fonav_grouper::Cgf;
use fonav_rt_config::{CgfConfig, CgfGrouping, CovarianceModel};
use fonav_shared_types::units::Metres;
use fonav_shared_types::{Grouper, ObstacleForecast, Prediction, Track};
use glam::DVec2;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

struct Counting;

thread_local! {
    // A const-initialised thread-local needs no allocation to reach.
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

fn count() {
    // `try_with`: a thread being torn down may still free and allocate.
    let _ = ALLOCATIONS.try_with(|n| n.set(n.get() + 1));
}

fn allocations() -> usize {
    ALLOCATIONS.with(Cell::get)
}

// SAFETY: forwards to the system allocator unchanged; only counts.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc(layout) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: same contract as the caller's.
        unsafe { System.dealloc(ptr, layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        // SAFETY: same contract as the caller's.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// 6 people × 50 samples × 20 steps, spreading out with the horizon; `shift` moves everyone.
fn scene(shift: f64) -> (Vec<Track>, Prediction) {
    let mut tracks = Vec::new();
    let mut prediction = Prediction::default();
    for p in 0..6 {
        let start = DVec2::new(p as f64 * 1.5 + shift, (p % 2) as f64);
        tracks.push(Track {
            id: p,
            history: vec![start],
        });
        prediction.ids.push(p);
        prediction.samples.push(
            (1..=20)
                .map(|k| {
                    (0..50)
                        .map(|i| {
                            let a = i as f64 * 2.4;
                            let r = 0.04 * k as f64 * (i as f64 / 50.0).sqrt();
                            start
                                + DVec2::new(0.3 * k as f64, 0.0)
                                + r * DVec2::new(a.cos(), a.sin())
                        })
                        .collect()
                })
                .collect(),
        );
    }
    (tracks, prediction)
}

#[test]
fn no_allocation_per_tick_after_warm_up() {
    for grouping in [CgfGrouping::Pooled, CgfGrouping::PerPerson] {
        let cfg = CgfConfig {
            eps_m: Metres(0.5),
            min_samples: 10,
            k_sigma: 3.0,
            max_ellipses: 15,
            covariance: CovarianceModel::Full,
            grouping,
        };
        let mut cgf = Cgf::new(&cfg, 0.2);
        let mut out = ObstacleForecast::default();
        // Two different ticks: warm up on both, then alternate them as a live run would.
        let ticks = [scene(0.0), scene(0.37)];
        for (tracks, prediction) in &ticks {
            cgf.group(tracks, prediction, &mut out);
        }
        let before = allocations();
        for (tracks, prediction) in ticks.iter().cycle().take(6) {
            cgf.group(tracks, prediction, &mut out);
        }
        assert_eq!(allocations() - before, 0, "{grouping:?}");
        assert_eq!(out.slots.len(), 21);
    }
}
