//! The hand-written numerics of the estimators, each beside the reference its tests
//! check it against, so that the estimator files read as SP 1065:
//!
//! - [`sum_sq_second_diff`], [`oavar_sums`]: the overlapping Allan sum of SP 1065 eq. 11
//!   in cache blocks, parallel groups and [`LANES`] accumulators (AVX2 where the CPU has
//!   it), against the plain sum, with bit-identity across thread counts, across one and
//!   several factors, and between the AVX2 and the portable lanes;
//! - [`fastsum`]: lag-product sums by FFT, compensated (Neumaier, double-double) sums
//!   and window sums, against the direct sums.
//!
//! The algorithmic fast forms built on them (every factor at once, the FFT forms of
//! the total family and Thêo1) stay with their estimators, beside their derivations.

pub(super) mod fastsum;

/// Sum of `(c_i - 2 b_i + a_i)^2` over the common length of the three slices: the
/// overlapping Allan sum of one tau ([`oavar_sums`] with one factor, which gives the
/// same bits).
pub(super) fn sum_sq_second_diff(a: &[f64], b: &[f64], c: &[f64]) -> f64 {
    let len = a.len().min(b.len()).min(c.len());
    let mut total = 0.0;
    for_groups(len, |lo, hi| {
        let mut g = 0.0;
        let mut i = lo;
        while i < hi {
            let e = (i + BLOCK).min(hi);
            g += ssd(&a[i..e], &b[i..e], &c[i..e]);
            i = e;
        }
        [g]
    })
    .into_iter()
    .for_each(|[g]| total += g);
    total
}

/// The overlapping Allan sums `S(m) = sum_{i=0}^{N-2m} (x_{i+2m} - 2 x_{i+m} + x_i)^2`
/// (NIST SP 1065 eq. 11 without its normalisation) for several factors in one pass over
/// the angle array. The terms are cut into blocks of [`BLOCK`] indices; each block is
/// visited once and every factor's terms in it are summed while the block (and its
/// `2m` successors) sits in cache, so a grid of small factors costs one read of the
/// array from memory instead of one per factor. Blocks are grouped for rayon and the
/// group sums added in group order: the result for each `m` is bit-identical to
/// [`sum_sq_second_diff`] on that `m` alone and independent of the number of threads.
/// Factors with `2m > N` get 0.
pub(super) fn oavar_sums(x: &[f64], ms: &[usize]) -> Vec<f64> {
    let n = x.len().saturating_sub(1);
    let terms = |m: usize| (n + 1).saturating_sub(2 * m);
    let len = ms.iter().map(|&m| terms(m)).max().unwrap_or(0);
    let mut totals = vec![0.0; ms.len()];
    let groups = for_groups(len, |lo, hi| {
        let mut sums = vec![0.0; ms.len()];
        let mut i = lo;
        while i < hi {
            let e = (i + BLOCK).min(hi);
            for (s, &m) in sums.iter_mut().zip(ms) {
                let end = e.min(terms(m));
                if end > i {
                    *s += ssd(&x[i..end], &x[i + m..end + m], &x[i + 2 * m..end + 2 * m]);
                }
            }
            i = e;
        }
        sums
    });
    for g in groups {
        for (t, v) in totals.iter_mut().zip(g) {
            *t += v;
        }
    }
    totals
}

/// Runs `f(lo, hi)` on consecutive groups of [`GROUP`] indices covering `0..len`, in
/// parallel (rayon) when there are many, and returns the results in group order.
fn for_groups<T: Send>(len: usize, f: impl Fn(usize, usize) -> T + Sync) -> Vec<T> {
    use rayon::prelude::*;
    let n_groups = len.div_ceil(GROUP);
    let one = |g: usize| f(g * GROUP, ((g + 1) * GROUP).min(len));
    if len < PARALLEL_MIN_TERMS {
        (0..n_groups).map(one).collect()
    } else {
        (0..n_groups).into_par_iter().map(one).collect()
    }
}

/// Inputs shorter than this are summed on one thread.
const PARALLEL_MIN_TERMS: usize = 1 << 20;
/// Indices per parallel group (a multiple of [`BLOCK`]).
const GROUP: usize = 1 << 16;
/// Indices per cache block: 32 KiB of each operand.
const BLOCK: usize = 1 << 12;

/// Sum of `(c_i - 2 b_i + a_i)^2` in [`LANES`] independent lanes ([`ssd_lanes`]); on
/// x86-64 with AVX2 the same lanes run four to a register ([`ssd_avx2`]): the same
/// operations in the same order, so the same bits on every machine.
#[inline]
fn ssd(a: &[f64], b: &[f64], c: &[f64]) -> f64 {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU supports AVX2 (checked just above).
            return unsafe { ssd_avx2(a, b, c) };
        }
    }
    ssd_lanes(a, b, c)
}

/// Lanes of [`ssd`]: four accumulators of four, enough to hide the latency of the adds.
const LANES: usize = 16;

/// [`ssd_lanes`] with AVX2 registers.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn ssd_avx2(a: &[f64], b: &[f64], c: &[f64]) -> f64 {
    use std::arch::x86_64::*;
    let len = a.len().min(b.len()).min(c.len());
    let chunks = len / LANES;
    let mut lanes = [0.0f64; LANES];
    // SAFETY: every load reads `LANES` values at `k * LANES < chunks * LANES <= len`,
    // inside all three slices; AVX2 is enabled for this function.
    unsafe {
        let two = _mm256_set1_pd(2.0);
        let mut acc = [_mm256_setzero_pd(); LANES / 4];
        for k in 0..chunks {
            for (j, acc) in acc.iter_mut().enumerate() {
                let o = k * LANES + 4 * j;
                let va = _mm256_loadu_pd(a.as_ptr().add(o));
                let vb = _mm256_loadu_pd(b.as_ptr().add(o));
                let vc = _mm256_loadu_pd(c.as_ptr().add(o));
                let d = _mm256_add_pd(_mm256_sub_pd(vc, _mm256_mul_pd(two, vb)), va);
                *acc = _mm256_add_pd(*acc, _mm256_mul_pd(d, d));
            }
        }
        for (j, acc) in acc.iter().enumerate() {
            _mm256_storeu_pd(lanes.as_mut_ptr().add(4 * j), *acc);
        }
    }
    reduce_lanes(&lanes, &a[..len], &b[..len], &c[..len], chunks * LANES)
}

/// The portable form of [`ssd`].
fn ssd_lanes(a: &[f64], b: &[f64], c: &[f64]) -> f64 {
    let len = a.len().min(b.len()).min(c.len());
    let chunks = len / LANES;
    let mut lanes = [0.0f64; LANES];
    for k in 0..chunks {
        let o = k * LANES;
        for (l, acc) in lanes.iter_mut().enumerate() {
            let d = c[o + l] - 2.0 * b[o + l] + a[o + l];
            *acc += d * d;
        }
    }
    reduce_lanes(&lanes, &a[..len], &b[..len], &c[..len], chunks * LANES)
}

/// The lanes added pairwise, then the tail from `from` on.
#[inline(always)]
fn reduce_lanes(lanes: &[f64; LANES], a: &[f64], b: &[f64], c: &[f64], from: usize) -> f64 {
    let mut w = *lanes;
    let mut width = LANES;
    while width > 1 {
        width /= 2;
        for l in 0..width {
            w[l] += w[l + width];
        }
    }
    let mut tail = 0.0;
    for i in from..a.len() {
        let d = c[i] - 2.0 * b[i] + a[i];
        tail += d * d;
    }
    w[0] + tail
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::prec::FAST_VS_NAIVE_REL;
    use crate::testutil::{assert_rel, phase_from_rate, white};

    #[test]
    fn blocked_sums_match_plain_sums_and_ignore_threads() {
        // Long enough for the parallel path; the group order is fixed, so the result never
        // depends on the number of threads, and the several-factor pass gives each
        // factor's single-factor bits.
        let y = white(PARALLEL_MIN_TERMS + 12_345, 5);
        let n = y.len();
        let x = phase_from_rate(&y, 1.0);
        let ms = [1usize, 3, 1000, BLOCK - 1, BLOCK + 7, n / 2, n / 2 + 1];
        let fused = oavar_sums(&x, &ms);
        let one_thread = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap();
        assert_eq!(fused[6], 0.0);
        for (k, &m) in ms.iter().enumerate().take(6) {
            let terms = n - 2 * m + 1;
            let (a, b, c) = (&x[..terms], &x[m..m + terms], &x[2 * m..2 * m + terms]);
            let par = sum_sq_second_diff(a, b, c);
            let plain: f64 = (0..terms).map(|i| (c[i] - 2.0 * b[i] + a[i]).powi(2)).sum();
            assert_rel(par, plain, FAST_VS_NAIVE_REL, "blocked");
            assert_eq!(fused[k].to_bits(), par.to_bits(), "fused m={m}");
            let one = one_thread.install(|| sum_sq_second_diff(a, b, c));
            assert_eq!(one.to_bits(), par.to_bits(), "thread count changed the sum");
        }
        let one = one_thread.install(|| oavar_sums(&x, &ms));
        assert_eq!(one, fused);
        // The SIMD copy gives the portable copy's bits.
        for len in [0usize, 5, 16, 17, 1000, 4099] {
            let (a, b, c) = (&x[..len], &x[1..len + 1], &x[2..len + 2]);
            assert_eq!(
                ssd(a, b, c).to_bits(),
                ssd_lanes(a, b, c).to_bits(),
                "{len}"
            );
        }
        // Short inputs: the lane tail and the empty cases.
        for n in [0usize, 1, 2, 9, 17] {
            let x = phase_from_rate(&white(n, 9), 1.0);
            let s = oavar_sums(&x, &[1, 2]);
            for (k, m) in [1usize, 2].into_iter().enumerate() {
                let want: f64 = (0..(n + 1).saturating_sub(2 * m))
                    .map(|i| (x[i + 2 * m] - 2.0 * x[i + m] + x[i]).powi(2))
                    .sum();
                assert_rel(s[k], want, FAST_VS_NAIVE_REL, "short");
            }
        }
    }
}
