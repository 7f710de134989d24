//! Observations laid out for convolutional policies: float32, channels first,
//! `[channel][row][col]`, row 0 at y = 0 (the grid's convention, see
//! [`crate::grid`]), one pixel per mission cell.
//!
//! Per agent (the PettingZoo env), `C = 5` channels, plus a sixth with a local window:
//! 0. P(T_rc), the existence probability of the cell (Eq 7);
//! 1. chi, the certainty map (Eq 14-15);
//! 2. psi, the detection response map (Eq 16-18);
//! 3. this UAV: 1 at its cell;
//! 4. the other UAVs: 1 at each of their cells;
//! 5. (window only) 1 where the window lies inside the area, 0 outside it
//!    or on a masked cell (where every other channel is 0).
//!
//! Centralised (the Gymnasium env), `C = 3 + N_U`: the three maps, then one
//! channel per UAV with 1 at its cell.
//!
//! The functions take a [`Mission`], so that a planner handed a mission's
//! view (a policy as a planner, `uavsearch.env.PolicyPlanner`) sees exactly
//! what the env shows; [`SearchEnv`]'s methods call them.
//!
//! With `[comms]` (each UAV keeps its own maps, maps/beliefs.rs) an agent's
//! channels 0-2 are its own maps and channel 4 holds the others where it last
//! heard of them, so the PettingZoo env is partially observed; the
//! centralised observation keeps the shared maps and the true cells.
//! [`Maps::Shared`] (the envs' `maps = "shared"`) gives every agent the
//! shared maps and the true cells even with `[comms]`: the observation
//! without `[comms]`, the missions unchanged.

use super::SearchEnv;
use crate::mission::Mission;

/// Which observation to build.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Layout {
    /// One observation per UAV, `(N_U, C, H, W)`.
    Agents,
    /// One observation of the whole team, `(3 + N_U, N_y, N_x)`.
    Central,
}

/// Whose maps an agent observes with `[comms]` (without it, the only maps are the shared ones).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Maps {
    /// Its own maps, and the others where it last heard of them.
    #[default]
    Own,
    /// The shared maps (every reading, at once), and the others' true cells.
    Shared,
}

/// The names of the channels, in order.
pub fn channel_names(layout: Layout, n_uavs: usize, window: Option<usize>) -> Vec<String> {
    let mut names: Vec<String> = ["existence", "certainty", "response"].iter().map(|s| s.to_string()).collect();
    match layout {
        Layout::Agents => {
            names.push("self".into());
            names.push("others".into());
            if window.is_some() {
                names.push("inside".into());
            }
        }
        Layout::Central => names.extend((0..n_uavs).map(|i| format!("uav_{i}"))),
    }
    names
}

/// The shape of one observation of `mission`, (C, H, W).
pub fn obs_shape(mission: &Mission, layout: Layout, window: Option<usize>) -> (usize, usize, usize) {
    let w = &mission.world;
    let g = &w.grid;
    let c = channel_names(layout, w.n_uavs(), window).len();
    match (layout, window) {
        (Layout::Agents, Some(r)) => (c, 2 * r + 1, 2 * r + 1),
        _ => (c, g.ny, g.nx),
    }
}

/// The number of f32 values [`observe`] writes.
pub fn obs_len(mission: &Mission, layout: Layout, window: Option<usize>) -> usize {
    let (c, h, w) = obs_shape(mission, layout, window);
    let per = c * h * w;
    if layout == Layout::Agents {
        per * mission.world.n_uavs()
    } else {
        per
    }
}

/// Write the observation of `mission` into `out` (length [`obs_len`]), which
/// must hold zeros (a fresh `vec![0.0; n]`): only the non-zero values are
/// written. Each agent observes its own maps with `[comms]` ([`observe_maps`]).
pub fn observe(mission: &Mission, layout: Layout, window: Option<usize>, out: &mut [f32]) {
    observe_maps(mission, layout, window, Maps::Own, out)
}

/// [`observe`], with the agents' maps chosen by `maps` (layout `Agents` with `[comms]`; else no effect).
pub fn observe_maps(mission: &Mission, layout: Layout, window: Option<usize>, maps_of: Maps, out: &mut [f32]) {
    let w = &mission.world;
    let existence = w.maps.existence();
    let maps: [&[f64]; 3] = [&existence, &w.maps.certainty, &w.maps.response];
    let (c, h, wd) = obs_shape(mission, layout, window);
    let plane = h * wd;
    match layout {
        Layout::Central => {
            for (ch, m) in maps.iter().enumerate() {
                for (o, &v) in out[ch * plane..(ch + 1) * plane].iter_mut().zip(m.iter()) {
                    *o = v as f32;
                }
            }
            for (i, &cell) in w.uav_cells.iter().enumerate() {
                out[(3 + i) * plane + cell] = 1.0;
            }
        }
        Layout::Agents => {
            let per = c * plane;
            for (i, obs) in out.chunks_exact_mut(per).enumerate() {
                match w.beliefs.as_ref().filter(|_| maps_of == Maps::Own) {
                    // Each agent's own maps, and the others where it last heard of them.
                    Some(b) => {
                        let own = w.belief(i);
                        let existence = own.existence();
                        let maps: [&[f64]; 3] = [&existence, &own.certainty, &own.response];
                        let mut cells: Vec<usize> = b.known(i).iter().map(|k| k.pose.cell).collect();
                        cells[i] = w.uav_cells[i];
                        observe_agent(mission, window, i, &maps, &cells, obs);
                    }
                    None => observe_agent(mission, window, i, &maps, &w.uav_cells, obs),
                }
            }
        }
    }
}

/// Agent `i`'s observation (layout `Agents`) from `maps` (existence,
/// certainty, response by mission cell) and every UAV's cell as it knows them.
fn observe_agent(mission: &Mission, window: Option<usize>, i: usize, maps: &[&[f64]; 3], cells: &[usize], obs: &mut [f32]) {
    let g = &mission.world.grid;
    let (_, h, wd) = obs_shape(mission, Layout::Agents, window);
    let plane = h * wd;
    match window {
        None => {
            for (ch, m) in maps.iter().enumerate() {
                for (o, &v) in obs[ch * plane..(ch + 1) * plane].iter_mut().zip(m.iter()) {
                    *o = v as f32;
                }
            }
            for (j, &cell) in cells.iter().enumerate() {
                obs[(if i == j { 3 } else { 4 }) * plane + cell] = 1.0;
            }
        }
        Some(r) => {
            let side = 2 * r + 1;
            let (ur, uc) = g.row_col(cells[i]);
            for wr in 0..side {
                let row = ur as i64 + wr as i64 - r as i64;
                if row < 0 || row >= g.ny as i64 {
                    continue;
                }
                for wc in 0..side {
                    let col = uc as i64 + wc as i64 - r as i64;
                    if col < 0 || col >= g.nx as i64 {
                        continue;
                    }
                    let cell = g.index(row as usize, col as usize);
                    if !g.is_free(cell) {
                        continue; // masked: the maps are 0 there and no UAV stands there
                    }
                    let k = wr * side + wc;
                    for (ch, m) in maps.iter().enumerate() {
                        obs[ch * plane + k] = m[cell] as f32;
                    }
                    obs[5 * plane + k] = 1.0;
                    for (j, &other) in cells.iter().enumerate() {
                        if other == cell {
                            obs[(if i == j { 3 } else { 4 }) * plane + k] = 1.0;
                        }
                    }
                }
            }
        }
    }
}

impl SearchEnv {
    /// The shape of one observation, (C, H, W).
    pub fn obs_shape(&self, layout: Layout) -> (usize, usize, usize) {
        obs_shape(self.mission(), layout, self.options.window)
    }

    /// The number of f32 values `observe` writes.
    pub fn obs_len(&self, layout: Layout) -> usize {
        obs_len(self.mission(), layout, self.options.window)
    }

    /// Write the observation into `out` (length [`Self::obs_len`]), zeros on entry ([`observe`]).
    pub fn observe(&self, layout: Layout, out: &mut [f32]) {
        observe_maps(self.mission(), layout, self.options.window, self.options.maps, out)
    }
}
