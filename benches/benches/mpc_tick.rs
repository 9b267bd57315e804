//! Criterion: one MPC tick, SCP (`Mpc::solve_instance`) and PANOC, over a handful of instances
//! recorded in-process from one S2 episode at start-up.

use criterion::{Criterion, criterion_group, criterion_main};
use fonav_benches::record::{record, subsample};
use fonav_harness::ConfigLayers;
use fonav_mpc::{Mpc, MpcParams, PanocSettings};
use fonav_sim::Scenario;
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let sc = Scenario::load("s2").expect("built-in scenario s2");
    let cfg = ConfigLayers::default().build(Some(&sc)).expect("s2 preset");
    let p = MpcParams::from_config(&cfg);
    // Evenly spaced ticks of one episode: free driving, people close, arrival.
    let inst = subsample(record(&sc, &cfg, 1, 1).expect("MPC with CVM"), 16);
    assert!(!inst.is_empty(), "the S2 episode recorded no tick");
    let mut g = c.benchmark_group(format!("mpc_tick/{}_instances", inst.len()));
    g.sample_size(20);
    let mut mpc = Mpc::new(p.clone());
    g.bench_function("scp_clarabel", |b| {
        b.iter(|| {
            for i in &inst {
                black_box(mpc.solve_instance(black_box(i)));
            }
        })
    });
    let settings = PanocSettings::default();
    g.bench_function("panoc_open", |b| {
        b.iter(|| {
            for i in &inst {
                black_box(black_box(i).solve_panoc(&p, &settings));
            }
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
