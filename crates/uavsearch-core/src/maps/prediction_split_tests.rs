//! Eq 10 on two threads is the one-thread prediction bit for bit, wherever
//! the two sides meet and whichever side summed a row.
use super::super::tests::{bits, field_case, Shape};
use super::*;
use crate::grid::Grid;
use crate::maps::{FieldPrediction, ForceField, UavPose};
use proptest::prelude::*;

/// The sides run one after the other on this thread: first the bottom side
/// for `first` claims (or the top side, with `top_first`), then the other
/// for the rest, on the given vector build.
fn in_turn(isa: crate::isa::Isa, p: &[f64], grid: &Grid, field: &ForceField, poses: &[UavPose], l_tmax: f64, first: usize, top_first: bool) -> Vec<f64> {
    let shape = FineShape { rows: grid.my, cols: grid.mx, cell: grid.l_t };
    let tuples = FieldPrediction::exact(grid, field, poses, l_tmax).poses();
    let forces = Forces::Field { field, poses: &tuples, mask: grid.mask.as_deref(), cutoff: 0.0 };
    let mut out = vec![f64::NAN; p.len()];
    let claims = Claims::new(shape.rows);
    let x = Side { p, shape, l_tmax, forces: &forces, claims: &claims, out: OutRows { ptr: out.as_mut_ptr(), cols: shape.cols } };
    let (mut a, mut b) = (RowScratch::default(), RowScratch::default());
    side(isa, &x, top_first, &mut a, first);
    side(isa, &x, !top_first, &mut b, usize::MAX);
    assert!(claims.take(true).is_none(), "rows left unclaimed");
    out
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(32))]

    #[test]
    fn two_sides_give_the_one_thread_map_wherever_they_meet(
        nx in 1usize..12, ny in 1usize..12, gt in 1usize..4, seed in 0u64..1000, zero_rows in 0usize..4,
        strength in prop::sample::select(vec![0.0, 0.3, 1.0, 5.0, 40.0]),
        masked in any::<bool>(), n_uavs in 0usize..4, top_first in any::<bool>(),
    ) {
        let case = field_case(Shape { nx, ny, gt, masked }, seed, zero_rows, strength, n_uavs, false);
        prop_assume!(case.is_some());
        let Some((sc, grid, field, p, poses)) = case else { unreachable!() };
        let l_tmax = sc.motion.l_tmax;
        let mut one = vec![0.0; p.len()];
        FieldPrediction::exact(&grid, &field, &poses, l_tmax).run(&p, &mut one, &mut RowScratch::default());
        let one = bits(&one);
        // Every meeting point (each number of claims of the first side), on every build.
        for isa in crate::isa::all_available() {
            for first in 0..=grid.my.div_ceil(CHUNK) {
                let two = in_turn(isa, &p, &grid, &field, &poses, l_tmax, first, top_first);
                prop_assert_eq!(&bits(&two), &one, "{:?}, first side {} claims", isa, first);
            }
        }
        // And on the helper thread (it may or may not take part).
        let mut two = vec![f64::NAN; p.len()];
        let mut s = RowScratch::default();
        for _ in 0..3 {
            FieldPrediction::exact(&grid, &field, &poses, l_tmax).run_on(2, &p, &mut two, &mut s);
            prop_assert_eq!(&bits(&two), &one);
        }
    }
}

#[test]
fn on_the_paper_map_the_helper_takes_part_and_the_maps_are_the_same() {
    let _alone = crate::helper::tests::alone();
    let w = crate::World::new(crate::Scenario::paper(), 3).unwrap();
    let poses: Vec<UavPose> = w.uav_cells.iter().zip([0usize, 1, 6]).map(|(&cell, control)| UavPose { cell, control }).collect();
    let n = w.maps.prob.len();
    let (mut one, mut two) = (vec![0.0; n], vec![0.0; n]);
    let (mut s1, mut s2) = (RowScratch::default(), RowScratch::default());
    let mut p = w.maps.prob.clone();
    let shape = FineShape { rows: w.grid.my, cols: w.grid.mx, cell: w.grid.l_t };
    let tuples = FieldPrediction::exact(&w.grid, &w.field, &poses, 40.0).poses();
    let forces = Forces::Field { field: &w.field, poses: &tuples, mask: None, cutoff: 0.0 };
    let mut took = 0;
    for _ in 0..200 {
        FieldPrediction::exact(&w.grid, &w.field, &poses, 40.0).run(&p, &mut one, &mut s1);
        took += predict_split(crate::isa::best(), &p, shape, 40.0, &forces, &mut s2, &mut two) as usize;
        assert_eq!(bits(&one), bits(&two));
        p.clone_from(&one);
    }
    // The helper spins between calls, so it takes part in most of them
    // (unless the machine gives it no CPU at all meanwhile).
    assert!(took > 0, "the helper never took part");
}
