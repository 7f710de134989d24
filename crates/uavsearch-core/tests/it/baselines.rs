//! The optimizer interface from the outside: a new optimizer plugs into the
//! planner unchanged; illegal motion genomes get the worst fitness; every
//! optimizer keeps to its budget and is deterministic for a seed.

use uavsearch_core::optim::{Genome, Optimizer, SearchSpace};
use uavsearch_core::planner::{optimizer, MpcPlanner, PlanRequest, Planner, METHODS};
use uavsearch_core::{Scenario, World};

/// A user's optimizer: one batch with an illegal plan (UAV 0 flies off the
/// grid westwards from column 8 within 9 steps) and a legal one.
struct TwoShots {
    asked: bool,
    told: Vec<f64>,
}

impl Optimizer for TwoShots {
    fn name(&self) -> &'static str {
        "two-shots"
    }
    fn ask(&mut self, space: &SearchSpace, _: &mut rand_pcg::Pcg64) -> Vec<Genome> {
        self.asked = true;
        let n = space.n_controls();
        vec![Genome::Motion(vec![4; n]), Genome::Motion(vec![8; n])]
    }
    fn tell(&mut self, _: &SearchSpace, _: Vec<Genome>, fitness: Vec<f64>, _: &mut rand_pcg::Pcg64) {
        self.told = fitness;
    }
    fn done(&self) -> bool {
        self.asked
    }
}

fn small() -> Scenario {
    let mut s = Scenario::paper();
    s.planner.horizon = Some(10);
    s.igafa.n_p = 10;
    s.igafa.n_it = 4;
    s
}

#[test]
fn a_new_optimizer_plugs_in_and_illegal_moves_score_worst() {
    let s = small();
    let w = World::new(s.clone(), 0).unwrap();
    let mut p = MpcPlanner::new("two-shots", s, Box::new(|_| Box::new(TwoShots { asked: false, told: Vec::new() })));
    let out = p.plan(&PlanRequest { world: &w, searching: &[0, 1, 2], step: 0, seed: 1, view: None });
    assert!(out.best.is_finite());
    assert!(out.plan.iter().all(|&u| u == 8), "the legal (staying) plan wins");
    assert_eq!(out.evaluations, 2);
    assert_eq!(out.objective_calls, 1);
}

#[test]
fn every_optimizer_keeps_its_budget_and_is_deterministic() {
    let s = small();
    let w = World::new(s.clone(), 0).unwrap();
    for &m in METHODS {
        if optimizer(m, &s).is_none() {
            continue;
        }
        let run = || {
            let mut p = MpcPlanner::new(m, s.clone(), Box::new(move |s: &Scenario| optimizer(m, s).unwrap()));
            p.plan(&PlanRequest { world: &w, searching: &[0, 1, 2], step: 0, seed: 9, view: None })
        };
        let (a, b) = (run(), run());
        assert_eq!(a.evaluations, uavsearch_core::optim::evaluation_budget(&s), "{m}");
        assert_eq!(a.plan, b.plan, "{m}");
        assert_eq!(a.convergence, b.convergence, "{m}");
        assert!(a.best.is_finite(), "{m}");
        assert!(a.convergence.windows(2).all(|x| x[1] <= x[0]), "{m}");
    }
}
