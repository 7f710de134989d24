//! The chromosome operations of IGAFA (Section 5.1.3, Eq 33-38), on 0-based
//! positions. The paper's 1-based position r is `r - 1` here.

use crate::encoding::shift_cell;

/// Eq 33: swap the segment [r, r + l) between two parents.
pub fn sexual_crossover(a: &[u32], b: &[u32], r: usize, l: usize) -> (Vec<u32>, Vec<u32>) {
    let end = (r + l).min(a.len());
    let mut c1 = b.to_vec();
    let mut c2 = a.to_vec();
    c1[r..end].copy_from_slice(&a[r..end]);
    c2[r..end].copy_from_slice(&b[r..end]);
    (c1, c2)
}

/// Eq 34: exchange the genes at r_a and r_b.
pub fn swap(p: &[u32], ra: usize, rb: usize) -> Vec<u32> {
    let mut c = p.to_vec();
    c.swap(ra, rb);
    c
}

/// Eq 35: move the gene at r_a to position r_b, shifting the genes between.
pub fn insert(p: &[u32], ra: usize, rb: usize) -> Vec<u32> {
    let mut c = p.to_vec();
    let g = c.remove(ra);
    c.insert(rb, g);
    c
}

/// Eq 36: move the gene at r to the end of the list.
pub fn delete(p: &[u32], r: usize) -> Vec<u32> {
    let mut c = p.to_vec();
    let g = c.remove(r);
    c.push(g);
    c
}

/// Eq 37-38: move the destination at r_a one cell towards the one at r_b.
pub fn shift(p: &[u32], ra: usize, rb: usize, nx: usize) -> Vec<u32> {
    let mut c = p.to_vec();
    c[ra] = shift_cell(p[ra] as usize, p[rb] as usize, nx) as u32;
    c
}

/// Draw an index with probability proportional to its weight, by the uniform
/// `u` in [0, 1). With weights exp(-w) this is Eq 32's softmax(-w). A scan:
/// the reference of [`sample_cumulative`], which the optimizer draws with.
#[cfg(test)]
pub fn sample_proportional(weights: impl Iterator<Item = f64> + Clone, u: f64) -> usize {
    let total: f64 = weights.clone().sum();
    let target = u * total;
    let mut acc = 0.0;
    let mut last = 0;
    for (i, x) in weights.enumerate() {
        acc += x;
        last = i;
        if acc > target {
            return i;
        }
    }
    last
}

/// [`sample_proportional`] from the running sums of the weights (`cum[i]`:
/// the sum of weights 0..=i, added in order from the first): the same index,
/// by a binary search. The sums are those the scan forms, and they never
/// decrease (the weights are not negative), so the first sum above the target
/// is the scan's stop; with none (or a NaN target) the scan ends at the last.
pub fn sample_cumulative(cum: &[f64], u: f64) -> usize {
    let total = cum.last().copied().unwrap_or(0.0);
    let target = u * total;
    cum.partition_point(|&a| !(a > target)).min(cum.len().saturating_sub(1))
}

/// The running sums of `weights` for [`sample_cumulative`], into `out`.
pub fn running_sums(weights: impl Iterator<Item = f64>, out: &mut [f64]) {
    let mut acc = 0.0;
    for (o, x) in out.iter_mut().zip(weights) {
        acc += x;
        *o = acc;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #[test]
        fn the_search_of_the_running_sums_draws_the_scans_index(
            w in proptest::collection::vec(prop_oneof![Just(0.0), 0.0f64..1.0, 1e-300f64..1e-290, 1.0f64..1e300], 1..60),
            u in prop_oneof![Just(0.0), 0.0f64..1.0, Just(1.0 - f64::EPSILON / 2.0)],
        ) {
            let mut cum = vec![0.0; w.len()];
            running_sums(w.iter().copied(), &mut cum);
            prop_assert_eq!(cum.last().unwrap().to_bits(), w.iter().copied().sum::<f64>().to_bits(), "the last sum is the total");
            prop_assert_eq!(sample_cumulative(&cum, u), sample_proportional(w.iter().copied(), u));
        }
    }

    #[test]
    fn eq33_to_36_on_hand_made_lists() {
        let a = [1, 2, 3, 4, 5];
        let b = [6, 7, 8, 9, 10];
        assert_eq!(sexual_crossover(&a, &b, 1, 2), (vec![6, 2, 3, 9, 10], vec![1, 7, 8, 4, 5]));
        assert_eq!(swap(&a, 0, 3), vec![4, 2, 3, 1, 5]);
        assert_eq!(insert(&a, 1, 3), vec![1, 3, 4, 2, 5]);
        assert_eq!(insert(&a, 3, 1), vec![1, 4, 2, 3, 5]);
        assert_eq!(delete(&a, 1), vec![1, 3, 4, 5, 2]);
        assert_eq!(shift(&[0, 205], 0, 1, 40), vec![41, 205]);
    }

    #[test]
    fn eq32_softmax_prefers_low_weights() {
        let w = [0.0f64, 5.0];
        let ew = w.map(|v| (-v).exp());
        let hits = (0..1000).filter(|k| sample_proportional(ew.iter().copied(), *k as f64 / 1000.0) == 0).count();
        // softmax(-w)[0] = 1 / (1 + e^-5) = 0.9933.
        assert!((hits as f64 / 1000.0 - 0.9933).abs() < 0.002);
    }
}
