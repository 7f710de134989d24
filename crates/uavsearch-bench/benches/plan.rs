//! Criterion benchmarks of a CSMTPE planning step (shared mode) on the paper's
//! cases 3:2 (N_K 10) and 6:2 (N_K 20), and of World.step on the paper scenario.
//! For `perf`: `cargo bench -p uavsearch-bench --bench plan -- NAME --profile-time 10`.

use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use uavsearch_core::planner::{build, PlanRequest};
use uavsearch_core::{Scenario, World};

/// The paper's scenario with `n_u` UAVs (3: the paper's; 6: the 6v2 preset's) and horizon `nk`.
fn case(n_u: usize, nk: i64) -> Scenario {
    let mut s = Scenario::paper();
    if n_u == 6 {
        for p in [[3150.0, 650.0], [3550.0, 2050.0], [2750.0, 3650.0]] {
            s.uavs.push(p.into());
        }
    }
    s.planner.horizon = Some(nk);
    s
}

fn bench_plan(c: &mut Criterion) {
    let mut g = c.benchmark_group("plan");
    g.sample_size(10);
    for (n_u, nk) in [(3, 10), (6, 20)] {
        let s = case(n_u, nk);
        let w = World::new(s.clone(), 0).unwrap();
        let searching: Vec<usize> = (0..w.n_uavs()).collect();
        let mut seed = 0u64;
        g.bench_function(format!("csmtpe_{n_u}_{nk}_shared"), |b| {
            b.iter(|| {
                // A fresh planner per step, as at a mission's start; the seed varies the run.
                let mut p = build("csmtpe", &s).unwrap();
                seed += 1;
                black_box(p.plan(&PlanRequest { world: &w, searching: &searching, step: 0, seed, view: None }).evaluations)
            })
        });
    }
    g.finish();
}

fn bench_world(c: &mut Criterion) {
    // The paper UAVs' pattern of legal moves: five steps east, north, west, south.
    let moves: [[i64; 3]; 4] = [[0, 0, 0], [6, 6, 6], [4, 4, 4], [2, 2, 2]];
    let mut w = World::new(Scenario::paper(), 0).unwrap();
    let mut k = 0usize;
    c.bench_function("world_step_paper", |b| {
        b.iter(|| {
            if k % 200 == 0 {
                w = World::new(Scenario::paper(), 0).unwrap();
            }
            w.step(&moves[(k / 5) % 4]).unwrap();
            k += 1;
        })
    });
}

criterion_group!(benches, bench_plan, bench_world);
criterion_main!(benches);
