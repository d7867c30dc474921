//! The overlapping Allan variance at many averaging factors at once (the `all` grid),
//! O(N log^2 N) for all of them instead of O(N) each.
//!
//! NIST SP 1065 eq. 11 needs, at factor m, the sum
//! `S(m) = sum_{i=0}^{N-2m} (x_{i+2m} - 2 x_{i+m} + x_i)^2` over the `N + 1` phase
//! points. Expanding the square ([`stencil_sums`] with the stencil `(1, -2, 1)`):
//!
//! * the squares are windows of `sum x_j^2`: differences of one prefix-sum array;
//! * `sum_i x_{i+2m} x_i = R(2m)`, the full autocorrelation `R(L) = sum_j x_j x_{j+L}`
//!   (one FFT for every lag);
//! * `sum_i x_{i+m} x_i = R(m) - T(m)` and `sum_i x_{i+2m} x_{i+m} = R(m) - H(m)`, where
//!   `H(m) = sum_{j<m} x_j x_{j+m}` are the first m lag-m products and `T(m)` the last
//!   m; `H` for every m is a triangle of products summed by divide and conquer with FFT
//!   cross-correlations ([`super::kernels::fastsum::lag_head_sums`], O(N log^2 N)), `T` the same
//!   on the reversed series.
//!
//! Before expanding, a least-squares line is removed from the phase: the second
//! difference annihilates lines, so `S(m)` is unchanged in exact arithmetic, and a drift
//! (a rate offset) would otherwise make every expanded term huge.
//!
//! **Cancellation.** Each `S(m)` is then a difference of terms of the order of
//! `sum x^2`. Every term carries a rounding bound (FFT outputs: a small multiple of
//! `eps log2(size)` times the norms of the correlated segments; direct sums: `n eps`
//! times the norms), and wherever the bound exceeds `MANY_MAX_REL` of `S(m)` the point
//! is recomputed by the direct O(N) sum ([`super::oavar`]). For white FM that is the
//! smallest factors (the short-tau variance is small against `sum x^2`); for phase
//! dominated by low frequencies (random walk FM) it is most of them, and the `all` grid
//! then costs O(N^2) as before (correct, not fast). Series with gaps keep the direct,
//! gap-tolerant path ([`super::oavar_gaps`]).
//!
//! The modified Allan variance sums at many factors ([`mvar_sums_many`], for the R(n)
//! noise identification on dense grids) use the same machinery with the stencil
//! `(-1, 3, -3, 1)` on the running sum of the phase (SP 1065 eq. 14 in its
//! phase-sum form).
//!
//! Everything here is summed in a fixed order (parallel work is split into independent
//! jobs, each sequential), so the results do not depend on the number of threads.

use super::allan::oavar;
use super::hadamard::ohvar;
use super::kernels::fastsum::{
    autocorr, autocorr_fft_size, lag_head_sums, prefix_squares, FFT_ERR_PER_LOG2,
};
use super::modified::mvar;
use rayon::prelude::*;

/// An expanded sum is used only when its rounding bound is at most this fraction of
/// the result; otherwise the point is summed directly.
pub const MANY_MAX_REL: f64 = 1e-10;

/// `v` less its least-squares polynomial of degree `deg` (0, 1 or 2), fitted on the
/// orthogonal basis `1, t, t^2 - mean(t^2)` with `t = k - (n - 1)/2` (the three are
/// mutually orthogonal on the symmetric grid), one coefficient after the other.
pub(crate) fn remove_poly(v: &[f64], deg: usize) -> Vec<f64> {
    let n = v.len();
    if n == 0 {
        return Vec::new();
    }
    let nf = n as f64;
    let kbar = (nf - 1.0) / 2.0;
    let mean = v.iter().sum::<f64>() / nf;
    let mut out: Vec<f64> = v.iter().map(|&a| a - mean).collect();
    if deg >= 1 && n > 1 {
        let (mut sxy, mut sxx) = (0.0, 0.0);
        for (k, &a) in out.iter().enumerate() {
            let t = k as f64 - kbar;
            sxy += t * a;
            sxx += t * t;
        }
        let slope = sxy / sxx;
        for (k, a) in out.iter_mut().enumerate() {
            *a -= slope * (k as f64 - kbar);
        }
    }
    if deg >= 2 && n > 2 {
        let t2bar = (nf * nf - 1.0) / 12.0;
        let p2 = |k: usize| {
            let t = k as f64 - kbar;
            t * t - t2bar
        };
        let (mut sxy, mut sxx) = (0.0, 0.0);
        for (k, &a) in out.iter().enumerate() {
            let p = p2(k);
            sxy += p * a;
            sxx += p * p;
        }
        let c = sxy / sxx;
        for (k, a) in out.iter_mut().enumerate() {
            *a -= c * p2(k);
        }
    }
    out
}

/// `S(m) = sum_{i=0}^{L-1-K m} (sum_{k=0}^{K} c_k w_{i + k m})^2` for every `m` in
/// `m_lo..=m_hi` (`L = w.len()`, `K = c.len() - 1`, `K m_hi < L`), with a bound on
/// each one's rounding error: `(values, bounds)`, indexed by `m - m_lo`.
///
/// With `T = L - K m` terms, `S(m) = sum_k c_k^2 (Q(T + k m) - Q(k m))
/// + 2 sum_{a<b} c_a c_b X_ab(m)`, where `Q` is the prefix sum of `w^2` and
/// `X_ab(m) = sum_{i<T} w_{i+am} w_{i+bm}` is the lag-`(b-a)m` autocorrelation less its
/// first `a m` products (a head, [`lag_head_sums`] of `w`) and its last `(K-b) m`
/// (a head of the reversed `w`).
pub(crate) fn stencil_sums(w: &[f64], c: &[f64], m_lo: usize, m_hi: usize) -> (Vec<f64>, Vec<f64>) {
    let len = w.len();
    let big_k = c.len() - 1;
    assert!(big_k >= 1 && m_lo >= 1 && m_lo <= m_hi && big_k * m_hi < len);
    let q = prefix_squares(w);
    let wr: Vec<f64> = w.iter().rev().copied().collect();
    let qr = prefix_squares(&wr);
    // The heads (reversed = tails) each pair needs: (reversed, a, k).
    let mut jobs = Vec::new();
    for a in 0..=big_k {
        for b in a + 1..=big_k {
            if a > 0 {
                jobs.push((false, a, b - a));
            }
            if big_k > b {
                jobs.push((true, big_k - b, b - a));
            }
        }
    }
    jobs.sort_unstable();
    jobs.dedup();
    let (r, heads) = rayon::join(
        || autocorr(w, big_k * m_hi),
        || {
            jobs.par_iter()
                .map(|&(rev, a, k)| {
                    if rev {
                        lag_head_sums(&wr, &qr, a, k, m_lo, m_hi)
                    } else {
                        lag_head_sums(w, &q, a, k, m_lo, m_hi)
                    }
                })
                .collect::<Vec<_>>()
        },
    );
    let head = |rev: bool, a: usize, k: usize| {
        let i = jobs
            .binary_search(&(rev, a, k))
            .expect("every needed head was computed");
        &heads[i]
    };
    let energy = q[len];
    let eps = f64::EPSILON;
    let r_err = match autocorr_fft_size(len, big_k * m_hi) {
        0 => len as f64 * eps * energy,
        size => FFT_ERR_PER_LOG2 * eps * (size as f64).log2() * energy,
    };
    // Each compensated prefix sum is within about 2 eps of itself; a window is two.
    let q_err = 4.0 * eps * energy;
    let n_terms = (big_k + 1 + big_k * (big_k + 1) / 2) as f64;
    let mut vals = Vec::with_capacity(m_hi - m_lo + 1);
    let mut bnds = Vec::with_capacity(m_hi - m_lo + 1);
    for m in m_lo..=m_hi {
        let t = len - big_k * m;
        let (mut s, mut mag, mut err) = (0.0, 0.0, 0.0);
        for (k, &ck) in c.iter().enumerate() {
            let v = ck * ck * (q[t + k * m] - q[k * m]);
            s += v;
            mag += v.abs();
            err += ck * ck * q_err;
        }
        for a in 0..=big_k {
            for b in a + 1..=big_k {
                let lag = (b - a) * m;
                let mut x = r[lag];
                let mut xm = r[lag].abs();
                let mut e = r_err;
                if a > 0 {
                    let (hv, hb) = head(false, a, b - a);
                    x -= hv[m - m_lo];
                    xm += hv[m - m_lo].abs();
                    e += hb[m - m_lo];
                }
                if big_k > b {
                    let (tv, tb) = head(true, big_k - b, b - a);
                    x -= tv[m - m_lo];
                    xm += tv[m - m_lo].abs();
                    e += tb[m - m_lo];
                }
                let f = 2.0 * c[a] * c[b];
                s += f * x;
                mag += f.abs() * xm;
                err += f.abs() * e;
            }
        }
        err += n_terms * eps * mag;
        vals.push(s);
        bnds.push(err);
    }
    (vals, bnds)
}

/// Whether `oavar_many` is expected to beat the direct per-tau sums for the factors
/// `ms` on `n` rate samples: the direct sums cost one multiply-add per term, the
/// expanded form about `3 N log2(N)^2` of them (measured at N = 1e5, release build; 4
/// is used) plus the
/// direct fallbacks (unknown in advance; taken as 300 factors, a few hundred small
/// factors being typical: about 60 for white FM, 340 for random walk FM at N = 2e4).
pub fn oavar_many_is_faster(n: usize, ms: &[usize]) -> bool {
    let direct: f64 = ms
        .iter()
        .filter(|&&m| m >= 1 && 2 * m <= n)
        .map(|&m| (n - 2 * m + 1) as f64)
        .sum();
    many_is_faster(n, direct)
}

/// Cost of `oavar_many` in units of one direct term, per `N log2(N)^2`.
const MANY_COST_PER_N_LOG2SQ: f64 = 4.0;

/// Overlapping Allan variance (SP 1065 eq. 11) at every factor of `ms` (sorted or not),
/// as [`oavar`] gives it but O(N log^2 N) for all of them (see the module
/// documentation): `S(m)` from the expanded lag sums where their rounding bound is
/// within `MANY_MAX_REL` of the result, else the direct sum. The results agree with
/// [`oavar`] to about 1e-10 relative; `None` where [`oavar`] gives `None`.
pub fn oavar_many(x: &[f64], tau0_s: f64, ms: &[usize]) -> Vec<Option<(f64, usize)>> {
    let n = x.len().saturating_sub(1);
    let ok = |m: usize| m >= 1 && 2 * m <= n;
    let Some((lo, hi)) = factor_range(ms, ok) else {
        return vec![None; ms.len()];
    };
    let z = remove_poly(x, 1);
    let (s, b) = stencil_sums(&z, &[1.0, -2.0, 1.0], lo, hi);
    from_many_sums(
        ms,
        lo,
        (&s, &b),
        ok,
        |m, sm| {
            let terms = n - 2 * m + 1;
            let tau = m as f64 * tau0_s;
            (sm / (2.0 * tau * tau * terms as f64), terms)
        },
        |m| oavar(x, tau0_s, m),
    )
}

/// For `m` in `m_lo..=m_hi` (`3 m_hi <= N`): the sums behind the R(n) ratio of
/// [`crate::confidence::noise_id::rn_alpha`], each with its rounding bound:
/// `S2(m) = sum_{i=0}^{N-2m} (x_{i+2m} - 2 x_{i+m} + x_i)^2` (the Allan sum) and
/// `S3(m) = sum_{j=0}^{N-3m} (sum_{i=j}^{j+m-1} x_{i+2m} - 2 x_{i+m} + x_i)^2` (the
/// modified Allan sum, SP 1065 eq. 14, over `N - 3m + 1` windows as `rn_alpha` takes
/// them). The window sum of second differences is the third difference
/// `C_{j+3m} - 3 C_{j+2m} + 3 C_{j+m} - C_j` of the running sum `C_k = sum_{i<k} x_i`,
/// so `S3` is [`stencil_sums`] of `C` with `(-1, 3, -3, 1)`. A line is removed from `x`
/// (it leaves every window unchanged) before `C` is formed (compensated), and a
/// quadratic from `C` (the third difference annihilates quadratics).
/// Returns `(S2, bound, S3, bound)` indexed by `m - m_lo`.
pub(crate) fn mvar_sums_many(x: &[f64], m_lo: usize, m_hi: usize) -> [Vec<f64>; 4] {
    let n = x.len() - 1;
    assert!(m_lo >= 1 && m_lo <= m_hi && 3 * m_hi <= n);
    let z = remove_poly(x, 1);
    let ((s2, b2), (s3, b3)) = rayon::join(
        || stencil_sums(&z, &[1.0, -2.0, 1.0], m_lo, m_hi),
        || window_second_diff_sums(&z[..n], m_lo, m_hi),
    );
    [s2, b2, s3, b3]
}

/// `S3(m) = sum_j (sum_{i=j}^{j+m-1} z_{i+2m} - 2 z_{i+m} + z_i)^2` over every window
/// that fits in `z`, for `m` in `m_lo..=m_hi`, with rounding bounds: the window sum of
/// second differences is the third difference `C_{j+3m} - 3 C_{j+2m} + 3 C_{j+m} - C_j`
/// of the running sum `C_k = sum_{i<k} z_i` (`k = 0..=len`, compensated), so `S3` is
/// [`stencil_sums`] of `C` with `(-1, 3, -3, 1)`, after a quadratic is removed from `C`
/// (the third difference annihilates quadratics). The running sum's own rounding (about
/// 2 eps |C_k| each) moves every third difference by at most 16 eps max|C|; its effect
/// on `S3` is added to the bound.
fn window_second_diff_sums(z: &[f64], m_lo: usize, m_hi: usize) -> (Vec<f64>, Vec<f64>) {
    let mut cs = Vec::with_capacity(z.len() + 1);
    let (mut s, mut comp) = (0.0f64, 0.0f64);
    cs.push(0.0);
    for &v in z {
        let u = s + v;
        comp += if s.abs() >= v.abs() {
            (s - u) + v
        } else {
            (v - u) + s
        };
        s = u;
        cs.push(s + comp);
    }
    let w = remove_poly(&cs, 2);
    let (s3, b3) = stencil_sums(&w, &[-1.0, 3.0, -3.0, 1.0], m_lo, m_hi);
    let cmax = cs.iter().fold(0.0f64, |a, &v| a.max(v.abs()));
    let d = 16.0 * f64::EPSILON * cmax;
    let b3 = widen_bounds(&s3, &b3, |i| (w.len() - 3 * (m_lo + i)) as f64, |_| d);
    (s3, b3)
}

/// Bounds `b` on sums of `terms(i)` squares `s`, widened for an error of at most `d(i)`
/// in each squared value: `|(v + e)^2 - v^2| <= 2 |e| |v| + e^2`, and `sum |v| <=
/// sqrt(terms s)`.
fn widen_bounds(
    s: &[f64],
    b: &[f64],
    terms: impl Fn(usize) -> f64,
    d: impl Fn(usize) -> f64,
) -> Vec<f64> {
    b.iter()
        .zip(s)
        .enumerate()
        .map(|(i, (&b, &s))| {
            let (t, d) = (terms(i), d(i));
            b + 2.0 * d * (t * s.abs()).sqrt() + t * d * d
        })
        .collect()
}

/// The factors of `ms` that `ok` admits, as their range `(lo, hi)`.
fn factor_range(ms: &[usize], ok: impl Fn(usize) -> bool) -> Option<(usize, usize)> {
    let lo = ms.iter().copied().filter(|&m| ok(m)).min()?;
    let hi = ms.iter().copied().filter(|&m| ok(m)).max()?;
    Some((lo, hi))
}

/// Each factor's value from the all-at-once sums `(s, b)` (indexed by `m - lo`) where
/// the bound is within `MANY_MAX_REL` of the sum, else from `direct`; `None` where
/// `ok` refuses the factor.
fn from_many_sums(
    ms: &[usize],
    lo: usize,
    (s, b): (&[f64], &[f64]),
    ok: impl Fn(usize) -> bool + Sync,
    value: impl Fn(usize, f64) -> (f64, usize) + Sync,
    direct: impl Fn(usize) -> Option<(f64, usize)> + Sync,
) -> Vec<Option<(f64, usize)>> {
    ms.par_iter()
        .map(|&m| {
            if !ok(m) {
                return None;
            }
            let (sm, bm) = (s[m - lo], b[m - lo]);
            if sm > 0.0 && bm <= MANY_MAX_REL * sm {
                Some(value(m, sm))
            } else {
                direct(m)
            }
        })
        .collect()
}

/// Modified Allan variance (SP 1065 §5.2.5 eq. 14) at every factor of `ms`, as [`mvar`] gives
/// it but O(N log^2 N) for all of them: the window sums of second differences are third
/// differences of the running sum (`window_second_diff_sums`, on the phase less a
/// line, which leaves every second difference unchanged), each factor checked against
/// its rounding bound (widened for the line's removal) and computed directly where the
/// bound exceeds `MANY_MAX_REL`. Agrees with [`mvar`] to about 1e-10 relative.
pub fn mvar_many(x: &[f64], tau0_s: f64, ms: &[usize]) -> Vec<Option<(f64, usize)>> {
    let len = x.len();
    let ok = |m: usize| m >= 1 && 3 * m <= len;
    let Some((lo, hi)) = factor_range(ms, ok) else {
        return vec![None; ms.len()];
    };
    let z = remove_poly(x, 1);
    let (s, b) = window_second_diff_sums(&z, lo, hi);
    // The line's removal rounds each z by at most about 4 eps max|x| (the line stays
    // within about the range of x); a window sum of m second differences moves by at
    // most 4 m times that.
    let xmax = x.iter().fold(0.0f64, |a, &v| a.max(v.abs()));
    let d = |i: usize| 16.0 * (lo + i) as f64 * f64::EPSILON * xmax;
    let b = widen_bounds(&s, &b, |i| (len - 3 * (lo + i) + 1) as f64, d);
    from_many_sums(
        ms,
        lo,
        (&s, &b),
        ok,
        |m, sm| {
            let terms = len - 3 * m + 1;
            let (mf, tau) = (m as f64, m as f64 * tau0_s);
            (sm / (2.0 * mf * mf * tau * tau * terms as f64), terms)
        },
        |m| mvar(x, tau0_s, m),
    )
}

/// Overlapping Hadamard variance (SP 1065 §5.2.9 eq. 20) at every factor of `ms`, as [`ohvar`]
/// gives it but O(N log^2 N) for all of them: the stencil sums of the phase less a
/// quadratic (which the third difference annihilates) with `(-1, 3, -3, 1)`, each factor
/// checked against its rounding bound (widened for the quadratic's removal) and computed
/// directly where the bound exceeds `MANY_MAX_REL`. Agrees with [`ohvar`] to about
/// 1e-10 relative.
pub fn ohvar_many(x: &[f64], tau0_s: f64, ms: &[usize]) -> Vec<Option<(f64, usize)>> {
    let len = x.len();
    let ok = |m: usize| m >= 1 && 3 * m < len;
    let Some((lo, hi)) = factor_range(ms, ok) else {
        return vec![None; ms.len()];
    };
    let w = remove_poly(x, 2);
    let (s, b) = stencil_sums(&w, &[-1.0, 3.0, -3.0, 1.0], lo, hi);
    // The removal rounds each w by at most about 4 eps max|x|; a third difference moves
    // by at most 8 times that.
    let xmax = x.iter().fold(0.0f64, |a, &v| a.max(v.abs()));
    let b = widen_bounds(
        &s,
        &b,
        |i| (len - 3 * (lo + i)) as f64,
        |_| 32.0 * f64::EPSILON * xmax,
    );
    from_many_sums(
        ms,
        lo,
        (&s, &b),
        ok,
        |m, sm| {
            let terms = len - 3 * m;
            let tau = m as f64 * tau0_s;
            (sm / (6.0 * tau * tau * terms as f64), terms)
        },
        |m| ohvar(x, tau0_s, m),
    )
}

/// Whether the all-at-once sums (`oavar_many`, `mvar_many`, `ohvar_many`) are expected
/// to beat the direct per-tau sums, given the direct sums' total number of terms on `n`
/// samples (the cost model of `oavar_many_is_faster`).
pub fn many_is_faster(n: usize, direct_terms: f64) -> bool {
    if n < 1024 {
        return false;
    }
    let nf = n as f64;
    let l2 = nf.log2();
    direct_terms > MANY_COST_PER_N_LOG2SQ * nf * l2 * l2 + 300.0 * nf
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testutil::{cumsum, flicker, phase_from_rate, white};
    use crate::variance::kernels::fastsum::two_sum;

    /// Direct sums of the stencil, each term in double-double (TwoSum and fused
    /// multiply-add products), so the reference is accurate to a few ulps even where the
    /// stencil cancels: for checking [`stencil_sums`] and its bound.
    fn direct_stencil(w: &[f64], c: &[f64], m: usize) -> f64 {
        let k = c.len() - 1;
        let (mut hi, mut lo) = (0.0f64, 0.0f64);
        for i in 0..w.len() - k * m {
            let (mut dh, mut dl) = (0.0f64, 0.0f64);
            for (j, &cj) in c.iter().enumerate() {
                let p = cj * w[i + j * m];
                let pe = cj.mul_add(w[i + j * m], -p);
                let (s, e) = two_sum(dh, p);
                dh = s;
                dl += e + pe;
            }
            let (d, de) = two_sum(dh, dl);
            let sq = d * d;
            let sqe = d.mul_add(d, -sq) + 2.0 * d * de;
            let (s, e) = two_sum(hi, sq);
            hi = s;
            lo += e + sqe;
        }
        hi + lo
    }

    /// MVAR and OHVAR at every factor at once agree with the direct sums, on white,
    /// random-walk and drifting phase.
    #[test]
    fn mvar_and_ohvar_many_match_direct() {
        for (seed, n) in [(1u64, 1500usize), (2, 2501)] {
            let r = white(n, seed);
            let mut drift = phase_from_rate(&r, 1.0);
            for (i, v) in drift.iter_mut().enumerate() {
                *v += 1e3 + 0.3 * i as f64;
            }
            for x in [
                phase_from_rate(&r, 1.0),
                phase_from_rate(&cumsum(&r), 1.0),
                drift,
            ] {
                let ms: Vec<usize> = (1..=n / 2).collect();
                type Many = fn(&[f64], f64, &[usize]) -> Vec<Option<(f64, usize)>>;
                type One = fn(&[f64], f64, usize) -> Option<(f64, usize)>;
                let pairs: [(&str, Many, One); 2] =
                    [("mvar", mvar_many, mvar), ("ohvar", ohvar_many, ohvar)];
                for (name, many, one) in pairs {
                    for (m, got) in ms.iter().zip(many(&x, 0.5, &ms)) {
                        match (got, one(&x, 0.5, *m)) {
                            (Some((g, gt)), Some((w, wt))) => {
                                assert_eq!(gt, wt);
                                assert!(
                                    ((g - w) / w).abs() < crate::prec::FAST_VS_NAIVE_REL,
                                    "{name} m={m}: {g} vs {w}"
                                );
                            }
                            (g, w) => assert_eq!(g.is_none(), w.is_none(), "{name} m={m}"),
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn stencil_sums_match_direct_and_bound_holds() {
        for (seed, n) in [(1u64, 200usize), (2, 517), (3, 1000), (4, 1999)] {
            let r = white(n, seed);
            let x = phase_from_rate(&r, 1.0);
            let rw = phase_from_rate(&cumsum(&r), 1.0);
            for w in [remove_poly(&x, 1), remove_poly(&rw, 1), remove_poly(&r, 0)] {
                for c in [&[1.0, -2.0, 1.0][..], &[-1.0, 3.0, -3.0, 1.0], &[1.0, -1.0]] {
                    let kk = c.len() - 1;
                    let hi = (w.len() - 1) / kk;
                    for lo in [1usize, hi / 3] {
                        let (v, b) = stencil_sums(&w, c, lo.max(1), hi);
                        for m in lo.max(1)..=hi {
                            let d = direct_stencil(&w, c, m);
                            let (vm, bm) = (v[m - lo.max(1)], b[m - lo.max(1)]);
                            // The bound must cover the error (the direct sum's own error is
                            // far below it at these sizes: add a few ulps of d).
                            assert!(
                                (vm - d).abs() <= bm + 1e-13 * d.abs(),
                                "n={n} K={kk} m={m}: {vm} vs {d}, bound {bm}"
                            );
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn remove_poly_removes_polynomials() {
        let n = 101;
        let v: Vec<f64> = (0..n)
            .map(|k| 3.0 - 0.5 * k as f64 + 0.01 * (k * k) as f64)
            .collect();
        assert!(remove_poly(&v, 2).iter().all(|a| a.abs() < 1e-9));
        let l: Vec<f64> = (0..n).map(|k| 1e6 + 7.0 * k as f64).collect();
        assert!(remove_poly(&l, 1).iter().all(|a| a.abs() < 1e-6));
    }

    /// The series of the accuracy tests: white FM, white PM, random walk FM, flicker FM.
    fn kinds(n: usize, seed: u64) -> Vec<(&'static str, Vec<f64>)> {
        let w = white(n, seed);
        let mut wpm = vec![0.0];
        wpm.extend_from_slice(&w);
        vec![
            ("white FM", phase_from_rate(&w, 0.5)),
            ("white PM", wpm),
            ("random walk FM", phase_from_rate(&cumsum(&w), 0.5)),
            ("flicker FM", phase_from_rate(&flicker(n, seed + 50), 0.5)),
        ]
    }

    #[test]
    fn oavar_many_matches_direct() {
        for (seed, n) in [(11u64, 3000usize), (12, 4097), (13, 2501)] {
            for (name, x) in kinds(n, seed) {
                let ms: Vec<usize> = (1..=n / 2).collect();
                let many = oavar_many(&x, 0.5, &ms);
                for (&m, got) in ms.iter().zip(&many) {
                    let (v, t) = got.unwrap();
                    let (vd, td) = oavar(&x, 0.5, m).unwrap();
                    assert_eq!(t, td);
                    let rel = ((v - vd) / vd).abs();
                    assert!(
                        rel <= crate::prec::LONG_SUM_REL,
                        "{name} n={n} m={m}: {v} vs {vd} ({rel:e})"
                    );
                }
                assert!(oavar_many(&x, 0.5, &[0, n / 2 + 1])
                    .iter()
                    .all(Option::is_none));
            }
        }
    }

    /// How many factors of the full grid the expanded sums serve (the rest fall back).
    fn served(x: &[f64], n: usize) -> usize {
        let z = remove_poly(x, 1);
        let (s, b) = stencil_sums(&z, &[1.0, -2.0, 1.0], 1, n / 2);
        s.iter()
            .zip(&b)
            .filter(|(s, b)| **s > 0.0 && **b <= MANY_MAX_REL * **s)
            .count()
    }

    #[test]
    fn guard_falls_back_for_random_walk_fm() {
        let n = 20_000;
        let k = kinds(n, 21);
        let fallbacks = |x: &[f64]| n / 2 - served(x, n);
        // White FM: only the smallest factors (61 here) are summed directly. Random walk
        // FM (phase dominated by low frequencies): the expansion cancels up to m ~ 340.
        let (wfm, rw) = (fallbacks(&k[0].1), fallbacks(&k[2].1));
        assert!(wfm < 200, "white FM falls back at {wfm} factors");
        assert!(rw > 3 * wfm, "random walk FM falls back at {rw} factors");
        let z = remove_poly(&k[2].1, 1);
        let (s, b) = stencil_sums(&z, &[1.0, -2.0, 1.0], 1, 300);
        assert!(
            (0..300).all(|i| b[i] > MANY_MAX_REL * s[i]),
            "m <= 300 must fall back"
        );
        // The results there are the direct sums.
        let x = &k[2].1;
        let ms = [1usize, 10, 100, 1000, 5000, 9999, 10_000];
        for (&m, got) in ms.iter().zip(oavar_many(x, 0.5, &ms)) {
            let (vd, _) = oavar(x, 0.5, m).unwrap();
            assert!(((got.unwrap().0 - vd) / vd).abs() <= crate::prec::LONG_SUM_REL);
            if m <= 100 {
                assert_eq!(got.unwrap().0.to_bits(), vd.to_bits());
            }
        }
    }

    /// The rounding bound is not only valid but not absurdly loose: the measured errors
    /// stay below 1/10 of it (about 1/40 on these series).
    #[test]
    fn bound_is_realistic() {
        for (seed, n) in [(1u64, 3000usize), (2, 8191)] {
            for (name, x) in kinds(n, seed) {
                let z = remove_poly(&x, 1);
                let (v, b) = stencil_sums(&z, &[1.0, -2.0, 1.0], 1, n / 2);
                let mut worst = 0.0f64;
                for m in (1..=n / 2).step_by(7) {
                    let d = direct_stencil(&z, &[1.0, -2.0, 1.0], m);
                    worst = worst.max((v[m - 1] - d).abs() / b[m - 1]);
                }
                assert!(worst < 0.1, "{name} n={n}: max error/bound {worst:.3e}");
            }
        }
    }

    #[test]
    fn thread_count_does_not_change_results() {
        let x = phase_from_rate(&white(6000, 31), 1.0);
        let ms: Vec<usize> = (1..=3000).collect();
        let par = oavar_many(&x, 1.0, &ms);
        let one = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap()
            .install(|| oavar_many(&x, 1.0, &ms));
        for (a, b) in par.iter().zip(&one) {
            assert_eq!(a.unwrap().0.to_bits(), b.unwrap().0.to_bits());
        }
    }

    #[test]
    fn mvar_sums_match_direct() {
        for (name, x) in kinds(3001, 41) {
            let n = x.len() - 1;
            let (lo, hi) = (n / 30, n / 3);
            let [s2, b2, s3, b3] = mvar_sums_many(&x, lo, hi);
            for m in lo..=hi {
                let d2 = direct_stencil(&x, &[1.0, -2.0, 1.0], m);
                let second = |i: usize| x[i + 2 * m] - 2.0 * x[i + m] + x[i];
                let d3: f64 = (0..=n - 3 * m)
                    .map(|j| (j..j + m).map(second).sum::<f64>().powi(2))
                    .sum();
                let i = m - lo;
                assert!(
                    (s2[i] - d2).abs() <= b2[i] + 1e-12 * d2,
                    "{name} m={m} S2 {} vs {d2} (bound {})",
                    s2[i],
                    b2[i]
                );
                assert!(
                    (s3[i] - d3).abs() <= b3[i] + 1e-11 * d3,
                    "{name} m={m} S3 {} vs {d3} (bound {})",
                    s3[i],
                    b3[i]
                );
            }
        }
    }
}
