//! The sensing of one step (Section 2.3, Eq 6).

use crate::grid::Grid;
use crate::maps::{filter_false_alarm, Observation};
use crate::model::DetectionWindow;
use crate::scenario::{FalseAlarmEdge, FalseAlarmModel, SensingParams};
use rand::RngExt;

/// Each UAV, in order, reads every free window cell inside the grid, in
/// row-major window order (a masked cell is not read, as a place outside the
/// grid; "inside the area" below means inside the grid and free). A cell holding a true target raises an alarm with probability
/// p^D (Eq 6). False alarms follow `s.false_alarm`:
///
/// - `per_uav`: with probability p^F the UAV raises one false alarm, in a cell
///   drawn uniformly from its window (the cells inside the area, or all
///   gamma_D^2 places with `false_alarm_edge = "lost"`);
/// - `per_cell`: every cell read raises a false alarm with probability p^F.
///
/// The stream is consumed by a fixed amount per UAV and step, wherever the UAV
/// is: per UAV, two uniforms for its false alarm (per_uav), then for each of
/// the gamma_D^2 window places, inside the area or not, one uniform for the
/// detection (and one for the false alarm, per_cell). So two planners run on
/// one seed see the same noise at every step. A UAV out of the mission
/// (`sensors.active`) consumes its draws too but reads nothing, so the other
/// UAVs' noise does not depend on when it flies.
///
/// Each UAV reads with its own window, Eq 6 and p^F (`uavs` tables).
pub fn sense<R: RngExt + ?Sized>(grid: &Grid, sensors: &Sensors<'_>, uav_cells: &[usize], target_cells: &[usize], rng: &mut R) -> Vec<Observation> {
    let n_max = sensors.windows.iter().map(|w| w.cells.len()).max().unwrap_or(0);
    let mut out = Vec::with_capacity(uav_cells.len() * n_max);
    let mut place_cells: Vec<Option<(usize, f64)>> = Vec::with_capacity(n_max);
    for (uav, &cell) in uav_cells.iter().enumerate() {
        let (window, s) = (&sensors.windows[uav], &sensors.sensing[uav]);
        let active = sensors.active.get(uav).copied().unwrap_or(true);
        let n_window = window.cells.len();
        place_cells.clear();
        place_cells.resize(n_window, None);
        for (k, c, p_d) in window.cells_around(grid, cell) {
            place_cells[k] = Some((c, p_d));
        }
        let n_inside = place_cells.iter().filter(|p| p.is_some()).count();
        let b = filter_false_alarm(s, n_inside, n_window);
        // per_uav: the window place of this UAV's false alarm, if it raises one.
        let mut false_place = None;
        if s.false_alarm == FalseAlarmModel::PerUav {
            let u_raise: f64 = rng.random();
            let u_cell: f64 = rng.random();
            if u_raise < s.p_false {
                false_place = match s.false_alarm_edge {
                    FalseAlarmEdge::Inside => {
                        let i = ((u_cell * n_inside as f64) as usize).min(n_inside.saturating_sub(1));
                        place_cells.iter().enumerate().filter(|(_, p)| p.is_some()).nth(i).map(|(k, _)| k)
                    }
                    FalseAlarmEdge::Lost => Some(((u_cell * n_window as f64) as usize).min(n_window - 1)),
                };
            }
        }
        for (k, place) in place_cells.iter().enumerate() {
            let u_detect: f64 = rng.random();
            let false_here = match s.false_alarm {
                FalseAlarmModel::PerUav => false_place == Some(k),
                FalseAlarmModel::PerCell => rng.random::<f64>() < s.p_false,
            };
            let Some((c, p_d)) = *place else { continue };
            if !active {
                continue;
            }
            let present = target_cells.contains(&c);
            let alarm = (present && u_detect < p_d) || false_here;
            out.push(Observation { uav, cell: c, p_d, p_false: b, alarm });
        }
    }
    out
}

/// Each UAV's window and sensing, and whether it flies this step.
pub struct Sensors<'a> {
    pub windows: &'a [DetectionWindow],
    pub sensing: &'a [SensingParams],
    pub active: &'a [bool],
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::{stream, Stream};
    use crate::scenario::Scenario;

    fn count_false(s: &SensingParams, uav_cells: &[usize], steps: usize) -> (usize, usize) {
        let sc = Scenario::paper();
        let grid = Grid::new(&sc.area);
        let windows = vec![DetectionWindow::new(s, grid.l_u); uav_cells.len()];
        let sensing = vec![s.clone(); uav_cells.len()];
        let sensors = Sensors { windows: &windows, sensing: &sensing, active: &[] };
        let mut rng = stream(11, Stream::Sensing);
        let mut alarms = 0;
        let mut max_per_uav_step = 0;
        for _ in 0..steps {
            let obs = sense(&grid, &sensors, uav_cells, &[], &mut rng);
            for u in 0..uav_cells.len() {
                let n = obs.iter().filter(|o| o.uav == u && o.alarm).count();
                alarms += n;
                max_per_uav_step = max_per_uav_step.max(n);
            }
        }
        (alarms, max_per_uav_step)
    }

    #[test]
    fn per_uav_raises_at_most_one_false_alarm_with_rate_p_f() {
        let s = SensingParams { p_false: 0.2, ..SensingParams::default() };
        // One UAV in the middle, one in a corner (a window cut to 9 cells).
        let (n, most) = count_false(&s, &[20 * 40 + 20, 0], 20_000);
        assert_eq!(most, 1);
        let rate = n as f64 / 40_000.0;
        // Binomial(40000, 0.2): sd of the rate is 0.002.
        assert!((rate - 0.2).abs() < 0.01, "{rate}");
        // With the "lost" edge the corner UAV raises 9/25 of p^F.
        let s = SensingParams { false_alarm_edge: FalseAlarmEdge::Lost, ..s };
        let (n, _) = count_false(&s, &[0], 20_000);
        let rate = n as f64 / 20_000.0;
        assert!((rate - 0.2 * 9.0 / 25.0).abs() < 0.01, "{rate}");
    }

    #[test]
    fn per_cell_raises_p_f_per_cell() {
        let s = SensingParams { p_false: 0.01, false_alarm: FalseAlarmModel::PerCell, ..SensingParams::default() };
        let (n, _) = count_false(&s, &[20 * 40 + 20], 20_000);
        let rate = n as f64 / 20_000.0;
        assert!((rate - 0.25).abs() < 0.02, "{rate}");
    }

    #[test]
    fn draws_per_step_do_not_depend_on_position() {
        let s = SensingParams::default();
        let sc = Scenario::paper();
        let grid = Grid::new(&sc.area);
        let windows = vec![DetectionWindow::new(&s, grid.l_u); 2];
        let sensing = vec![s.clone(); 2];
        let sensors = Sensors { windows: &windows, sensing: &sensing, active: &[] };
        let mut a = stream(3, Stream::Sensing);
        let mut b = stream(3, Stream::Sensing);
        sense(&grid, &sensors, &[0, 41], &[], &mut a);
        let idle = Sensors { active: &[true, false], ..sensors };
        let obs = sense(&grid, &idle, &[820, 1599], &[], &mut b);
        assert!(obs.iter().all(|o| o.uav == 0) && !obs.is_empty());
        assert_eq!(a.random::<u64>(), b.random::<u64>());
    }
}
