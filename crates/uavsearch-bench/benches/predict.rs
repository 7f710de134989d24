//! Criterion benchmark of one Eq 10 prediction step on the paper's 80 x 80 map with three UAVs.

use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use uavsearch_core::maps::{predict, FieldPrediction, FineShape, ForceField, UavPose};
use uavsearch_core::{Scenario, World};

fn bench_predict(c: &mut Criterion) {
    let w = World::new(Scenario::paper(), 1).unwrap();
    let uavs = w.uav_positions();
    let headings = [[1.0, 0.0], [std::f64::consts::FRAC_1_SQRT_2, std::f64::consts::FRAC_1_SQRT_2], [0.0, -1.0]];
    let shape = FineShape { rows: w.grid.my, cols: w.grid.mx, cell: w.grid.l_t };
    let m = w.scenario.motion.clone();
    let mut out = vec![0.0; w.maps.prob.len()];
    let field = ForceField::shared(&w.grid, &m);
    let poses: Vec<UavPose> = w.uav_cells.iter().zip([0usize, 1, 6]).map(|(&cell, control)| UavPose { cell, control }).collect();
    let mut row = uavsearch_core::maps::RowScratch::default();
    c.bench_function("predict_80x80_3uav", |b| {
        b.iter(|| predict(black_box(&w.maps.prob), shape, &uavs, &headings, &m, &mut out))
    });

    c.bench_function("predict_field_80x80_3uav", |b| {
        b.iter(|| FieldPrediction::exact(&w.grid, &field, &poses, m.l_tmax).run(black_box(&w.maps.prob), &mut out, &mut row))
    });
    for cut in [1e-3, 1e-2, 1e-1] {
        c.bench_function(&format!("predict_field_cut_{cut}"), |b| {
            let eq10 = FieldPrediction { grid: &w.grid, field: &field, uavs: &poses, l_tmax: m.l_tmax, cutoff: cut };
            b.iter(|| eq10.run(black_box(&w.maps.prob), &mut out, &mut row))
        });
    }
    c.bench_function("predict_80x80_0uav", |b| {
        b.iter(|| predict(black_box(&w.maps.prob), shape, &[], &[], &m, &mut out))
    });
}

criterion_group!(benches, bench_predict);
criterion_main!(benches);
