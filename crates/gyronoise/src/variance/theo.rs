//! Thêo1 (Howe & Tasset; NIST SP 1065 §5.2.15).

use super::kernels::fastsum::{autocorr, upper_half_conv};

/// Up to this averaging factor the direct O(N m) double sum is used: it is faster there
/// than the FFTs of the O(N log N) form, and free of its cancellation (see [`theo1`]).
const DIRECT_MAX_M: usize = 64;

// Otherwise (strongly low-frequency phase, small m) the direct sum is used.
use crate::prec::THEO_LAGSUM_MAX_REL as LAGSUM_MAX_REL;

/// Whether `m` is a valid Thêo1 averaging factor on `n_phase` phase points: even, and
/// `2 <= m <= n_phase - 1` (SP 1065 §5.2.15; Stable32 starts its grids at m = 10).
pub fn theo1_valid_m(m: usize, n_phase: usize) -> bool {
    m >= 2 && m.is_multiple_of(2) && m < n_phase
}

/// Thêo1 variance at averaging factor `m` (NIST SP 1065 §5.2.15 eq. 32):
///
/// `Theo1(m, tau0, N) = 1 / (0.75 (N - m) (m tau0)^2) * sum_{i=1}^{N-m} sum_{d=0}^{m/2-1}
///  1/(m/2 - d) [ (x_i - x_{i-d+m/2}) + (x_{i+m} - x_{i+d+m/2}) ]^2`
///
/// over `N` phase points, `m` even; its effective averaging time is `tau = 0.75 m tau0`.
/// Uncorrected for bias (as Stable32 prints it; see [`crate::variance::bias_factor`]).
///
/// Cost: O(N log N) per tau (O(N m) where the fallback below applies). For `m <= 64`
/// the `(N - m) m/2` terms are summed directly (O(N m), four loads and a multiply-add
/// each). For larger `m` the squares of eq. 32 are
/// expanded into lag products (see `theo1_lagsum`): each inner sum over `i` is a
/// combination of full-range autocorrelations of the phase (one FFT of size ~N for all
/// lags), range corrections that involve only the first and last `m` points
/// (autocorrelations of those, FFTs of size ~2m), and one "half anti-diagonal"
/// correlation of those end segments (divide and conquer, O(m log^2 m)). A least-squares
/// line is removed from the phase first: eq. 32 is exactly invariant to it (the four
/// coefficients and their first moments sum to zero) and it keeps the expanded sums from
/// cancelling against a drift. The expansion still cancels when the phase is dominated
/// by low frequencies (the terms are of the order of `sum x^2`, the result of `N` times
/// one squared term), so its rounding bound is checked and the direct sum is used when
/// that bound exceeds 1e-10 of the result.
/// Returns (variance, number of terms `(N - m) m / 2`).
pub fn theo1(x: &[f64], tau0_s: f64, m: usize) -> Option<(f64, usize)> {
    let len = x.len();
    if !theo1_valid_m(m, len) {
        return None;
    }
    let h = m / 2;
    let count = len - m;
    let total = if m <= DIRECT_MAX_M {
        theo1_direct(x, m)
    } else {
        match theo1_lagsum(x, m) {
            (total, bound) if bound <= LAGSUM_MAX_REL * total => total,
            _ => theo1_direct(x, m),
        }
    };
    let tau = m as f64 * tau0_s;
    Some((total / (0.75 * count as f64 * tau * tau), count * h))
}

/// The weighted double sum of eq. 32, term by term (O(N m)).
fn theo1_direct(x: &[f64], m: usize) -> f64 {
    let h = m / 2;
    let count = x.len() - m;
    let mut total = 0.0;
    for d in 0..h {
        let a = &x[..count];
        let b = &x[h - d..h - d + count];
        let c = &x[m..m + count];
        let e = &x[h + d..h + d + count];
        let mut acc = [0.0f64; 4];
        let chunks = count / 4;
        for k in 0..chunks {
            for (l, s) in acc.iter_mut().enumerate() {
                let i = 4 * k + l;
                let t = (a[i] - b[i]) + (c[i] - e[i]);
                *s += t * t;
            }
        }
        let mut tail = 0.0;
        for i in 4 * chunks..count {
            let t = (a[i] - b[i]) + (c[i] - e[i]);
            tail += t * t;
        }
        total += ((acc[0] + acc[1]) + (acc[2] + acc[3]) + tail) / (h - d) as f64;
    }
    total
}

/// `E(d) = sum_{c=d}^{h-1} u_{c-d} u_{c+d}` for `d = 0..h` (`u` of length `2h`): the
/// symmetric products whose centre lies in the first half. Pairs with both points in
/// the first half are its autocorrelation at lag `2d`; the rest, `u_{h-1-b} u_{h+a}`
/// with `a + b = 2d - 1` and `a < b`, are one side of an anti-diagonal.
fn centre_head(u: &[f64], h: usize) -> Vec<f64> {
    let aq = autocorr(&u[..h], 2 * h);
    let w = &u[h..2 * h];
    let v: Vec<f64> = u[..h].iter().rev().copied().collect();
    let hc = upper_half_conv(w, &v);
    (0..h)
        .map(|d| aq[2 * d] + if d > 0 { hc[2 * d - 1] } else { 0.0 })
        .collect()
}

/// The weighted double sum of eq. 32 from lag products, O(N log N).
///
/// With `j = i + h` (`h = m/2`) a term is `t = x_{j-h} - x_{j-d} + x_{j+h} - x_{j+d}`,
/// `j` over `J = [h, len - h)`. Expanding `t^2`, every cross product is a lag-`L` sum
/// `sum_p x_p x_{p+L}` over a range of `p` that differs from the full range only by
/// pairs inside the first or the last `m` points: `L = h ± d` pairs (full autocorrelation
/// `R`, less that of the first `m` points `Au` or of the last `m` points `Ae`), `L = m`
/// (exactly `R(m)`), and `x_{j-d} x_{j+d}` (`R(2d)` less the pairs centred before `h`
/// or after `len - h - 1`, [`centre_head`] of each end). The squares are window sums of
/// `x^2`, written as the total less short head and tail sums.
fn theo1_lagsum(x: &[f64], m: usize) -> (f64, f64) {
    let len = x.len();
    let h = m / 2;
    let c = len - m;
    let z = detrend(x);
    let r = autocorr(&z, m);
    let u = &z[..m];
    let e = &z[c..];
    let er: Vec<f64> = e.iter().rev().copied().collect();
    let au = autocorr(u, m - 1);
    let ae = autocorr(e, m - 1);
    let eh = centre_head(u, h);
    let et = centre_head(&er, h);
    // pre[k], suf[k]: sums of the first / last k squares.
    let mut pre = vec![0.0; m + 1];
    let mut suf = vec![0.0; m + 1];
    for k in 0..m {
        pre[k + 1] = pre[k] + u[k] * u[k];
        suf[k + 1] = suf[k] + er[k] * er[k];
    }
    let qall = pairwise_sq(&z);
    let mut total = 0.0;
    let mut weights = 0.0;
    for d in 0..h {
        weights += 1.0 / (h - d) as f64;
        let (lo, hi) = (h - d, h + d);
        let squares = 4.0 * qall - suf[m] - pre[m] - pre[lo] - suf[hi] - pre[hi] - suf[lo];
        let cross = 2.0 * r[m] - 4.0 * (r[lo] + r[hi])
            + 2.0 * (ae[lo] + ae[hi] + au[lo] + au[hi])
            + 2.0 * (r[2 * d] - eh[d] - et[d]);
        total += (squares + cross) / (h - d) as f64;
    }
    // Every term above is of the order of `qall` (each autocorrelation from the FFT is
    // accurate to about eps log2(size) qall); the total is their weighted sum.
    let bound = 16.0 * qall * weights * f64::EPSILON * (2.0 * len as f64).log2();
    (total, bound)
}

/// `x` less its least-squares line.
fn detrend(x: &[f64]) -> Vec<f64> {
    let n = x.len() as f64;
    let kbar = (n - 1.0) / 2.0;
    let xbar = x.iter().sum::<f64>() / n;
    let (mut sxy, mut sxx) = (0.0, 0.0);
    for (k, &v) in x.iter().enumerate() {
        let dk = k as f64 - kbar;
        sxy += dk * (v - xbar);
        sxx += dk * dk;
    }
    let slope = if sxx > 0.0 { sxy / sxx } else { 0.0 };
    x.iter()
        .enumerate()
        .map(|(k, &v)| (v - xbar) - slope * (k as f64 - kbar))
        .collect()
}

/// Pairwise sum of squares.
fn pairwise_sq(x: &[f64]) -> f64 {
    if x.len() <= 256 {
        return x.iter().map(|v| v * v).sum();
    }
    let (a, b) = x.split_at(x.len() / 2);
    pairwise_sq(a) + pairwise_sq(b)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::prec::{FAST_VS_NAIVE_REL, PUBLISHED_REL};
    use crate::testutil::{assert_rel, nbs14_1000, phase_from_rate, white};

    /// Literal double sum of SP 1065 eq. 32, 1-based indices as printed.
    fn naive_theo1(x: &[f64], tau0: f64, m: usize) -> (f64, usize) {
        let n = x.len();
        let xi = |i: usize| x[i - 1];
        let mut s = 0.0;
        let mut terms = 0;
        for i in 1..=n - m {
            for d in 0..m / 2 {
                let t = (xi(i) - xi(i + m / 2 - d)) + (xi(i + m) - xi(i + d + m / 2));
                s += t * t / (m / 2 - d) as f64;
                terms += 1;
            }
        }
        let tau = m as f64 * tau0;
        (s / (0.75 * (n - m) as f64 * tau * tau), terms)
    }

    #[test]
    fn fast_matches_naive() {
        for seed in 0..3u64 {
            for &n in &[2usize, 3, 9, 16, 33, 100, 257] {
                let y: Vec<f64> = white(n, seed).iter().map(|v| v + 7.0).collect();
                let x = phase_from_rate(&y, 0.1);
                for m in 1..=n + 1 {
                    match theo1(&x, 0.1, m) {
                        Some((v, t)) => {
                            let (vn, tn) = naive_theo1(&x, 0.1, m);
                            assert_eq!(t, tn);
                            assert_rel(v, vn, FAST_VS_NAIVE_REL, "theo1");
                            // Both kernels at every m, not only on their side of DIRECT_MAX_M.
                            let s = theo1_direct(&x, m);
                            assert_rel(theo1_lagsum(&x, m).0, s, FAST_VS_NAIVE_REL, "lagsum");
                        }
                        None => assert!(m % 2 == 1 || m > n),
                    }
                }
            }
        }
    }

    /// The lag-sum form against the direct O(N m) kernel on longer data: its error stays
    /// inside its own rounding bound, and `theo1` (which falls back to the direct sum
    /// when that bound is loose) matches the direct sum to 1e-9. White FM plus drift, and
    /// the same with a random walk FM component, where the expanded sums cancel most.
    #[test]
    fn lagsum_matches_direct_long() {
        let n = 6000;
        let w = white(n, 11);
        for walk_step in [0.0, 0.05] {
            let mut walk = 0.0;
            let y: Vec<f64> = w
                .iter()
                .enumerate()
                .map(|(k, v)| {
                    walk += walk_step * v;
                    v + walk + 1e-3 * k as f64 + 30.0
                })
                .collect();
            let x = phase_from_rate(&y, 1.0);
            for m in [2usize, 10, 66, 128, 1000, 3000, 5998] {
                let s = theo1_direct(&x, m);
                let (t, bound) = theo1_lagsum(&x, m);
                assert!((t - s).abs() <= bound, "m {m}: {t} vs {s}, bound {bound}");
                let tau = m as f64;
                let v = theo1(&x, 1.0, m).unwrap().0;
                let vd = s / (0.75 * (n + 1 - m) as f64 * tau * tau);
                assert_rel(v, vd, FAST_VS_NAIVE_REL, "theo1 long");
            }
        }
    }

    #[test]
    fn nbs14() {
        // Stable32, no bias correction, at m = 10, 100, 1000 (refdata nbs14_reference_values.txt).
        let x = phase_from_rate(&nbs14_1000(), 1.0);
        for (m, v) in [(10, 1.0757e-01), (100, 3.1789e-02), (1000, 5.0524e-03)] {
            assert_rel(
                theo1(&x, 1.0, m).unwrap().0.sqrt(),
                v,
                PUBLISHED_REL,
                "theo1",
            );
        }
        let xc = phase_from_rate(&[2.5; 60], 1.0);
        assert!(theo1(&xc, 1.0, 20).unwrap().0.abs() < crate::prec::ZERO_VARIANCE_ABS);
    }
}
