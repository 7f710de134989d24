//! Property tests of the world model's invariants (proptest).

use proptest::prelude::*;
use uavsearch_core::grid::{Grid, N_CONTROLS};
use uavsearch_core::maps::{predict, FieldPrediction, FineShape, ForceField, RowScratch, UavPose};
use uavsearch_core::model::{diffusion, evasive_force, step_distribution};
use uavsearch_core::scenario::{AreaParams, MotionParams};
use uavsearch_core::{Scenario, World};

fn small_area() -> AreaParams {
    AreaParams { width: 1000.0, height: 800.0, l_u: 100.0, l_t: 50.0, ..AreaParams::default() }
}

/// The exact Eq 8-10 with libm's erfc, by scatter: the reference for the fast paths.
fn predict_reference(p: &[f64], rows: usize, cols: usize, cell: f64, uavs: &[[f64; 2]], hd: &[[f64; 2]], m: &MotionParams) -> Vec<f64> {
    let mut out = vec![0.0; p.len()];
    for r in 0..rows {
        for c in 0..cols {
            let x = [(c as f64 + 0.5) * cell, (r as f64 + 0.5) * cell];
            let (shift, sigma) = step_distribution(evasive_force(x, uavs, hd, m), m.l_tmax);
            let mut wx = diffusion::axis_weights(shift[0], sigma, cell);
            let mut wy = diffusion::axis_weights(shift[1], sigma, cell);
            // Rounding residue of the second differences is not mass (diffusion::NOISE).
            for w in [&mut wx, &mut wy] {
                let cut = diffusion::NOISE * w.iter().map(|v| v.max(0.0)).sum::<f64>();
                w.iter_mut().for_each(|v| if *v <= cut { *v = 0.0 });
            }
            if c == 0 { wx[0] = 0.0 }
            if c + 1 == cols { wx[2] = 0.0 }
            if r == 0 { wy[0] = 0.0 }
            if r + 1 == rows { wy[2] = 0.0 }
            // An axis with no weight inside (a saturated step of exactly L_Tmax = L_T
            // out of the map) keeps its mass in place: the limit of shorter steps.
            for w in [&mut wx, &mut wy] {
                if w.iter().map(|v| v.max(0.0)).sum::<f64>() <= 0.0 {
                    *w = [0.0, 1.0, 0.0];
                }
            }
            let (sx, sy): (f64, f64) = (wx.iter().map(|v| v.max(0.0)).sum(), wy.iter().map(|v| v.max(0.0)).sum());
            for dy in 0..3 {
                for dx in 0..3 {
                    let w = wx[dx].max(0.0) * wy[dy].max(0.0) / (sx * sy);
                    if w > 0.0 {
                        out[(r + dy - 1) * cols + c + dx - 1] += w * p[r * cols + c];
                    }
                }
            }
        }
    }
    out
}

fn map_strategy(n: usize) -> impl Strategy<Value = Vec<f64>> {
    prop::collection::vec(prop_oneof![Just(0.0), 0.0..1.0f64, 0.0..1e-6f64], n)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn stencils_sum_to_one(sx in -40.0..40.0f64, sy in -40.0..40.0f64, sigma in 0.0..14.0f64) {
        let s = diffusion::stencil([sx, sy], sigma, 50.0);
        let sum: f64 = s.iter().flatten().sum();
        prop_assert!((sum - 1.0).abs() < 1e-12);
        prop_assert!(s.iter().flatten().all(|&v| v >= 0.0));
    }

    #[test]
    fn predict_conserves_mass_and_matches_reference(
        p in map_strategy(16 * 20),
        ux in 0.0..1000.0f64, uy in 0.0..800.0f64, hx in -1.0..1.0f64, hy in -1.0..1.0f64,
        a_a in 0.0..5.0f64,
    ) {
        let m = MotionParams { a_a, ..MotionParams::default() };
        let shape = FineShape { rows: 16, cols: 20, cell: 50.0 };
        let mut out = vec![0.0; p.len()];
        predict(&p, shape, &[[ux, uy]], &[[hx, hy]], &m, &mut out);
        let before: f64 = p.iter().sum();
        let after: f64 = out.iter().sum();
        prop_assert!((before - after).abs() <= 1e-9 * before.max(1.0));
        prop_assert!(out.iter().all(|&v| v >= 0.0));
        let exact = predict_reference(&p, 16, 20, 50.0, &[[ux, uy]], &[[hx, hy]], &m);
        // The table's G is within 3e-14 of the exact G (and is cut to 0 or z
        // beyond |z| = 7.25), so a value is off by at most ~1e-13 of the largest
        // source mass: 1e-6 relative wherever the value exceeds 1e-7 of it.
        let p_max = p.iter().cloned().fold(0.0, f64::max);
        for (a, b) in out.iter().zip(&exact) {
            prop_assert!((a - b).abs() <= 1e-6 * b.abs() + 1e-13 * p_max, "{a} vs {b}");
        }
    }

    #[test]
    fn table_forces_equal_direct_forces(
        p in map_strategy(16 * 20),
        cells in prop::collection::vec(0usize..80, 1..4),
        controls in prop::collection::vec(0usize..N_CONTROLS, 3),
    ) {
        let grid = Grid::new(&small_area());
        let m = MotionParams::default();
        let field = ForceField::new(&grid, &m);
        let poses: Vec<UavPose> = cells.iter().zip(&controls).map(|(&cell, &control)| UavPose { cell, control }).collect();
        let uavs: Vec<[f64; 2]> = poses.iter().map(|u| grid.center(u.cell)).collect();
        let hd: Vec<[f64; 2]> = poses.iter().map(|u| uavsearch_core::grid::heading_of(u.control)).collect();
        let mut a = vec![0.0; p.len()];
        let mut b = vec![0.0; p.len()];
        FieldPrediction::exact(&grid, &field, &poses, m.l_tmax).run(&p, &mut a, &mut RowScratch::default());
        predict(&p, FineShape { rows: grid.my, cols: grid.mx, cell: grid.l_t }, &uavs, &hd, &m, &mut b);
        let p_max = p.iter().cloned().fold(0.0, f64::max);
        for (x, y) in a.iter().zip(&b) {
            prop_assert!((x - y).abs() <= 1e-9 * y.abs() + 1e-14 * p_max, "{x} vs {y}, poses {poses:?}");
        }
    }

    #[test]
    fn world_keeps_invariants(seed in 0u64..1000, moves in prop::collection::vec(prop::collection::vec(0usize..N_CONTROLS, 3), 1..15)) {
        let scenario = Scenario { area: small_area(), uavs: vec![[150.0, 150.0].into(), [550.0, 450.0].into(), [850.0, 650.0].into()],
            targets: vec![uavsearch_core::Prior::Uniform, uavsearch_core::Prior::Uniform], ..Scenario::paper() };
        let mut w = World::new(scenario, seed).unwrap();
        for mv in moves {
            // Apply each UAV's wanted move if it is legal, else stay.
            let mut controls: Vec<i64> = vec![8; 3];
            for (i, &u) in mv.iter().enumerate() {
                controls[i] = u as i64;
                if w.check_controls(&controls).is_err() {
                    controls[i] = 8;
                }
            }
            let before: f64 = w.maps.prob.iter().sum();
            w.step(&controls).unwrap();
            let bad: Vec<f64> = w.maps.prob.iter().chain(&w.maps.certainty).chain(&w.maps.response).copied().filter(|v| !(0.0..=1.0).contains(v)).collect();
            prop_assert!(bad.is_empty(), "out of range: {bad:?}");
            let mut cells = w.uav_cells.clone();
            cells.sort();
            cells.dedup();
            prop_assert_eq!(cells.len(), 3);
            let mut t = w.target_cells();
            t.sort();
            t.dedup();
            prop_assert_eq!(t.len(), 2);
            prop_assert!(w.targets.iter().all(|&p| w.grid.contains(p)));
            prop_assert!(before.is_finite());
        }
    }

    #[test]
    fn bad_scenarios_are_errors_not_panics(
        width in -100.0..5000.0f64, l_u in -10.0..300.0f64, l_t in -10.0..120.0f64, gamma_d in -3i64..12,
        p_max in -0.5..1.5f64, p_min in -0.5..1.5f64, d_min in -50.0..500.0f64, d_max in -50.0..500.0f64,
        l_tmax in -10.0..100.0f64, c01 in -300000.0..300000.0f64, ux in -100.0..5000.0f64,
    ) {
        let mut s = Scenario::paper();
        s.area.width = width;
        s.area.l_u = l_u;
        s.area.l_t = l_t;
        s.sensing.gamma_d = gamma_d;
        s.sensing.p_max = p_max;
        s.sensing.p_min = p_min;
        s.sensing.d_min = d_min;
        s.sensing.d_max = d_max;
        s.motion.l_tmax = l_tmax;
        s.uavs[0] = [ux, s.uav_position(0)[1]].into();
        if let uavsearch_core::Prior::Normal { cov, .. } = &mut s.targets[1] {
            cov[0][1] = c01;
            cov[1][0] = c01;
        }
        match World::new(s, 1) {
            Ok(w) => prop_assert!(w.maps.prob.iter().all(|v| (0.0..=1.0).contains(v))),
            Err(e) => prop_assert!(!e.to_string().is_empty()),
        }
    }
}

/// A force amplitude anywhere in the accepted [0, 1e6], log-spread.
fn amplitude() -> impl Strategy<Value = f64> {
    prop_oneof![Just(0.0), Just(1e6), (-3.0..6.0f64).prop_map(|e| 10f64.powf(e))]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    /// Issue 12: the fast path of Eq 10 is exact over the whole range validation
    /// accepts (it lost mass once tanh |F| rounded to 1, from |F| of about 19).
    #[test]
    fn predict_is_exact_over_the_whole_accepted_range(
        p in map_strategy(12 * 14),
        uavs in prop::collection::vec((-400.0..1100.0f64, -400.0..1000.0f64), 1..8),
        heading in 0usize..N_CONTROLS,
        a_a in amplitude(), a_b in amplitude(), l_tmax in prop_oneof![Just(0.0), Just(50.0), 0.0..50.0f64],
        delta_a in 1.0..5000.0f64,
    ) {
        let m = MotionParams { a_a, a_b, l_tmax, delta_a, ..MotionParams::default() };
        let accepted = Scenario { motion: m.clone(), ..Scenario::paper() }.validate().is_ok();
        prop_assert!(accepted);
        let shape = FineShape { rows: 12, cols: 14, cell: 50.0 };
        let u: Vec<[f64; 2]> = uavs.iter().map(|&(x, y)| [x, y]).collect();
        let h = vec![uavsearch_core::grid::heading_of(heading); u.len()];
        let mut out = vec![0.0; p.len()];
        predict(&p, shape, &u, &h, &m, &mut out);
        let (before, after): (f64, f64) = (p.iter().sum(), out.iter().sum());
        prop_assert!((before - after).abs() <= 1e-12 * before.max(1e-300), "mass {before} -> {after}");
        let exact = predict_reference(&p, 12, 14, 50.0, &u, &h, &m);
        let p_max = p.iter().cloned().fold(0.0, f64::max);
        for (a, b) in out.iter().zip(&exact) {
            prop_assert!((a - b).abs() <= 1e-6 * b.abs() + 1e-13 * p_max, "{a} vs {b}");
        }
    }

    /// The world keeps the mass of its map without sensing, for any accepted force.
    #[test]
    fn world_keeps_mass_under_any_accepted_force(seed in 0u64..100, a_a in amplitude(), a_b in amplitude(),
                                                 moves in prop::collection::vec(0usize..N_CONTROLS, 1..6)) {
        let mut s = Scenario { area: small_area(), uavs: vec![[150.0, 150.0].into(), [550.0, 450.0].into(), [850.0, 650.0].into()], ..Scenario::paper() };
        s.targets = vec![uavsearch_core::Prior::Uniform];
        s.motion.a_a = a_a;
        s.motion.a_b = a_b;
        s.sensing.p_max = 0.0;
        s.sensing.p_min = 0.0;
        s.sensing.p_false = 0.0;
        let mut w = World::new(s, seed).unwrap();
        let m0: f64 = w.maps.prob.iter().sum();
        for u in moves {
            let mut c = vec![u as i64; 3];
            if w.check_controls(&c).is_err() { c = vec![8; 3]; }
            w.step(&c).unwrap();
        }
        let m1: f64 = w.maps.prob.iter().sum();
        prop_assert!((m0 - m1).abs() <= 1e-12 * m0, "{m0} -> {m1}");
    }
}
