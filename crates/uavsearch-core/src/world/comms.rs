//! The links between UAVs in one step (`[comms]`; not in the paper, whose
//! convention (ii) of Section 2.3 is ideal communication). Which pairs may
//! talk is the topology's (range, full, ring); each message, one UAV to one
//! neighbour in one step, is then lost with probability p_loss, drawn from
//! the run's comms stream. A UAV's message reaches every UAV its links lead
//! to within `hops` relays (multi-hop over the connected component), `delay`
//! steps after it was sent. docs/assumptions.md, "Communication".
//!
//! The stream is consumed by a fixed amount per step: one uniform per ordered
//! pair (i, j), i != j, in row-major order, whether the pair may talk or not,
//! so the draws of a step do not depend on where the UAVs are.

use crate::scenario::{CommsParams, Topology};
use rand::RngExt;

/// The direct links of one step: `up[i * n + j]` says a message from UAV i
/// reaches UAV j directly (links are directed: a loss is per message).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Links {
    pub n: usize,
    pub up: Vec<bool>,
}

impl Links {
    /// Ideal links: every message reaches every UAV directly.
    pub fn ideal(n: usize) -> Self {
        Links { n, up: (0..n * n).map(|k| k / n != k % n).collect() }
    }

    /// Whether a message from `from` reaches `to` directly.
    pub fn direct(&self, from: usize, to: usize) -> bool {
        self.up[from * self.n + to]
    }

    /// The hops a message from `from` takes to each UAV (breadth first, at
    /// most `hops`, None: any number): `Some(0)` for itself, None where it does
    /// not arrive.
    pub fn hops_from(&self, from: usize, hops: Option<usize>) -> Vec<Option<usize>> {
        let mut out = vec![None; self.n];
        out[from] = Some(0);
        let mut frontier = vec![from];
        let limit = hops.unwrap_or(usize::MAX);
        let mut h = 0;
        while !frontier.is_empty() && h < limit {
            h += 1;
            let mut next = Vec::new();
            for &i in &frontier {
                for j in 0..self.n {
                    if out[j].is_none() && self.direct(i, j) {
                        out[j] = Some(h);
                        next.push(j);
                    }
                }
            }
            frontier = next;
        }
        out
    }

    /// `reach[i * n + j]`: a message from i arrives at j within the hop limit.
    pub fn reach(&self, hops: Option<usize>) -> Vec<bool> {
        (0..self.n).flat_map(|i| self.hops_from(i, hops).into_iter().map(|h| h.is_some())).collect()
    }
}

/// Whether UAVs i and j at `positions` (metres) may talk directly under `c`.
pub fn may_talk(c: &CommsParams, positions: &[[f64; 2]], i: usize, j: usize) -> bool {
    let n = positions.len();
    if i == j {
        return false;
    }
    match c.topology {
        Topology::Full => true,
        Topology::Ring => n > 1 && ((i + 1) % n == j || (j + 1) % n == i),
        Topology::Range => {
            let (a, b) = (positions[i], positions[j]);
            (a[0] - b[0]).hypot(a[1] - b[1]) <= c.range
        }
    }
}

/// The links of one step for UAVs at `positions` (metres; those out of the
/// mission, `active[i] = false`, neither send nor receive).
pub fn draw_links<R: RngExt + ?Sized>(c: &CommsParams, positions: &[[f64; 2]], active: &[bool], rng: &mut R) -> Links {
    let n = positions.len();
    let mut up = vec![false; n * n];
    let on = |i: usize| active.get(i).copied().unwrap_or(true);
    for i in 0..n {
        for j in 0..n {
            if i == j {
                continue;
            }
            let u: f64 = rng.random();
            up[i * n + j] = on(i) && on(j) && may_talk(c, positions, i, j) && u >= c.p_loss;
        }
    }
    Links { n, up }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::{stream, Stream};

    fn line(n: usize, gap: f64) -> Vec<[f64; 2]> {
        (0..n).map(|i| [50.0 + gap * i as f64, 50.0]).collect()
    }

    #[test]
    fn range_links_the_uavs_within_range_and_relays_along_a_line() {
        let c = CommsParams { range: 150.0, ..CommsParams::default() };
        let mut rng = stream(1, Stream::Comms);
        let l = draw_links(&c, &line(4, 100.0), &[], &mut rng);
        assert!(l.direct(0, 1) && l.direct(1, 0) && !l.direct(0, 2));
        assert_eq!(l.hops_from(0, None), [Some(0), Some(1), Some(2), Some(3)]);
        assert_eq!(l.hops_from(0, Some(2)), [Some(0), Some(1), Some(2), None]);
        assert_eq!(l.hops_from(3, Some(1)), [None, None, Some(1), Some(0)]);
    }

    #[test]
    fn ring_and_full_ignore_the_range() {
        let far = line(5, 3000.0);
        let mut rng = stream(2, Stream::Comms);
        let ring = draw_links(&CommsParams { topology: Topology::Ring, range: 1.0, ..CommsParams::default() }, &far, &[], &mut rng);
        assert!(ring.direct(0, 4) && ring.direct(4, 0) && ring.direct(2, 3) && !ring.direct(0, 2));
        assert_eq!(ring.hops_from(0, None), [Some(0), Some(1), Some(2), Some(2), Some(1)]);
        let full = draw_links(&CommsParams { topology: Topology::Full, range: 1.0, ..CommsParams::default() }, &far, &[], &mut rng);
        assert_eq!(full, Links::ideal(5));
    }

    #[test]
    fn messages_are_lost_at_rate_p_loss_and_inactive_uavs_are_cut_off() {
        let c = CommsParams { topology: Topology::Full, p_loss: 0.3, ..CommsParams::default() };
        let mut rng = stream(3, Stream::Comms);
        let (mut up, mut all) = (0usize, 0usize);
        for _ in 0..2000 {
            let l = draw_links(&c, &line(6, 10.0), &[], &mut rng);
            up += l.up.iter().filter(|&&u| u).count();
            all += 30;
        }
        // Binomial(60000, 0.7): sd of the rate 0.0019.
        let rate = up as f64 / all as f64;
        assert!((rate - 0.7).abs() < 0.01, "{rate}");
        let l = draw_links(&CommsParams { p_loss: 0.0, ..c }, &line(3, 10.0), &[true, false, true], &mut rng);
        assert!(l.direct(0, 2) && !l.direct(0, 1) && !l.direct(1, 2));
    }

    #[test]
    fn a_step_draws_the_same_numbers_wherever_the_uavs_are() {
        let c = CommsParams { p_loss: 0.5, ..CommsParams::default() };
        let (mut a, mut b) = (stream(4, Stream::Comms), stream(4, Stream::Comms));
        draw_links(&c, &line(4, 10.0), &[], &mut a);
        draw_links(&c, &line(4, 5000.0), &[true, false, true, true], &mut b);
        assert_eq!(a.random::<u64>(), b.random::<u64>());
    }
}
