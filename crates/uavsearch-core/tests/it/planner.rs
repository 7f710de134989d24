//! IGAFA against its initial population and against random search on the
//! same budget; missions are deterministic whatever the thread count.

use uavsearch_core::mission::{run_mission, MissionOptions};
use uavsearch_core::optim::{Igafa, Optimizer, RandomSearch};
use uavsearch_core::planner::{build, MpcPlanner, PlanRequest, Planner};
use uavsearch_core::{Scenario, World};

fn plan_with(s: &Scenario, seed: u64, make: impl Fn(&Scenario) -> Box<dyn Optimizer> + Send + Sync + 'static) -> (f64, Vec<f64>, usize) {
    let w = World::new(s.clone(), 0).unwrap();
    let mut p = MpcPlanner::new("t", s.clone(), Box::new(make));
    let o = p.plan(&PlanRequest { world: &w, searching: &[0, 1, 2], step: 0, seed, view: None });
    (o.best, o.convergence, o.evaluations)
}

#[test]
fn igafa_improves_on_its_start_and_beats_random_search() {
    let mut s = Scenario::paper();
    s.planner.horizon = Some(10);
    let (mut igafa, mut random) = (0.0, 0.0);
    let seeds = 6;
    for seed in 0..seeds {
        let (best, curve, evals) = plan_with(&s, seed, |s| Box::new(Igafa::new(s.igafa.clone())));
        // The best is never worse than the best of the initial population, and never gets worse.
        assert!(best <= curve[0]);
        assert!(curve.windows(2).all(|w| w[1] <= w[0]));
        let n_p = s.igafa.n_p as usize;
        let (rbest, _, revals) = plan_with(&s, seed, move |_| Box::new(RandomSearch::new(n_p, evals)));
        assert_eq!(evals, revals);
        igafa += best;
        random += rbest;
    }
    assert!(igafa / (seeds as f64) < random / (seeds as f64), "IGAFA {igafa} vs random {random}");
}

#[test]
fn missions_are_deterministic_for_any_thread_count() {
    let run = |threads: i64| {
        let mut s = Scenario::paper();
        s.planner.horizon = Some(8);
        s.planner.threads = threads;
        let p = build("csmtpe", &s).unwrap();
        run_mission(&s, p, 3, &MissionOptions { steps: Some(12), record: true }).unwrap()
    };
    let (a, b, c) = (run(1), run(1), run(2));
    assert_eq!(a.trajectories, b.trajectories);
    assert_eq!(a.trajectories, c.trajectories);
    assert_eq!(a.records.last().unwrap().prob, c.records.last().unwrap().prob);
    assert_eq!(a.found_per_step, c.found_per_step);
}
