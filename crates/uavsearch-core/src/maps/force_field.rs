//! Precomputed evasive forces (Eq 1-3) of a UAV sitting at a mission-cell
//! centre, for each of the nine controls' headings, on every fine-cell offset.
//!
//! The force of one UAV depends only on the target's position relative to the
//! UAV and on the UAV's heading. UAVs sit at mission-cell centres and fly one
//! of nine headings, and fine-cell centres sit on a lattice relative to them,
//! so one table per heading holds the exact force (the same `evasive_force`
//! evaluated once per offset) and Eq 10 needs only additions per UAV and cell.

use crate::grid::{heading_of, Grid, N_CONTROLS};
use crate::model::evasion::evasive_force;
use crate::scenario::MotionParams;
use std::sync::{Arc, Mutex, OnceLock};

/// The force tables of one grid and one set of motion parameters.
#[derive(Debug)]
pub struct ForceField {
    /// Table side in fine cells: 2 M - gamma_T along each axis.
    rows: usize,
    cols: usize,
    /// Fine-cell offsets of index 0: M - gamma_T.
    off_r: usize,
    off_c: usize,
    gamma_t: usize,
    /// Row-major tables of F_x and F_y per control.
    tx: Vec<Vec<f64>>,
    ty: Vec<Vec<f64>>,
}

impl ForceField {
    pub fn new(grid: &Grid, m: &MotionParams) -> Self {
        let gt = grid.gamma_t;
        let (rows, cols) = (2 * grid.my - gt, 2 * grid.mx - gt);
        let (off_r, off_c) = (grid.my - gt, grid.mx - gt);
        let half_u = 0.5 * grid.l_u;
        let (mut tx, mut ty) = (Vec::new(), Vec::new());
        for u in 0..N_CONTROLS {
            let h = heading_of(u);
            let (mut fx, mut fy) = (Vec::with_capacity(rows * cols), Vec::with_capacity(rows * cols));
            for i in 0..rows {
                // Fine row i - off_r relative to the UAV's first fine row.
                let y = (i as f64 - off_r as f64 + 0.5) * grid.l_t - half_u;
                for j in 0..cols {
                    let x = (j as f64 - off_c as f64 + 0.5) * grid.l_t - half_u;
                    let f = evasive_force([x, y], &[[0.0, 0.0]], &[h], m);
                    fx.push(f[0]);
                    fy.push(f[1]);
                }
            }
            tx.push(fx);
            ty.push(fy);
        }
        ForceField { rows, cols, off_r, off_c, gamma_t: gt, tx, ty }
    }

    /// The shared tables of a grid and motion parameters (built once per process).
    pub fn shared(grid: &Grid, m: &MotionParams) -> Arc<ForceField> {
        type Cache = Mutex<Vec<(Grid, MotionParams, Arc<ForceField>)>>;
        static CACHE: OnceLock<Cache> = OnceLock::new();
        let cache = CACHE.get_or_init(|| Mutex::new(Vec::new()));
        let mut c = cache.lock().unwrap_or_else(|e| e.into_inner());
        if let Some((_, _, f)) = c.iter().find(|(g, mm, _)| g == grid && mm == m) {
            return f.clone();
        }
        let f = Arc::new(ForceField::new(grid, m));
        // At most 8 tables, and at most 512 MB of them beside the newest: the
        // memory guard of a world counts one set of tables.
        let bytes = |f: &ForceField| (f.tx.len() * 2 * f.rows * f.cols * 8) as f64;
        while !c.is_empty() && (c.len() >= 8 || c.iter().map(|e| bytes(&e.2)).sum::<f64>() > 512e6) {
            c.remove(0);
        }
        c.push((grid.clone(), m.clone(), f.clone()));
        f
    }

    /// Add the force of a UAV in mission cell (`ur`, `uc`) that last applied
    /// `control`, on every cell of fine row `fr`, into `fx` and `fy` (one per fine column).
    #[inline(always)]
    pub fn add_row(&self, control: usize, ur: usize, uc: usize, fr: usize, fx: &mut [f64], fy: &mut [f64]) {
        let (tx, ty) = self.row(control, ur, uc, fr, fx.len());
        for (o, f) in fx.iter_mut().zip(tx) {
            *o += f;
        }
        for (o, f) in fy.iter_mut().zip(ty) {
            *o += f;
        }
    }

    /// [`Self::add_row`] into rows of zeros, without reading them: each value
    /// is `0.0 + F` (so a force of -0.0 gives 0.0, as the addition does).
    #[inline(always)]
    pub fn set_row(&self, control: usize, ur: usize, uc: usize, fr: usize, fx: &mut [f64], fy: &mut [f64]) {
        let (tx, ty) = self.row(control, ur, uc, fr, fx.len());
        for (o, f) in fx.iter_mut().zip(tx) {
            *o = 0.0 + f;
        }
        for (o, f) in fy.iter_mut().zip(ty) {
            *o = 0.0 + f;
        }
    }

    /// Ask the CPU to bring [`Self::add_row`]'s F_x and F_y of fine row `fr`
    /// (`n` columns from the map's first) into cache, for each UAV at `poses`
    /// (mission row, mission column, last control), ahead of their use: a
    /// hint that reads nothing and changes no value; nothing past the map's
    /// last row. The rows of one UAV's window lie a table row apart, and with
    /// random moves each UAV reads another control's table most steps: before
    /// this hint their loads took about 30% of Eq 10's samples (issue 23).
    #[inline(always)]
    pub fn prefetch_row(&self, poses: &[(usize, usize, usize)], fr: usize, n: usize) {
        #[cfg(target_arch = "x86_64")]
        if n > 0 && fr < self.off_r + self.gamma_t {
            use std::arch::x86_64::{_mm_prefetch, _MM_HINT_T0};
            for &(ur, uc, control) in poses {
                let (tx, ty) = self.row(control, ur, uc, fr, n);
                for t in [tx, ty] {
                    for k in (0..n).step_by(8) {
                        // SAFETY: a prefetch reads nothing and cannot fault; the address is inside `t`.
                        unsafe { _mm_prefetch::<_MM_HINT_T0>(t.as_ptr().add(k) as *const i8) };
                    }
                    // The row's last line, where it does not start on one.
                    // SAFETY: as above.
                    unsafe { _mm_prefetch::<_MM_HINT_T0>(t.as_ptr().add(n - 1) as *const i8) };
                }
            }
        }
        #[cfg(not(target_arch = "x86_64"))]
        let _ = (poses, fr, n);
    }

    /// The tables' F_x and F_y of fine row `fr`, `n` columns from the map's
    /// first, for a UAV in mission cell (`ur`, `uc`) that last applied `control`.
    #[inline(always)]
    fn row(&self, control: usize, ur: usize, uc: usize, fr: usize, n: usize) -> (&[f64], &[f64]) {
        let i = fr + self.off_r - ur * self.gamma_t;
        let start = i * self.cols + self.off_c - uc * self.gamma_t;
        (&self.tx[control][start..start + n], &self.ty[control][start..start + n])
    }

    /// [`Self::add_row`] as it was at 8f46c54 (the oracle of `prediction_reference`).
    #[cfg(test)]
    pub(crate) fn add_row_reference(&self, control: usize, ur: usize, uc: usize, fr: usize, fx: &mut [f64], fy: &mut [f64]) {
        let i = fr + self.off_r - ur * self.gamma_t;
        let start = i * self.cols + self.off_c - uc * self.gamma_t;
        let n = fx.len();
        for (o, f) in fx.iter_mut().zip(&self.tx[control][start..start + n]) {
            *o += f;
        }
        for (o, f) in fy.iter_mut().zip(&self.ty[control][start..start + n]) {
            *o += f;
        }
    }

    pub fn table_shape(&self) -> (usize, usize) {
        (self.rows, self.cols)
    }
}
