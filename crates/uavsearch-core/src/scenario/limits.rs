//! The ranges of every integer a user gives (scenario fields, mission options,
//! command-line options), and the memory budget of a world. Each range is
//! defined here once; the scenario validation, the mission, the bindings and the
//! command line all check against this table, so a value is refused with the
//! same message wherever it enters.

use crate::error::ScenarioError;

/// An inclusive range of one integer argument.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct IntRange {
    pub name: &'static str,
    pub lo: i128,
    pub hi: i128,
    /// What the number counts, for the message.
    pub what: &'static str,
}

/// The step limit of a mission (`steps`, `--steps`, `run_mission(steps=)`).
pub const STEPS: IntRange = IntRange { name: "steps", lo: 0, hi: 1_000_000, what: "mission steps" };
/// A run's seed.
pub const SEED: IntRange = IntRange { name: "seed", lo: 0, hi: u64::MAX as i128, what: "a 64-bit seed" };
/// Monte Carlo runs per setting (`reproduce --runs`): seeds 0..runs-1.
pub const RUNS: IntRange = IntRange { name: "runs", lo: 1, hi: 10_000, what: "runs per setting" };
/// Parallel worker processes (`--workers`).
pub const WORKERS: IntRange = IntRange { name: "workers", lo: 1, hi: 1024, what: "worker processes" };
/// Timing samples of `uavsearch bench`.
pub const REPEATS: IntRange = IntRange { name: "repeats", lo: 1, hi: 100_000, what: "timing samples" };
pub const NUMPY_REPEATS: IntRange = IntRange { name: "numpy_repeats", lo: 1, hi: 10_000, what: "timing samples" };
pub const PLAN_REPEATS: IntRange = IntRange { name: "plan_repeats", lo: 1, hi: 1_000, what: "timing samples" };
/// Redraws of a blocked target move (`motion.max_resample`).
pub const MAX_RESAMPLE: IntRange = IntRange { name: "motion.max_resample", lo: 0, hi: 100_000, what: "redraws" };
/// Population, iterations and list length of every optimizer.
pub const N_P: IntRange = IntRange { name: "igafa.n_p", lo: 2, hi: 100_000, what: "candidates" };
pub const N_IT: IntRange = IntRange { name: "igafa.n_it", lo: 1, hi: 100_000, what: "iterations" };
pub const N_L: IntRange = IntRange { name: "igafa.n_l", lo: 1, hi: 100_000, what: "genes" };

/// Steps a message takes (`comms.delay`).
pub const DELAY: IntRange = IntRange { name: "comms.delay", lo: 0, hi: 1_000, what: "steps" };
/// Hops a message is relayed over (`comms.hops`).
pub const HOPS: IntRange = IntRange { name: "comms.hops", lo: 1, hi: 1_000, what: "hops" };

/// Envs stepped together (`VectorSearchEnv(num_envs)`); the memory budget bounds them further.
pub const NUM_ENVS: IntRange = IntRange { name: "num_envs", lo: 1, hi: 1_000_000, what: "envs" };

/// Every range, for the bindings (`uavsearch._core.int_ranges()`).
pub const ALL: [IntRange; 14] = [STEPS, SEED, RUNS, WORKERS, REPEATS, NUMPY_REPEATS, PLAN_REPEATS, MAX_RESAMPLE, N_P, N_IT, N_L, NUM_ENVS, DELAY, HOPS];

/// The range of a name in [`ALL`].
pub fn by_name(name: &str) -> Option<IntRange> {
    ALL.iter().copied().find(|r| r.name == name)
}

impl IntRange {
    pub fn allowed(&self) -> String {
        format!("an integer in [{}, {}] ({})", self.lo, self.hi, self.what)
    }

    /// Check a value, naming `field` (the range's name unless given).
    pub fn check_as(&self, field: &str, v: i128) -> Result<i128, ScenarioError> {
        if v < self.lo || v > self.hi {
            Err(ScenarioError::range(field, v, self.allowed()))
        } else {
            Ok(v)
        }
    }

    pub fn check(&self, v: i128) -> Result<i128, ScenarioError> {
        self.check_as(self.name, v)
    }
}

/// Largest force amplitude A_a, A_b (Eq 1-2). tanh in Eq 5 saturates fully
/// from |F| = 19.1, so larger amplitudes only widen the saturated zone; the
/// bound keeps every sum of forces finite and squarable (docs/assumptions.md).
pub const MAX_FORCE_AMPLITUDE: f64 = 1e6;

/// Bounds of IGAFA's A_IT and B_IT (Eq 27): c_t = A_IT exp(B_IT (t / N_IT - 1))
/// then stays finite and never 0 * inf.
pub const MAX_A_IT: f64 = 1e6;
pub const MAX_B_IT: f64 = 700.0;

/// Vertices of one polygon (`area.boundary`, `no_fly[k].polygon`).
pub const MAX_POLYGON_VERTICES: usize = 10_000;
/// No-fly zones of a scenario.
pub const MAX_NO_FLY: usize = 1_000;
/// Mission cells of an area with a boundary or no-fly zones (its mask is
/// rasterised on the mission grid).
pub const MAX_MASKED_CELLS: f64 = 1e8;

/// Hard cap on the probability grid's cells, whatever the memory budget: it
/// keeps every cell count and index product far inside 64 bits.
pub const MAX_FINE_CELLS: f64 = 1e10;

/// The default memory budget of one world, bytes (2 GiB), overridden by the
/// environment variable `UAVSEARCH_MEMORY_BUDGET` (bytes, or with a K, M, G or
/// T suffix, powers of 1024).
pub const DEFAULT_MEMORY_BUDGET: u64 = 2 << 30;
pub const MEMORY_BUDGET_VAR: &str = "UAVSEARCH_MEMORY_BUDGET";

/// Parse a budget such as `512M`, `8G` or `1000000`.
pub fn parse_bytes(text: &str) -> Option<u64> {
    let t = text.trim();
    let (num, mult) = match t.chars().last()?.to_ascii_uppercase() {
        'K' => (&t[..t.len() - 1], 1u64 << 10),
        'M' => (&t[..t.len() - 1], 1 << 20),
        'G' => (&t[..t.len() - 1], 1 << 30),
        'T' => (&t[..t.len() - 1], 1 << 40),
        _ => (t, 1),
    };
    let v: f64 = num.trim().parse().ok()?;
    if v.is_finite() && v > 0.0 && v * (mult as f64) < 1.8e19 {
        Some((v * mult as f64) as u64)
    } else {
        None
    }
}

/// The memory budget in force: the environment variable if set, else the default.
pub fn memory_budget() -> Result<u64, ScenarioError> {
    match std::env::var(MEMORY_BUDGET_VAR) {
        Ok(v) => parse_bytes(&v).ok_or_else(|| {
            ScenarioError::range(MEMORY_BUDGET_VAR, format!("{v:?}"), "a size in bytes, e.g. 4G, 512M or 1000000000")
        }),
        Err(_) => Ok(DEFAULT_MEMORY_BUDGET),
    }
}

/// A size for a message: 3.1 GB.
pub fn show_bytes(b: f64) -> String {
    if b >= 1e9 {
        format!("{:.1} GB", b / 1e9)
    } else {
        format!("{:.0} MB", (b / 1e6).max(1.0))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn budgets_parse() {
        assert_eq!(parse_bytes("4G"), Some(4 << 30));
        assert_eq!(parse_bytes("512m"), Some(512 << 20));
        assert_eq!(parse_bytes("1000"), Some(1000));
        assert_eq!(parse_bytes("x"), None);
        assert_eq!(parse_bytes("-1G"), None);
    }

    #[test]
    fn ranges_refuse_their_ends() {
        assert!(STEPS.check(1_000_001).is_err() && STEPS.check(-1).is_err() && STEPS.check(0).is_ok());
        assert!(SEED.check(u64::MAX as i128).is_ok() && SEED.check(u64::MAX as i128 + 1).is_err());
        assert_eq!(by_name("runs"), Some(RUNS));
    }
}
