//! Bit-for-bit identity with the implementation this one replaced (the
//! frozen copy in `prediction_reference`), over maps of every shape the
//! validation accepts, with and without masks, zero rows and saturated forces.
use super::*;
use crate::grid::Grid;
use crate::maps::prediction_reference as reference;
use crate::scenario::{AreaParams, NoFlyZone, Scenario};
use proptest::prelude::*;

thread_local! {
    static BY_ZERO_FORCE: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

/// In a test that asks for it, the fast physics is its definition (the
/// exact path, with no force on the cut cells).
pub(super) fn cut_by_zero_force() -> bool {
    BY_ZERO_FORCE.with(|c| c.get())
}

pub(super) fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

fn map(n: usize, seed: u64, zero_rows: usize, cols: usize) -> Vec<f64> {
    let mut rng = crate::rng::from_seed(seed);
    use rand::RngExt;
    let mut p: Vec<f64> = (0..n).map(|_| if rng.random::<f64>() < 0.1 { 0.0 } else { rng.random::<f64>().powi(3) }).collect();
    for r in 0..zero_rows.min(n / cols.max(1)) {
        let row = (r * 7) % (n / cols);
        p[row * cols..(row + 1) * cols].fill(0.0);
    }
    p
}

fn motion(strength: f64) -> MotionParams {
    MotionParams { a_a: strength, a_b: 0.8 * strength, ..MotionParams::default() }
}

/// A grid of `nx` x `ny` mission cells of gamma_T = `gt`, with a triangular
/// no-fly zone if `masked` (and the grid has room for one).
pub(super) struct Shape {
    pub nx: usize,
    pub ny: usize,
    pub gt: usize,
    pub masked: bool,
}

/// A field-path case: the scenario, grid, force tables, map and UAVs.
pub(super) type FieldCase = (Scenario, Grid, ForceField, Vec<f64>, Vec<UavPose>);

/// A field-path case on `shape`: the scenario, its grid and force tables, a
/// map of zeros on masked cells, and `n_uavs` UAVs on free cells; None when
/// no cell is free. With `short_step`, L_Tmax at most 0.8 L_T.
pub(super) fn field_case(shape: Shape, seed: u64, zero_rows: usize, strength: f64, n_uavs: usize, short_step: bool) -> Option<FieldCase> {
    let Shape { nx, ny, gt, masked } = shape;
    let l_u = 100.0;
    let area = AreaParams { width: nx as f64 * l_u, height: ny as f64 * l_u, l_u, l_t: l_u / gt as f64, boundary: Vec::new(), geo: None };
    let mut sc = Scenario { area, ..Scenario::paper() };
    sc.motion = motion(strength);
    if short_step {
        sc.motion.l_tmax = sc.motion.l_tmax.min(0.8 * sc.area.l_t);
    }
    if masked && nx > 2 && ny > 2 {
        let (w, h) = (sc.area.width, sc.area.height);
        sc.no_fly = vec![NoFlyZone { polygon: vec![[0.3 * w, 0.3 * h], [0.7 * w, 0.35 * h], [0.5 * w, 0.8 * h]] }];
    }
    let grid = Grid::of(&sc);
    let field = ForceField::new(&grid, &sc.motion);
    let free: Vec<usize> = (0..grid.n_cells()).filter(|&c| grid.is_free(c)).collect();
    if free.is_empty() {
        return None;
    }
    let mut p = map(grid.n_fine(), seed, zero_rows, grid.mx);
    if let Some(m) = grid.mask.as_deref() {
        for fr in 0..grid.my {
            for fc in 0..grid.mx {
                if !m.fine_free(fr as i64, fc as i64) {
                    p[fr * grid.mx + fc] = 0.0;
                }
            }
        }
    }
    let poses: Vec<UavPose> = (0..n_uavs).map(|i| UavPose { cell: free[(seed as usize * 31 + i * 17) % free.len()], control: (seed as usize + 5 * i) % 9 }).collect();
    Some((sc, grid, field, p, poses))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    #[test]
    fn the_field_path_is_the_old_one_bit_for_bit(
        nx in 1usize..14, ny in 1usize..14, gt in 1usize..4, seed in 0u64..1000, zero_rows in 0usize..4,
        strength in prop::sample::select(vec![0.0, 0.3, 1.0, 5.0, 40.0]),
        masked in any::<bool>(), n_uavs in 0usize..4,
    ) {
        let case = field_case(Shape { nx, ny, gt, masked }, seed, zero_rows, strength, n_uavs, false);
        prop_assume!(case.is_some());
        let Some((sc, grid, field, p, poses)) = case else { unreachable!() };
        let (mut a, mut b) = (vec![0.0; p.len()], vec![0.0; p.len()]);
        let mut s = RowScratch::default();
        FieldPrediction::exact(&grid, &field, &poses, sc.motion.l_tmax).run(&p, &mut a, &mut s);
        let mut rs = reference::RowScratch::default();
        reference::predict_with_field(&p, &grid, &field, &poses, sc.motion.l_tmax, &mut b, &mut rs);
        prop_assert_eq!(bits(&a), bits(&b));
        // The scratch is reused across calls and shapes.
        FieldPrediction::exact(&grid, &field, &poses, sc.motion.l_tmax).run(&b, &mut a, &mut s);
        let b2 = b.clone();
        reference::predict_with_field(&b2, &grid, &field, &poses, sc.motion.l_tmax, &mut b, &mut rs);
        prop_assert_eq!(bits(&a), bits(&b));
    }

    #[test]
    fn the_fast_physics_is_the_exact_path_with_no_force_on_the_cut_cells(
        nx in 1usize..14, ny in 1usize..14, gt in 1usize..4, seed in 0u64..1000, zero_rows in 0usize..4,
        strength in prop::sample::select(vec![0.3, 1.0, 5.0]), masked in any::<bool>(), n_uavs in 1usize..4,
        cutoff in prop::sample::select(vec![1e-4, 1e-3, 1e-2, 0.1]),
    ) {
        // Every shape and mask validation accepts, but widths of 4k fine
        // columns: at others the exact path evaluates the last G of a row
        // by the scalar code, which differs from the vector code by rounding
        // (model::gtable), and the fast path evaluates every G by the vector code.
        let nx = if (nx * gt) % 4 == 0 { nx } else { 4 * nx.div_ceil(4) };
        let case = field_case(Shape { nx, ny, gt, masked }, seed, zero_rows, strength, n_uavs, true);
        prop_assume!(case.is_some());
        let Some((sc, grid, field, mut p, poses)) = case else { unreachable!() };
        prop_assert_eq!(grid.mx % 4, 0);
        let (mut a, mut b) = (vec![0.0; p.len()], vec![0.0; p.len()]);
        let mut s = RowScratch::default();
        for _ in 0..2 {
            FieldPrediction { grid: &grid, field: &field, uavs: &poses, l_tmax: sc.motion.l_tmax, cutoff }.run(&p, &mut a, &mut s);
            BY_ZERO_FORCE.with(|c| c.set(true));
            FieldPrediction { grid: &grid, field: &field, uavs: &poses, l_tmax: sc.motion.l_tmax, cutoff }.run(&p, &mut b, &mut RowScratch::default());
            BY_ZERO_FORCE.with(|c| c.set(false));
            prop_assert_eq!(bits(&a), bits(&b));
            // Mass kept; again from the predicted map, the scratch reused.
            let (ma, mp): (f64, f64) = (a.iter().sum(), p.iter().sum());
            prop_assert!((ma - mp).abs() <= 1e-12 * mp.max(1.0), "{} vs {}", ma, mp);
            p = a.clone();
        }
    }

    #[test]
    fn some_rows_alone_are_those_of_the_whole_map(
        nx in 1usize..12, ny in 1usize..12, gt in 1usize..4, seed in 0u64..1000, zero_rows in 0usize..4,
        strength in prop::sample::select(vec![0.0, 1.0, 5.0]), masked in any::<bool>(), n_uavs in 0usize..4,
        cuts in prop::collection::vec(0usize..40, 0..6),
    ) {
        let case = field_case(Shape { nx, ny, gt, masked }, seed, zero_rows, strength, n_uavs, false);
        prop_assume!(case.is_some());
        let Some((sc, grid, field, p, poses)) = case else { unreachable!() };
        let mut whole = vec![0.0; p.len()];
        FieldPrediction::exact(&grid, &field, &poses, sc.motion.l_tmax).run(&p, &mut whole, &mut RowScratch::default());
        // Ranges from sorted cut points, every other span, some empty or past the map.
        let mut cuts = cuts;
        cuts.sort_unstable();
        let ranges: Vec<(usize, usize)> = cuts.chunks(2).filter(|c| c.len() == 2).map(|c| (c[0], c[1])).collect();
        let sentinel = f64::from_bits(0x7ff8_dead_beef_0000);
        let mut some = vec![sentinel; p.len()];
        let mut s = RowScratch::default();
        for _ in 0..2 {
            FieldPrediction::exact(&grid, &field, &poses, sc.motion.l_tmax).run_rows(&ranges, &p, &mut some, &mut s);
            for r in 0..grid.my {
                let row = r * grid.mx..(r + 1) * grid.mx;
                let inside = ranges.iter().any(|&(a, b)| a <= r && r < b);
                let want = if inside { bits(&whole[row.clone()]) } else { vec![sentinel.to_bits(); grid.mx] };
                prop_assert_eq!(bits(&some[row]), want, "row {} of {:?}", r, &ranges);
            }
        }
    }

    #[test]
    fn the_generic_path_is_the_old_one_bit_for_bit(
        rows in 1usize..30, cols in 1usize..30, seed in 0u64..1000,
        strength in prop::sample::select(vec![0.0, 1.0, 8.0, 60.0]), n_uavs in 0usize..4,
    ) {
        let cell = 50.0;
        let p = map(rows * cols, seed, 1, cols);
        let mut rng = crate::rng::from_seed(seed + 1);
        use rand::RngExt;
        let uavs: Vec<[f64; 2]> = (0..n_uavs).map(|_| [rng.random::<f64>() * cols as f64 * cell, rng.random::<f64>() * rows as f64 * cell]).collect();
        let headings: Vec<[f64; 2]> = (0..n_uavs).map(|i| if i == 0 { [0.0, 0.0] } else { [rng.random::<f64>() - 0.5, rng.random::<f64>() - 0.5] }).collect();
        let shape = FineShape { rows, cols, cell };
        let m = motion(strength);
        let (mut a, mut b) = (vec![0.0; p.len()], vec![0.0; p.len()]);
        predict(&p, shape, &uavs, &headings, &m, &mut a);
        reference::predict(&p, shape, &uavs, &headings, &m, &mut b);
        prop_assert_eq!(bits(&a), bits(&b));
    }
}

#[test]
fn every_build_gives_the_same_bits() {
    // The portable, AVX2 and AVX-512 builds of the body (those this CPU
    // runs), on the field path with and without a mask (exact and with the
    // fast physics) and on the generic path.
    let mut sc = Scenario::paper();
    sc.no_fly = vec![NoFlyZone { polygon: vec![[1200.0, 1200.0], [2800.0, 1400.0], [2000.0, 3100.0]] }];
    for sc in [Scenario::paper(), sc] {
        let w = crate::World::new(sc, 3).unwrap();
        let poses: Vec<UavPose> = w.uav_cells.iter().zip([0usize, 1, 6]).map(|(&cell, control)| UavPose { cell, control }).collect();
        let tuples: Vec<(usize, usize, usize)> = poses.iter().map(|u| (w.grid.row_col(u.cell).0, w.grid.row_col(u.cell).1, u.control)).collect();
        let shape = FineShape { rows: w.grid.my, cols: w.grid.mx, cell: w.grid.l_t };
        let xs: Vec<f64> = (0..shape.cols).map(|c| (c as f64 + 0.5) * shape.cell).collect();
        let (uavs, headings) = (w.uav_positions(), [[1.0, 0.0], [0.6, 0.8], [0.0, -1.0]]);
        let field = |cutoff| Forces::Field { field: &w.field, poses: &tuples, mask: w.grid.mask.as_deref(), cutoff };
        let generic = Forces::Generic { xs: &xs, uavs: &uavs, headings: &headings, motion: &w.scenario.motion };
        // The exact path, and the fast physics (its rows put by each build).
        let (exact, cut, cut_far) = (field(0.0), field(1e-3), field(0.1));
        for forces in [&exact, &cut, &cut_far, &generic] {
            let run = |isa| {
                let (mut out, mut s) = (vec![0.0; w.maps.prob.len()], RowScratch::default());
                predict_rows_on(isa, &w.maps.prob, shape, 40.0, forces, &mut s, &mut out);
                bits(&out)
            };
            let portable = run(crate::isa::Isa::Portable);
            for isa in crate::isa::all_available() {
                assert!(run(isa) == portable, "{isa:?}");
            }
        }
    }
}

#[test]
fn fast_physics_cuts_weak_forces_to_the_stencil_of_no_force() {
    let w = crate::World::new(Scenario::paper(), 3).unwrap();
    let poses: Vec<UavPose> = w.uav_cells.iter().zip([0usize, 1, 6]).map(|(&cell, control)| UavPose { cell, control }).collect();
    let n = w.maps.prob.len();
    let (mut exact, mut cut, mut none) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let mut s = RowScratch::default();
    FieldPrediction::exact(&w.grid, &w.field, &poses, 40.0).run(&w.maps.prob, &mut exact, &mut s);
    // A cut-off no force reaches changes nothing.
    FieldPrediction { grid: &w.grid, field: &w.field, uavs: &poses, l_tmax: 40.0, cutoff: 1e-300 }.run(&w.maps.prob, &mut cut, &mut s);
    assert_eq!(bits(&cut), bits(&exact));
    // A cut-off above every force is the prediction with no UAV, bit for
    // bit, border cells included (they take the border's weights of no force).
    FieldPrediction { grid: &w.grid, field: &w.field, uavs: &poses, l_tmax: 40.0, cutoff: 10.0 }.run(&w.maps.prob, &mut cut, &mut s);
    let shape = FineShape { rows: w.grid.my, cols: w.grid.mx, cell: w.grid.l_t };
    predict(&w.maps.prob, shape, &[], &[], &w.scenario.motion, &mut none);
    assert!(bits(&cut) == bits(&none), "the cut map differs from the map of no UAV");
    // Each cell cut or not, wherever it lies: only the cells not cut are
    // computed (gathered to the front of the scratch), and the map is that
    // of the definition, the exact path with no force on the cut cells (80
    // fine columns: the exact path's G is the vector evaluation's throughout).
    let mid = 2e-3;
    FieldPrediction { grid: &w.grid, field: &w.field, uavs: &poses, l_tmax: 40.0, cutoff: mid }.run(&w.maps.prob, &mut cut, &mut s);
    assert!(s.n_kept > 0 && s.n_kept < w.grid.mx, "the last row has cells cut and cells kept");
    let mut defined = vec![0.0; n];
    BY_ZERO_FORCE.with(|c| c.set(true));
    FieldPrediction { grid: &w.grid, field: &w.field, uavs: &poses, l_tmax: 40.0, cutoff: mid }.run(&w.maps.prob, &mut defined, &mut RowScratch::default());
    BY_ZERO_FORCE.with(|c| c.set(false));
    assert!(bits(&cut) == bits(&defined), "the fast map is not its definition");
    // In between: close to the exact map, mass kept, and not the same.
    FieldPrediction { grid: &w.grid, field: &w.field, uavs: &poses, l_tmax: 40.0, cutoff: 1e-3 }.run(&w.maps.prob, &mut cut, &mut s);
    let worst = cut.iter().zip(&exact).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    let top = exact.iter().copied().fold(0.0, f64::max);
    assert!(worst > 0.0 && worst < 1e-3 * top, "worst {worst:e} of {top:e}");
    let (ma, mb): (f64, f64) = (cut.iter().sum(), exact.iter().sum());
    assert!((ma - mb).abs() < 1e-9 * mb);
}

#[test]
fn the_cells_cut_on_the_paper_map() {
    // How much of the paper map the fast physics cuts at the start (the
    // three UAVs, controls E, NE, S), and the rows all cut (nothing of
    // Eq 5-9 computed; elsewhere only the kept cells are): docs/assumptions.md,
    // "Fast physics". Run with --nocapture to see the counts.
    let w = crate::World::new(Scenario::paper(), 0).unwrap();
    let g = &w.grid;
    let mut last = (0, 0);
    for cutoff in [1e-3, 1e-2, 0.1] {
        let (mut cut, mut rows_cut) = (0, 0);
        let mut s = RowScratch::default();
        s.reset(g.mx);
        for r in 0..g.my {
            s.clear_force();
            for (&cell, u) in w.uav_cells.iter().zip([0usize, 1, 6]) {
                let (ur, uc) = g.row_col(cell);
                w.field.add_row(u, ur, uc, r, &mut s.fx, &mut s.fy);
            }
            let any = mark_cut(&mut s, g.mx, cutoff);
            // The kept columns are those not cut, in order.
            let kept: Vec<usize> = (0..g.mx).filter(|&c| !s.cut[c]).collect();
            assert_eq!(s.kept[..s.n_kept].iter().map(|&c| c as usize).collect::<Vec<_>>(), kept);
            assert_eq!(any, kept.len() < g.mx);
            cut += g.mx - kept.len();
            rows_cut += kept.is_empty() as usize;
        }
        eprintln!("cut-off {cutoff}: {cut} cells cut of {}; {rows_cut} rows all cut", g.n_fine());
        assert!(cut > last.0 && rows_cut >= last.1, "{cutoff}: {cut} {rows_cut} after {last:?}");
        last = (cut, rows_cut);
    }
}

#[test]
fn the_paper_map_is_the_old_one_bit_for_bit() {
    let w = crate::World::new(Scenario::paper(), 3).unwrap();
    let poses: Vec<UavPose> = w.uav_cells.iter().zip([0usize, 1, 6]).map(|(&cell, control)| UavPose { cell, control }).collect();
    let (mut a, mut b) = (vec![0.0; w.maps.prob.len()], vec![0.0; w.maps.prob.len()]);
    let mut p = w.maps.prob.clone();
    let (mut s, mut rs) = (RowScratch::default(), reference::RowScratch::default());
    for _ in 0..5 {
        FieldPrediction::exact(&w.grid, &w.field, &poses, 40.0).run(&p, &mut a, &mut s);
        reference::predict_with_field(&p, &w.grid, &w.field, &poses, 40.0, &mut b, &mut rs);
        assert_eq!(bits(&a), bits(&b));
        p = a.clone();
    }
}
