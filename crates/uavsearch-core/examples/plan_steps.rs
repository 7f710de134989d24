//! REPS CSMTPE planning steps (shared mode) from the start of the paper's
//! case with N_U UAVs (3: the paper's; 6: the 6v2 preset's) and horizon N_K,
//! seeds 1..=REPS; prints the candidates scored, the objective calls and a
//! digest of every best plan and fitness (bits), so that two builds can be
//! compared for both time (`perf stat -e task-clock`) and results.
//!
//! `cargo run --release -p uavsearch-core --example plan_steps -- N_U N_K REPS`

use uavsearch_core::planner::{build, PlanRequest};
use uavsearch_core::{Scenario, World};

fn main() {
    let args: Vec<usize> = std::env::args().skip(1).map(|a| a.parse().expect("N_U N_K REPS")).collect();
    let (n_u, nk, reps) = (args[0], args[1], args[2]);
    let mut s = Scenario::paper();
    if n_u == 6 {
        for p in [[3150.0, 650.0], [3550.0, 2050.0], [2750.0, 3650.0]] {
            s.uavs.push(p.into());
        }
    }
    s.planner.horizon = Some(nk as i64);
    let w = World::new(s.clone(), 0).unwrap();
    let searching: Vec<usize> = (0..w.n_uavs()).collect();
    let (mut evals, mut calls, mut digest) = (0usize, 0usize, 0xcbf2_9ce4_8422_2325u64);
    let mut mix = |v: u64| digest = (digest ^ v).wrapping_mul(0x100_0000_01b3);
    for seed in 1..=reps as u64 {
        let mut p = build("csmtpe", &s).unwrap();
        let o = p.plan(&PlanRequest { world: &w, searching: &searching, step: 0, seed, view: None });
        evals += o.evaluations;
        calls += o.objective_calls;
        for c in o.plan.iter() {
            mix(*c as u64);
        }
        mix(o.best.to_bits());
        for f in o.convergence.iter() {
            mix(f.to_bits());
        }
    }
    println!("evaluations {evals} objective_calls {calls} digest {digest:016x}");
}
