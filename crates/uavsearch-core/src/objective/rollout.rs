//! The faithful evaluation of a candidate: its own UAV path drives Eq 10 and
//! the virtual no-detection updates, step by step (Section 4.2).

use super::problem::{EvalScratch, PlanProblem};
use crate::grid::STAY;
use crate::maps::{cap_at_one, certainty_visit, filter_false_alarm, predict_with_field_on, reading_likelihood};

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
        // p^-(t_{k+q} | t_k) by Eq 10 from the candidate's UAV state.
        if pb.predict {
            predict_with_field_on(&s.p, g, &pb.field, &pb.visible(&poses), pb.l_tmax, pb.force_cutoff, pb.prediction_threads, &mut s.p2, &mut s.rows);
            cap_at_one(&mut s.p2);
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
