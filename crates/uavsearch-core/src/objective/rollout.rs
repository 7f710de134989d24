//! The faithful evaluation of a candidate: its own UAV path drives Eq 10 and
//! the virtual no-detection updates, step by step (Section 4.2).

use super::problem::{EvalScratch, PlanProblem};
use crate::grid::STAY;
use crate::maps::{cap_at_one, certainty_visit, filter_false_alarm, reading_likelihood, FieldPrediction};
use crate::model::detection::DetectionWindow;

pub(super) fn evaluate(pb: &PlanProblem, controls: &[u8], s: &mut EvalScratch) -> f64 {
    let g = &pb.grid;
    let nk = pb.horizon;
    let (gt, mx) = (g.gamma_t, g.mx);
    s.p.clear();
    s.p.extend_from_slice(&pb.maps.prob);
    s.p2.resize(s.p.len(), 0.0);
    s.chi.clear();
    s.chi.extend_from_slice(&pb.maps.certainty);
    s.psi.clear();
    s.psi.extend_from_slice(&pb.maps.response);
    s.seen.resize(g.n_cells(), false);
    let mut poses = pb.uavs.clone();
    for (i, p) in poses.iter_mut().enumerate() {
        if !pb.searching.contains(&i) {
            p.control = STAY;
        }
    }
    let (mut j_e, mut j_h, mut j_r) = (0.0, 0.0, 0.0);
    for q in 1..=nk {
        for (si, &uav) in pb.searching.iter().enumerate() {
            let u = controls[si * nk + q - 1] as usize;
            poses[uav].cell = g.apply(poses[uav].cell, u).expect("candidate controls are legal");
            poses[uav].control = u;
        }
        // p^-(t_{k+q} | t_k) by Eq 10 from the candidate's UAV state. The
        // last step's map is read in the searching UAVs' windows only (J's
        // terms below; the virtual update after it is read by nothing): only
        // those rows are predicted, the same bits as in the whole map.
        if pb.predict {
            let visible = pb.visible(&poses);
            let eq10 = FieldPrediction { grid: g, field: &pb.field, uavs: &visible, l_tmax: pb.l_tmax, cutoff: pb.force_cutoff };
            if q == nk && !tests::whole_last_step() {
                window_rows(pb, &poses, &mut s.ranges);
                eq10.run_rows(&s.ranges, &s.p, &mut s.p2, &mut s.rows);
                for &(a, b) in &s.ranges {
                    cap_at_one(&mut s.p2[a * mx..b * mx]);
                }
            } else {
                eq10.run_on(pb.prediction_threads, &s.p, &mut s.p2, &mut s.rows);
                cap_at_one(&mut s.p2);
            }
            std::mem::swap(&mut s.p, &mut s.p2);
        }
        let w = pb.omega[q];
        for &uav in &pb.searching {
            let (e, h, r) = pb.window_terms(uav, poses[uav].cell, |_, fine, p_d, x| fine.products(&s.p, p_d, x), |c| s.chi[c], |c| s.psi[c]);
            j_e += w * e;
            j_h += w * h;
            j_r += w * r;
        }
        // No target is found in the virtual search: Eq 12, 14 and 17 in the
        // windows (UAV after UAV), Eq 13, 15 and 18 elsewhere.
        s.seen.iter_mut().for_each(|v| *v = false);
        for &uav in &pb.searching {
            // The likelihood of a reading in this UAV's window (maps::likelihood).
            let sensor = &pb.sensors[uav];
            let n_window = sensor.window.cells.len();
            let b = filter_false_alarm(&sensor.sensing, sensor.window.cells_around(g, poses[uav].cell).count(), n_window);
            for (k, c, p_d) in sensor.window.cells_around(g, poses[uav].cell) {
                let l = reading_likelihood(sensor.sensing.likelihood, p_d, b);
                s.seen[c] = true;
                let (row, col) = g.row_col(c);
                for fr in row * gt..(row + 1) * gt {
                    for fc in col * gt..(col + 1) * gt {
                        let f = fr * mx + fc;
                        s.p[f] = l.posterior(s.p[f], false); // Eq 12
                    }
                }
                s.chi[c] = certainty_visit(s.chi[c], p_d);
                s.psi[c] *= sensor.miss_response[k]; // Eq 17
            }
        }
        for (c, &seen) in s.seen.iter().enumerate() {
            if !seen {
                s.chi[c] *= pb.eta_h;
                s.psi[c] *= pb.eta_r2;
            }
        }
    }
    let j_g = if pb.guidance.is_some() {
        let end: Vec<(i64, i64)> = pb.searching.iter().map(|&i| g.row_col(poses[i].cell)).map(|(r, c)| (r as i64, c as i64)).collect();
        pb.guidance_term(&end)
    } else {
        0.0
    };
    pb.combine(j_e, j_h, j_r, j_g, controls)
}

/// The fine rows the searching UAVs' windows cover at `poses` (half-open,
/// ascending, merged), into `out`.
fn window_rows(pb: &PlanProblem, poses: &[crate::maps::UavPose], out: &mut Vec<(usize, usize)>) {
    let g = &pb.grid;
    out.clear();
    for &uav in &pb.searching {
        let (row, _) = g.row_col(poses[uav].cell);
        let (lo, hi) = row_extent(&pb.sensors[uav].window);
        let (a, b) = ((row as i64 + lo).max(0) as usize, (row as i64 + hi).min(g.ny as i64 - 1));
        if b >= a as i64 {
            out.push((a * g.gamma_t, (b as usize + 1) * g.gamma_t));
        }
    }
    out.sort_unstable();
    // Overlapping or touching ranges merged into the one before (in place).
    out.dedup_by(|next, kept| {
        let joins = next.0 <= kept.1;
        if joins {
            kept.1 = kept.1.max(next.1);
        }
        joins
    });
}

/// The smallest and largest row offset of a window's cells.
fn row_extent(w: &DetectionWindow) -> (i64, i64) {
    w.cells.iter().fold((i64::MAX, i64::MIN), |(lo, hi), c| (lo.min(c.d_row as i64), hi.max(c.d_row as i64)))
}

#[cfg(not(test))]
mod tests {
    /// A test can predict the last step's whole map, as before the rows alone.
    #[inline(always)]
    pub(super) fn whole_last_step() -> bool {
        false
    }
}

#[cfg(test)]
mod tests {
    use crate::grid::N_CONTROLS;
    use crate::objective::{EvalScratch, PlanProblem};
    use crate::scenario::{EvalMode, NoFlyZone, Scenario};
    use proptest::prelude::*;

    thread_local! {
        static WHOLE: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
    }

    pub(super) fn whole_last_step() -> bool {
        WHOLE.with(|c| c.get())
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(24))]

        /// J of a rollout with the last step's rows alone is J with its whole
        /// map, bit for bit: greedy's one step, and a horizon of several,
        /// with and without a no-fly zone, some UAVs searching.
        #[test]
        fn the_last_steps_rows_alone_give_the_same_objective(
            seed in 0u64..500, horizon in 1i64..4, masked in any::<bool>(), n_search in 1usize..4, steps in 0usize..6,
            genes in prop::collection::vec(0u8..N_CONTROLS as u8, 12),
        ) {
            let mut sc = Scenario::paper();
            sc.planner.mode = EvalMode::Rollout;
            sc.planner.horizon = Some(horizon);
            if masked {
                sc.no_fly = vec![NoFlyZone { polygon: vec![[1200.0, 1200.0], [2800.0, 1400.0], [2000.0, 3100.0]] }];
            }
            let mut w = crate::World::new(sc.clone(), seed).unwrap();
            for k in 0..steps {
                let c: Vec<i64> = (0..w.n_uavs()).map(|i| ((k + i + seed as usize) % N_CONTROLS) as i64).collect();
                if w.check_controls(&c).is_ok() {
                    w.step(&c).unwrap();
                }
            }
            let searching: Vec<usize> = (0..n_search.min(w.n_uavs())).collect();
            let pb = PlanProblem::new(&sc, &w.grid, w.field.clone(), &w.maps, w.poses(), searching.clone(), &w.active(), None);
            // A legal candidate: each gene's move where legal, else staying.
            let nk = horizon as usize;
            let mut cells: Vec<usize> = w.poses().iter().map(|p| p.cell).collect();
            let mut plan = vec![crate::grid::STAY as u8; searching.len() * nk];
            for q in 0..nk {
                for (si, &u) in searching.iter().enumerate() {
                    let m = genes[(si * nk + q) % genes.len()] as usize;
                    let m = if w.grid.legal(&cells, u, m) { m } else { crate::grid::STAY };
                    cells[u] = w.grid.apply(cells[u], m).unwrap();
                    plan[si * nk + q] = m as u8;
                }
            }
            let rows = pb.evaluate(&plan, &mut EvalScratch::default());
            WHOLE.with(|c| c.set(true));
            let whole = pb.evaluate(&plan, &mut EvalScratch::default());
            WHOLE.with(|c| c.set(false));
            prop_assert_eq!(rows.to_bits(), whole.to_bits(), "{} vs {}", rows, whole);
            // The scratch reused across candidates.
            let mut s = EvalScratch::default();
            prop_assert_eq!(pb.evaluate(&plan, &mut s).to_bits(), rows.to_bits());
            prop_assert_eq!(pb.evaluate(&plan, &mut s).to_bits(), rows.to_bits());
        }
    }
}
