//! Property tests of areas with a mask (proptest): over random no-fly zones,
//! UAVs moved by random legal controls (`Grid::legal_controls`) and by the
//! priority decoder never stand in a masked cell; targets never do; the
//! probability map is 0 there and keeps its mass without sensing (Eq 10).

use proptest::prelude::*;
use uavsearch_core::encoding::priority;
use uavsearch_core::grid::N_CONTROLS;
use uavsearch_core::scenario::{AreaParams, NoFlyZone};
use uavsearch_core::{Grid, Prior, Scenario, World};

/// A 1500 x 1200 m area with a no-fly rectangle (x0, y0, w, h in metres,
/// offset by 30 m so that no edge runs through a cell centre) and a boundary
/// that cuts the north-east corner.
fn masked(x0: f64, y0: f64, w: f64, h: f64) -> Scenario {
    let (x0, y0) = (x0 + 30.0, y0 + 30.0);
    let (x1, y1) = ((x0 + w).min(1500.0), (y0 + h).min(1200.0));
    Scenario {
        area: AreaParams {
            width: 1500.0,
            height: 1200.0,
            boundary: vec![[0.0, 0.0], [1500.0, 0.0], [1500.0, 630.0], [930.0, 1200.0], [0.0, 1200.0]],
            ..AreaParams::default()
        },
        no_fly: vec![NoFlyZone { polygon: vec![[x0, y0], [x1, y0], [x1, y1], [x0, y1]] }],
        targets: vec![Prior::Uniform, Prior::Normal { mean: [700.0, 500.0], cov: [[90000.0, 0.0], [0.0, 90000.0]] }],
        ..Scenario::paper()
    }
}

/// UAV start positions: the centres of the free cells at the given ranks.
fn with_uavs(mut s: Scenario, picks: &[usize]) -> Option<Scenario> {
    let mut probe = s.clone();
    probe.uavs = vec![];
    let g = Grid::of(&probe);
    let free: Vec<usize> = (0..g.n_cells()).filter(|&c| g.is_free(c)).collect();
    if free.len() < picks.len() + 4 {
        return None;
    }
    let mut cells: Vec<usize> = picks.iter().map(|&p| free[p % free.len()]).collect();
    cells.sort();
    cells.dedup();
    s.uavs = cells.iter().map(|&c| g.center(c).into()).collect();
    s.validate().ok().map(|_| s)
}

fn check(w: &World) -> Result<(), TestCaseError> {
    let g = &w.grid;
    for &c in &w.uav_cells {
        prop_assert!(g.is_free(c), "a UAV in masked cell {c}");
    }
    for &t in &w.targets {
        let (r, c) = g.cell_of(t);
        prop_assert!(g.is_free(g.index(r, c)), "a target at {t:?} in a masked cell");
    }
    for fr in 0..g.my {
        for fc in 0..g.mx {
            let cell = g.index(fr / g.gamma_t, fc / g.gamma_t);
            if !g.is_free(cell) {
                prop_assert_eq!(w.maps.prob[fr * g.mx + fc], 0.0);
            }
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    #[test]
    fn random_legal_moves_keep_everyone_off_the_mask(
        x0 in 0.0..1300.0f64, y0 in 0.0..1000.0f64, w in 100.0..700.0f64, h in 100.0..700.0f64,
        picks in prop::collection::vec(0usize..10_000, 1..4), seed in 0u64..1000,
        moves in prop::collection::vec(0usize..N_CONTROLS * 16, 5..25),
    ) {
        let s = with_uavs(masked(x0, y0, w, h), &picks);
        prop_assume!(s.is_some());
        let mut s = s.unwrap();
        s.sensing.p_max = 0.0;
        s.sensing.p_min = 0.0;
        s.sensing.p_false = 0.0;
        let mut world = World::new(s, seed).unwrap();
        let m0: f64 = world.maps.prob.iter().sum();
        check(&world)?;
        for (k, &m) in moves.iter().enumerate() {
            // Each UAV takes one of its legal controls (the one place legality is decided).
            let mut cells = world.uav_cells.clone();
            let mut controls = Vec::new();
            for i in 0..cells.len() {
                let legal: Vec<usize> = world.grid.legal_controls(&cells, i).iter().enumerate().filter(|(_, &ok)| ok).map(|(u, _)| u).collect();
                let u = legal[(m + 7 * i + k) % legal.len()];
                cells[i] = world.grid.apply(cells[i], u).unwrap();
                controls.push(u as i64);
            }
            world.step(&controls).unwrap();
            check(&world)?;
        }
        let m1: f64 = world.maps.prob.iter().sum();
        prop_assert!((m0 - m1).abs() <= 1e-9 * m0, "mass {m0} -> {m1}");
    }

    #[test]
    fn decoded_plans_stay_on_free_cells(
        x0 in 0.0..1300.0f64, y0 in 0.0..1000.0f64, w in 100.0..700.0f64, h in 100.0..700.0f64,
        picks in prop::collection::vec(0usize..10_000, 1..4),
        genes in prop::collection::vec(0u32..180, 10),
    ) {
        let s = with_uavs(masked(x0, y0, w, h), &picks);
        prop_assume!(s.is_some());
        let s = s.unwrap();
        let world = World::new(s, 0).unwrap();
        let (g, n, nk) = (&world.grid, world.uav_cells.len(), 12);
        let searching: Vec<usize> = (0..n).collect();
        let mut out = Vec::new();
        priority::decode(g, &world.uav_cells, &searching, nk, &genes, &mut out);
        prop_assert_eq!(out.len(), n * nk);
        let mut cells = world.uav_cells.clone();
        for q in 0..nk {
            for s in 0..n {
                let u = out[s * nk + q] as usize;
                prop_assert!(g.legal(&cells, s, u), "UAV {s} step {q}: control {u} is not legal");
                cells[s] = g.apply(cells[s], u).unwrap();
                prop_assert!(g.is_free(cells[s]));
            }
        }
    }
}
