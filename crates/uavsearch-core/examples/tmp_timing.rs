use std::time::Instant;
use uavsearch_core::env::{EnvOptions, Layout, SearchEnv};
use uavsearch_core::{Scenario, World};
fn main() {
    let s = Scenario::paper();
    let acts: Vec<[i64; 3]> = (0..400).map(|i| { let u = if (i / 5) % 2 == 0 { 0 } else { 4 }; [u, u, u] }).collect();
    for _ in 0..5 {
        let mut w = World::new(s.clone(), 0).unwrap();
        let t = Instant::now();
        for a in &acts { w.step(a).unwrap(); }
        let ws = t.elapsed().as_secs_f64() / acts.len() as f64;
        let mut e = SearchEnv::new(&s, EnvOptions { steps: Some(1000), ..Default::default() }, 0).unwrap();
        let mut obs = vec![0f32; e.obs_len(Layout::Agents)];
        let t = Instant::now();
        for a in &acts { e.step(a).unwrap(); }
        let es = t.elapsed().as_secs_f64() / acts.len() as f64;
        let t = Instant::now();
        for _ in 0..400 { e.observe(Layout::Agents, &mut obs); std::hint::black_box(&obs); }
        let os = t.elapsed().as_secs_f64() / 400.0;
        let t = Instant::now();
        for _ in 0..400 { std::hint::black_box(e.mission().world.maps.existence()); }
        let xs = t.elapsed().as_secs_f64() / 400.0;
        println!("world.step {:.1} us, env.step {:.1} us, observe {:.1} us, existence {:.1} us", ws * 1e6, es * 1e6, os * 1e6, xs * 1e6);
    }
}
