//! The same scenario and seed give identical worlds, whatever the thread count.

use uavsearch_core::{Scenario, World};

fn trajectory(seed: u64) -> (Vec<[f64; 2]>, Vec<f64>, Vec<i8>) {
    let mut w = World::new(Scenario::paper(), seed).unwrap();
    for k in 0..20 {
        let u = [(k % 8) as i64, 6, 0];
        let c: Vec<i64> = if w.check_controls(&u).is_ok() { u.to_vec() } else { vec![8, 8, 8] };
        w.step(&c).unwrap();
    }
    (w.targets.clone(), w.maps.prob.clone(), w.alarm_windows())
}

#[test]
fn identical_across_runs_and_thread_counts() {
    let seeds: Vec<u64> = (0..4).collect();
    let run = |threads: usize| -> Vec<_> {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| {
            use rayon::prelude::*;
            seeds.par_iter().map(|&s| trajectory(s)).collect()
        })
    };
    let one = run(1);
    assert_eq!(one, run(1));
    assert_eq!(one, run(2));
    assert_ne!(one[0].0, one[1].0);
}
