//! IGAFA: the priority-encoded improved genetic algorithm with the
//! fine-adjustment mechanism, exactly as Table 1 of the paper.

use super::gene_location::{distribution_factor, inverse_cdf};
use super::igafa_ops as ops;
use super::{Genome, Optimizer, SearchSpace};
use crate::scenario::IgafaParams;
use rand::RngExt;
use rand_pcg::Pcg64;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Phase {
    Initial,
    Iterate,
    Done,
}

/// Table 1. Positions of genes come from Eq 26-29, mutations from Eq 32 with
/// the weight matrix W of Eq 30-31, and the population from binary tournaments.
#[derive(Clone, Debug)]
pub struct Igafa {
    /// N_P, N_IT, the probabilities and factors of Table 1; with
    /// `use_weights = false`, mutation draws uniformly over the reachable
    /// cells instead of by Eq 32 (the first test of Section 6.2).
    pub params: IgafaParams,
    phase: Phase,
    /// The iteration t of Table 1 (1-based while iterating).
    t: usize,
    pop: Vec<(Vec<u32>, f64)>,
    /// W, candidate-major: `w[m * n_l + n]`; candidates are `space.reachable`.
    w: Vec<f64>,
    /// exp(-w) of each entry (Eq 32's unnormalised softmax), kept with W.
    ew: Vec<f64>,
    /// Position-major running sums of `ew` over the candidates, `cum[n * len + m]`,
    /// for Eq 32's draw at position n ([`ops::sample_cumulative`]), formed
    /// when first needed after W changed at n (`cum_ok[n]`).
    cum: Vec<f64>,
    cum_ok: Vec<bool>,
    /// Candidate index of each mission cell, or -1 if not a candidate.
    cand: Vec<i32>,
    /// c_t of Eq 27 at the current iteration.
    c_t: f64,
    /// Priority genomes for the initial population ([`Optimizer::seed`]).
    seeds: Vec<Vec<u32>>,
}

impl Igafa {
    pub fn new(params: IgafaParams) -> Self {
        Igafa {
            params,
            phase: Phase::Initial,
            t: 0,
            pop: Vec::new(),
            w: Vec::new(),
            ew: Vec::new(),
            cum: Vec::new(),
            cum_ok: Vec::new(),
            cand: Vec::new(),
            c_t: 0.0,
            seeds: Vec::new(),
        }
    }

    fn n_it(&self) -> usize {
        self.params.n_it as usize
    }

    /// Eq 29 at the current iteration: a 0-based gene position.
    fn locate(&self, n_l: usize, rng: &mut Pcg64) -> usize {
        let xi: f64 = rng.random();
        // Eq 28 with c_t of Eq 27 (computed once per iteration).
        let y = inverse_cdf(xi, self.c_t);
        ((n_l as f64 * y).floor().max(0.0) as usize).min(n_l - 1)
    }

    /// Two different positions by Eq 29 (redrawn while equal).
    fn locate_two(&self, n_l: usize, rng: &mut Pcg64) -> (usize, usize) {
        let a = self.locate(n_l, rng);
        for _ in 0..32 {
            let b = self.locate(n_l, rng);
            if b != a {
                return (a, b);
            }
        }
        (a, (a + 1 + rng.random_range(0..n_l - 1)) % n_l)
    }

    fn parent<'a>(&'a self, rng: &mut Pcg64) -> &'a [u32] {
        &self.pop[rng.random_range(0..self.pop.len())].0
    }

    /// Eq 32: the new gene for position n, drawn from softmax(-w_n).
    fn mutate_gene(&mut self, space: &SearchSpace, n: usize, rng: &mut Pcg64) -> u32 {
        let cands = &space.reachable;
        let u: f64 = rng.random();
        if !self.params.use_weights || self.w.is_empty() {
            return cands[((u * cands.len() as f64) as usize).min(cands.len() - 1)];
        }
        let (n_l, len) = (space.n_l, cands.len());
        let cum = &mut self.cum[n * len..(n + 1) * len];
        if !self.cum_ok[n] {
            ops::running_sums((0..len).map(|m| self.ew[m * n_l + n]), cum);
            self.cum_ok[n] = true;
        }
        cands[ops::sample_cumulative(cum, u)]
    }

    /// Table 1, lines 5-7: the children of one iteration.
    fn children(&mut self, space: &SearchSpace, rng: &mut Pcg64) -> Vec<Vec<u32>> {
        let (np, n_l) = (self.params.n_p as f64, space.n_l);
        let n_sexual = 2 * (np * self.params.p_c1 / 2.0).ceil() as usize;
        let n_asexual = (np * self.params.p_c2).ceil() as usize;
        let n_mutation = (np * self.params.p_m).ceil() as usize;
        let mut out = Vec::with_capacity(n_sexual + n_asexual + n_mutation);
        while out.len() < n_sexual {
            // Eq 33: a start by Eq 29 and a random length.
            let (a, b) = (self.parent(rng).to_vec(), self.parent(rng).to_vec());
            let r = self.locate(n_l, rng);
            let l = rng.random_range(1..=n_l - r);
            let (c1, c2) = ops::sexual_crossover(&a, &b, r, l);
            out.push(c1);
            out.push(c2);
        }
        for _ in 0..n_asexual {
            let p = self.parent(rng).to_vec();
            if n_l < 2 {
                out.push(p);
                continue;
            }
            // Eq 34-37, one of the four operators with equal probability.
            let child = match rng.random_range(0..4) {
                0 => {
                    let (ra, rb) = self.locate_two(n_l, rng);
                    ops::swap(&p, ra, rb)
                }
                1 => {
                    let (ra, rb) = self.locate_two(n_l, rng);
                    ops::insert(&p, ra, rb)
                }
                2 => ops::delete(&p, self.locate(n_l, rng)),
                _ => {
                    let (ra, rb) = self.locate_two(n_l, rng);
                    ops::shift(&p, ra, rb, space.nx)
                }
            };
            out.push(child);
        }
        for _ in 0..n_mutation {
            let mut p = self.parent(rng).to_vec();
            let n = self.locate(n_l, rng);
            p[n] = self.mutate_gene(space, n, rng);
            out.push(p);
        }
        out
    }

    /// Eq 30-31 over the whole current population G.
    fn update_weights(&mut self, space: &SearchSpace, g: &[(Vec<u32>, f64)]) {
        let n_l = space.n_l;
        if self.w.is_empty() {
            self.w = vec![0.0; space.reachable.len() * n_l];
            self.ew = vec![1.0; space.reachable.len() * n_l];
            self.cum = vec![0.0; space.reachable.len() * n_l];
            self.cum_ok = vec![false; n_l];
            self.cand = vec![-1; space.nx * space.ny];
            for (m, &c) in space.reachable.iter().enumerate() {
                self.cand[c as usize] = m as i32;
            }
        }
        let max = g.iter().map(|x| x.1).fold(f64::NEG_INFINITY, f64::max);
        let min = g.iter().map(|x| x.1).fold(f64::INFINITY, f64::min);
        if !(max > min) {
            return;
        }
        let k = self.params.eta_w / g.len() as f64;
        let mut changed = Vec::new();
        for (genes, j) in g {
            let dw = ((max - j) / (max - min)).tanh(); // Eq 31
            for (n, &gene) in genes.iter().enumerate() {
                let m = self.cand[gene as usize];
                if m >= 0 && dw != 0.0 {
                    let i = m as usize * n_l + n;
                    self.w[i] += k * dw; // Eq 30
                    changed.push(i);
                }
            }
        }
        for i in changed {
            self.ew[i] = (-self.w[i]).exp();
            self.cum_ok[i % n_l] = false;
        }
    }

    /// Table 1, line 21: N_P binary tournaments over G.
    fn select(&self, g: &[(Vec<u32>, f64)], rng: &mut Pcg64) -> Vec<(Vec<u32>, f64)> {
        (0..self.params.n_p as usize)
            .map(|_| {
                let (i, j) = (rng.random_range(0..g.len()), rng.random_range(0..g.len()));
                if g[j].1 < g[i].1 { g[j].clone() } else { g[i].clone() }
            })
            .collect()
    }
}

fn priority(g: Genome) -> Vec<u32> {
    match g {
        Genome::Priority(v) => v,
        other => panic!("IGAFA is told about a {other:?}, not a priority genome"),
    }
}

impl Optimizer for Igafa {
    fn name(&self) -> &'static str {
        "igafa"
    }

    fn ask(&mut self, space: &SearchSpace, rng: &mut Pcg64) -> Vec<Genome> {
        match self.phase {
            // Table 1, line 3 (the seeds first, each cut or padded with random genes to N_L).
            Phase::Initial => {
                let n_p = self.params.n_p as usize;
                let seeds = std::mem::take(&mut self.seeds);
                let mut out: Vec<Genome> = Vec::with_capacity(n_p);
                for mut g in seeds.into_iter().take(n_p) {
                    if g.len() < space.n_l {
                        let pad = space.random_priority(rng);
                        g.extend_from_slice(&pad[..space.n_l - g.len()]);
                    }
                    g.truncate(space.n_l);
                    out.push(Genome::Priority(g));
                }
                while out.len() < n_p {
                    out.push(Genome::Priority(space.random_priority(rng)));
                }
                out
            }
            Phase::Iterate => {
                self.c_t = distribution_factor(self.t as f64, self.n_it() as f64, self.params.a_it, self.params.b_it);
                self.children(space, rng).into_iter().map(Genome::Priority).collect()
            }
            Phase::Done => Vec::new(),
        }
    }

    fn tell(&mut self, space: &SearchSpace, genomes: Vec<Genome>, fitness: Vec<f64>, rng: &mut Pcg64) {
        let batch: Vec<(Vec<u32>, f64)> = genomes.into_iter().map(priority).zip(fitness).collect();
        match self.phase {
            Phase::Initial => {
                self.pop = batch;
                self.phase = Phase::Iterate;
                self.t = 1;
            }
            Phase::Iterate => {
                // Line 8: G = P + F; line 19: W; lines 20-21: the next P.
                let mut g = std::mem::take(&mut self.pop);
                g.extend(batch);
                self.update_weights(space, &g);
                self.pop = self.select(&g, rng);
                self.t += 1;
                if self.t > self.n_it() {
                    self.phase = Phase::Done;
                }
            }
            Phase::Done => {}
        }
    }

    fn done(&self) -> bool {
        self.phase == Phase::Done
    }

    fn seed(&mut self, genomes: Vec<Genome>) {
        self.seeds = genomes.into_iter().filter_map(|g| if let Genome::Priority(v) = g { Some(v) } else { None }).collect();
    }
}
