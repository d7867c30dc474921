//! Equivalent degrees of freedom of the Allan, modified Allan, time and Hadamard
//! variances by the algorithm of C. A. Greenhall and W. J. Riley, "Uncertainty of
//! stability variances based on finite differences", Proc. 35th PTTI Meeting (2003),
//! pp. 267–280 (summarized in NIST SP 1065).
//!
//! Notation of the paper: `alpha` is the noise exponent of the fractional frequency
//! (`S_y(f) ~ f^alpha`, +2 white PM … −4 random run FM); `d` the order of the phase
//! difference (1 first-difference variance, 2 Allan, 3 Hadamard); `m` the averaging
//! factor; `F` the filter factor (`F = 1` for the modified variances, `F = m` for the
//! unmodified ones); `S` the stride factor (`S = 1` non-overlapping, `S = m` fully
//! overlapping); `N` the number of **phase** points. The estimator is the average of
//! `M = 1 + floor(S (N − L) / m)` squared filtered phase values, `L = m/F + m d`
//! (with eq. 13 of the paper, `1/edf = BasicSum / (M s_z(0)^2)` in its simple form).
//! Equation numbers are those of the paper as cited by later implementations (s_w, s_x,
//! s_z: eqs. 7–9; BasicSum: eq. 10; simple edf: eq. 13). The fast form of eq. 10 that
//! case 3 uses and the tabulated binomial coefficients are in `confidence::kernels`.

use super::kernels::{basic_sum_flicker_pm, binom, MAX_J};

/// Calls `$body` with the const `$w` bound to the runtime exponent `$e` of `s_w`
/// (`-4 ..= 2`; anything else gives NaN, as [`sw`] does).
macro_rules! with_sw_exponent {
    ($e:expr, $w:ident => $body:expr) => {
        match $e {
            2 => {
                const $w: i32 = 2;
                $body
            }
            1 => {
                const $w: i32 = 1;
                $body
            }
            0 => {
                const $w: i32 = 0;
                $body
            }
            -1 => {
                const $w: i32 = -1;
                $body
            }
            -2 => {
                const $w: i32 = -2;
                $body
            }
            -3 => {
                const $w: i32 = -3;
                $body
            }
            -4 => {
                const $w: i32 = -4;
                $body
            }
            _ => f64::NAN,
        }
    };
}

/// Generalised autocovariance `s_w(t)` of the power-law model for noise exponent
/// `alpha` (Greenhall & Riley 2003, eq. 7). Sign conventions are irrelevant for the
/// edf: each alpha enters only through ratios of squares.
#[inline(always)]
fn sw(t: f64, alpha: i32) -> f64 {
    let a = t.abs();
    let ln = |p: i32| if a == 0.0 { 0.0 } else { a.powi(p) * a.ln() };
    match alpha {
        2 => -a,
        1 => ln(2),
        0 => a.powi(3),
        -1 => -ln(4),
        -2 => -a.powi(5),
        -3 => ln(6),
        -4 => a.powi(7),
        // alpha + 2 for F = infinity with alpha <= 0 stays in range; anything else
        // is refused by `edf_greenhall` before we get here.
        _ => f64::NAN,
    }
}

/// The filter factor as the paper uses it: a finite F, or F = infinity (the limit of
/// the unmodified variance for large m, eq. 8: `s_x(t) = s_w(t, alpha + 2)`).
#[derive(Debug, Clone, Copy)]
enum Filter {
    Finite(f64),
    Infinite,
}

/// `s_x(t, F, alpha)` (eq. 8): the autocovariance of the phase averaged over `1/F` of
/// tau, `F^2 [2 s_w(t) − s_w(t − 1/F) − s_w(t + 1/F)]` (`s_w(t, alpha + 2)` for
/// `F = infinity`), with the exponent of `s_w` fixed at compile time (`W = alpha + 2` for
/// `F = infinity`, else `alpha`, [`sw_exponent`]), so that `s_w`'s match folds away in
/// the loops of [`basic_sum`].
#[inline(always)]
fn sx_w<const W: i32>(t: f64, f: Filter) -> f64 {
    match f {
        Filter::Infinite => sw(t, W),
        Filter::Finite(f) => {
            let h = 1.0 / f;
            f * f * (2.0 * sw(t, W) - sw(t - h, W) - sw(t + h, W))
        }
    }
}

/// The exponent of `s_w` that [`sx_w`] uses for filter `f` and noise `alpha`.
fn sw_exponent(f: Filter, alpha: i32) -> i32 {
    match f {
        Filter::Infinite => alpha + 2,
        Filter::Finite(_) => alpha,
    }
}

/// `s_z(t, F, alpha, d)` (eq. 9): the autocovariance of the d-th difference of the
/// filtered phase, `sum_{k=-d}^{d} (-1)^k C(2d, d+k) s_x(t + k)`.
fn sz(t: f64, f: Filter, alpha: i32, d: u32) -> f64 {
    with_sw_exponent!(sw_exponent(f, alpha), W => sz_w::<W>(t, f, d))
}

/// [`sz`] for `s_w` exponent `W` (see [`sx_w`]).
#[inline(always)]
fn sz_w<const W: i32>(t: f64, f: Filter, d: u32) -> f64 {
    let di = d as i32;
    // The same products and additions, in the same order, as
    // `(-d..=d).map(|k| (-1)^k C(2d, d+k) s_x(t + k)).sum()` (bit for bit), without the
    // iterator and coefficient arithmetic in the loop.
    let mut acc = -0.0f64;
    for k in -di..=di {
        let c = binom(2 * d, (di + k) as u32);
        let coef = if k % 2 == 0 { c } else { -c };
        acc += coef * sx_w::<W>(t + f64::from(k), f);
    }
    acc
}

/// `BasicSum(J, M, S, F, alpha, d)` (eq. 10):
/// `s_z(0)^2 + (1 − J/M) s_z(J/S)^2 + 2 sum_{j=1}^{J−1} (1 − j/M) s_z(j/S)^2`.
fn basic_sum(j_max: f64, big_m: f64, s: f64, f: Filter, alpha: i32, d: u32) -> f64 {
    with_sw_exponent!(sw_exponent(f, alpha), W => basic_sum_w::<W>(j_max, big_m, s, f, d))
}

/// [`basic_sum`] for `s_w` exponent `W` (see [`sx_w`]).
fn basic_sum_w<const W: i32>(j_max: f64, big_m: f64, s: f64, f: Filter, d: u32) -> f64 {
    let z0 = sz_w::<W>(0.0, f, d);
    let zj = sz_w::<W>(j_max / s, f, d);
    let mut sum = z0 * z0 + (1.0 - j_max / big_m) * zj * zj;
    let jn = j_max as u64;
    for j in 1..jn {
        let j = j as f64;
        let z = sz_w::<W>(j / s, f, d);
        sum += 2.0 * (1.0 - j / big_m) * z * z;
    }
    sum
}

/// Coefficients `(a0, a1)` of `1/edf ≈ (1/r)(a0 − a1/r)` for large J, Table 1 of the
/// paper (modified variances, F = 1), rows alpha = 2 … −4, columns d = 1, 2, 3.
fn table1(alpha: i32, d: u32) -> Option<(f64, f64)> {
    const T: [[Option<(f64, f64)>; 3]; 7] = [
        [
            Some((2.0 / 3.0, 1.0 / 3.0)),
            Some((7.0 / 9.0, 0.5)),
            Some((22.0 / 25.0, 2.0 / 3.0)),
        ],
        [
            Some((0.840, 0.345)),
            Some((0.997, 0.616)),
            Some((1.141, 0.843)),
        ],
        [
            Some((1.079, 0.368)),
            Some((1.033, 0.607)),
            Some((1.184, 0.848)),
        ],
        [None, Some((1.048, 0.534)), Some((1.180, 0.816))],
        [None, Some((1.302, 0.535)), Some((1.175, 0.777))],
        [None, None, Some((1.194, 0.703))],
        [None, None, Some((1.489, 0.702))],
    ];
    T.get((2 - alpha) as usize)?
        .get(d as usize - 1)
        .copied()
        .flatten()
}

/// Table 2 of the paper: as [`table1`] for the unmodified variances (F = m).
fn table2(alpha: i32, d: u32) -> Option<(f64, f64)> {
    const T: [[Option<(f64, f64)>; 3]; 7] = [
        [
            Some((3.0 / 2.0, 1.0 / 2.0)),
            Some((35.0 / 18.0, 1.0)),
            Some((231.0 / 100.0, 3.0 / 2.0)),
        ],
        [
            Some((78.6, 25.2)),
            Some((790.0, 410.0)),
            Some((9950.0, 6520.0)),
        ],
        [
            Some((2.0 / 3.0, 1.0 / 6.0)),
            Some((2.0 / 3.0, 1.0 / 3.0)),
            Some((7.0 / 9.0, 1.0 / 2.0)),
        ],
        [None, Some((0.852, 0.375)), Some((0.997, 0.617))],
        [None, Some((1.079, 0.368)), Some((1.033, 0.607))],
        [None, None, Some((1.053, 0.553))],
        [None, None, Some((1.302, 0.535))],
    ];
    T.get((2 - alpha) as usize)?
        .get(d as usize - 1)
        .copied()
        .flatten()
}

/// Table 3 of the paper: `s_z(0, m, 1, d) ≈ b0 + b1 ln m` for flicker PM, unmodified.
fn table3(d: u32) -> (f64, f64) {
    match d {
        1 => (6.0, 4.0),
        2 => (15.23, 12.0),
        _ => (47.8, 40.0),
    }
}

/// The paper's J_max: above it the sums are replaced by the tables.
const J_MAX: f64 = 100.0;
// The flicker-PM sum's arrays hold J_max terms.
const _: () = assert!(J_MAX as usize == MAX_J);

/// Equivalent degrees of freedom of a variance based on d-th phase differences
/// (Greenhall & Riley 2003: the full edf algorithm built on eqs. 10 and 13, with its
/// Tables 1–3 for J > J_max = 100).
///
/// - `alpha`: frequency noise exponent, −4 ..= 2, with `alpha + 2 d > 1`;
/// - `d`: 1, 2 (Allan family) or 3 (Hadamard family);
/// - `m`: averaging factor;
/// - `modified`: `true` for F = 1 (MVAR, TVAR), `false` for F = m;
/// - `overlapping`: `true` for S = m, `false` for S = 1;
/// - `n_phase`: number of phase points N.
///
/// Returns `None` when the combination is outside the paper's domain (`alpha + 2d <= 1`,
/// d outside 1..=3) or there are not enough data (`N < L`).
///
/// The four cases of the paper: (1) modified, all alpha; (2) unmodified, alpha <= 0;
/// (3) unmodified flicker PM (alpha = 1), with Table 3 for `s_z(0)`; (4) unmodified white
/// PM (alpha = 2), in closed form: the filtered values are correlated only at lags
/// `k S`, `|k| <= d`, with correlation `(−1)^k C(2d, d−k)/C(2d, d)`, so
/// `1/edf = (1/M) [1 + 2 sum_{k=1}^{min(K−1, d)} (1 − k/r) rho_k^2]`, `K = ceil(r)`,
/// which is `(1/M)(a0 − a1/r)` of Table 2 once `K > d`.
pub fn edf_greenhall(
    alpha: i32,
    d: u32,
    m: usize,
    modified: bool,
    overlapping: bool,
    n_phase: usize,
) -> Option<f64> {
    if !(1..=3).contains(&d) || !(-4..=2).contains(&alpha) || alpha + 2 * d as i32 <= 1 || m == 0 {
        return None;
    }
    let mf = m as f64;
    let df = f64::from(d);
    let f = if modified { 1.0 } else { mf };
    let s = if overlapping { mf } else { 1.0 };
    let n = n_phase as f64;
    let l = mf / f + mf * df;
    if n < l {
        return None;
    }
    let big_m = 1.0 + (s * (n - l) / mf).floor();
    let j = big_m.min((df + 1.0) * s);
    let r = big_m / s;
    let inv = if f == 1.0 {
        // Case 1: modified variances (also unmodified with m = 1).
        let fl = Filter::Finite(1.0);
        if j <= J_MAX {
            basic_sum(j, big_m, s, fl, alpha, d) / (big_m * sz(0.0, fl, alpha, d).powi(2))
        } else if r >= df + 1.0 {
            let (a0, a1) = table1(alpha, d)?;
            (a0 - a1 / r) / r
        } else {
            let s2 = J_MAX / r;
            basic_sum(J_MAX, J_MAX, s2, fl, alpha, d) / (J_MAX * sz(0.0, fl, alpha, d).powi(2))
        }
    } else if alpha <= 0 {
        // Case 2: unmodified, white FM and below.
        if j <= J_MAX {
            let fl = if mf * (df + 1.0) <= J_MAX {
                Filter::Finite(mf)
            } else {
                Filter::Infinite
            };
            basic_sum(j, big_m, s, fl, alpha, d) / (big_m * sz(0.0, fl, alpha, d).powi(2))
        } else if r >= df + 1.0 {
            let (a0, a1) = table2(alpha, d)?;
            (a0 - a1 / r) / r
        } else {
            let s2 = J_MAX / r;
            let fl = Filter::Infinite;
            basic_sum(J_MAX, J_MAX, s2, fl, alpha, d) / (J_MAX * sz(0.0, fl, alpha, d).powi(2))
        }
    } else if alpha == 1 {
        // Case 3: unmodified flicker PM.
        let fl = Filter::Finite(mf);
        if j <= J_MAX {
            basic_sum(j, big_m, s, fl, alpha, d) / (big_m * sz(0.0, fl, alpha, d).powi(2))
        } else {
            let (b0, b1) = table3(d);
            let z0 = b0 + b1 * mf.ln();
            if r >= df + 1.0 {
                let (a0, a1) = table2(alpha, d)?;
                (a0 - a1 / r) / (r * z0 * z0)
            } else {
                let s2 = J_MAX / r;
                basic_sum_flicker_pm(J_MAX, s2, d) / (J_MAX * z0 * z0)
            }
        }
    } else {
        // Case 4: unmodified white PM, closed form.
        let k_top = r.ceil() as u32;
        let c0 = binom(2 * d, d);
        let mut acc = 1.0;
        for k in 1..k_top.min(d + 1) {
            let rho = binom(2 * d, d - k) / c0;
            acc += 2.0 * (1.0 - f64::from(k) / r) * rho * rho;
        }
        acc / big_m
    };
    if inv.is_finite() && inv > 0.0 {
        Some(1.0 / inv)
    } else {
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The exact sum for a long overlapping record approaches the tables' asymptote:
    /// checks the transcription of Tables 1 and 2 against the paper's own eq. 10.
    #[test]
    fn tables_match_basic_sum_asymptote() {
        for d in 1..=3u32 {
            for alpha in -4..=2i32 {
                if alpha + 2 * d as i32 <= 1 {
                    continue;
                }
                // Modified: F = 1, S = m = 20, r = M/S large.
                if let Some((a0, a1)) = table1(alpha, d) {
                    let (s, big_m) = (20.0, 20.0 * 400.0);
                    let fl = Filter::Finite(1.0);
                    let j = (f64::from(d) + 1.0) * s;
                    let inv = basic_sum(j, big_m, s, fl, alpha, d)
                        / (big_m * sz(0.0, fl, alpha, d).powi(2));
                    let r = big_m / s;
                    let tab = (a0 - a1 / r) / r;
                    assert!(
                        ((inv - tab) / tab).abs() < 0.02,
                        "table1 alpha={alpha} d={d}: {inv} vs {tab}"
                    );
                }
                // Unmodified, F = infinity (alpha <= 0).
                if alpha <= 0 {
                    if let Some((a0, a1)) = table2(alpha, d) {
                        let (s, big_m) = (20.0, 20.0 * 400.0);
                        let fl = Filter::Infinite;
                        let j = (f64::from(d) + 1.0) * s;
                        let inv = basic_sum(j, big_m, s, fl, alpha, d)
                            / (big_m * sz(0.0, fl, alpha, d).powi(2));
                        let r = big_m / s;
                        let tab = (a0 - a1 / r) / r;
                        assert!(
                            ((inv - tab) / tab).abs() < 0.02,
                            "table2 alpha={alpha} d={d}: {inv} vs {tab}"
                        );
                    }
                }
            }
        }
        // Table 3: s_z(0, m, 1, d) ~ b0 + b1 ln m.
        for d in 1..=3u32 {
            let (b0, b1) = table3(d);
            let m = 1000.0f64;
            let z = sz(0.0, Filter::Finite(m), 1, d).abs();
            let t = b0 + b1 * m.ln();
            assert!(((z - t) / t).abs() < 0.01, "table3 d={d}: {z} vs {t}");
        }
    }

    /// White FM, non-overlapping Allan variance: the edf of M independent-ish
    /// differences is known in closed form (SP 1065 Table 5 for AVAR: for white FM the
    /// first differences of the frequency averages have correlation −1/2 at lag 1).
    #[test]
    fn white_pm_closed_form_matches_basic_sum() {
        // For alpha = 2 and F = m, S = 1 the basic sum must equal the closed form.
        for d in 1..=3u32 {
            for &(m, n) in &[(2usize, 11usize), (4, 40), (3, 1000), (5, 17)] {
                let closed = edf_greenhall(2, d, m, false, false, n);
                let mf = m as f64;
                let l = mf / mf + mf * f64::from(d);
                if (n as f64) < l {
                    continue;
                }
                let big_m = 1.0 + ((n as f64 - l) / mf).floor();
                let j = big_m.min(f64::from(d) + 1.0);
                let fl = Filter::Finite(mf);
                let inv = basic_sum(j, big_m, 1.0, fl, 2, d) / (big_m * sz(0.0, fl, 2, d).powi(2));
                let c = closed.unwrap();
                assert!(
                    ((1.0 / inv - c) / c).abs() < crate::prec::CLOSED_FORM_VS_SUM_REL,
                    "d={d} m={m} n={n}"
                );
            }
        }
    }

    /// Naive reference: the edf of the mean of M squared values of a linear filter of
    /// white samples, straight from the covariance, `edf = M^2 c0^2 / sum_{i,j} c(i-j)^2`
    /// (Gaussian: `Var(z_i^2, z_j^2) = 2 c^2`). `h` is the filter on the white series,
    /// `stride` the step between the M estimates.
    fn naive_edf(h: &[f64], big_m: usize, stride: usize) -> f64 {
        let cov = |k: usize| -> f64 {
            if k >= h.len() {
                return 0.0;
            }
            (0..h.len() - k).map(|t| h[t] * h[t + k]).sum()
        };
        let c0 = cov(0);
        let mut s = 0.0;
        for i in 0..big_m {
            for j in 0..big_m {
                let c = cov(i.abs_diff(j) * stride);
                s += c * c;
            }
        }
        (big_m * big_m) as f64 * c0 * c0 / s
    }

    /// d-th difference with lag m of the phase, as a filter on the phase (white PM) or
    /// on the frequency (white FM, phase = running sum of frequency).
    fn difference_filter(d: u32, m: usize, on_frequency: bool) -> Vec<f64> {
        let mut h = vec![0.0; d as usize * m + 1];
        for k in 0..=d {
            let sign = if (d - k).is_multiple_of(2) { 1.0 } else { -1.0 };
            h[k as usize * m] += sign * binom(d, k);
        }
        if on_frequency {
            // x_t = sum_{s<t} y_s: the filter on y is the running sum of -h from the end.
            let mut g = vec![0.0; d as usize * m];
            let mut acc = 0.0;
            for t in (0..g.len()).rev() {
                acc += h[t + 1];
                g[t] = acc;
            }
            g
        } else {
            h
        }
    }

    #[test]
    fn unmodified_edf_matches_naive_covariance_sum() {
        // White PM (alpha = 2): with F = m the Greenhall model is exactly discrete
        // white phase, and the edf agrees to rounding.
        // White FM (alpha = 0): with F = m the paper's phase is Brownian motion averaged
        // over one sample (s_x has a bump of width 1/m at 0), the naive model a sampled
        // random walk (the running sum of white rate). Observed ratios Greenhall/naive
        // at N = 150: 1.17 at m = 1, 1.01–1.07 non-overlapping m >= 2, 0.88–0.97
        // overlapping. Stable32 follows the paper (its tables match ours to 1e-3), so
        // this is a property of the published algorithm, checked here only loosely.
        let n = 150usize;
        for d in [2u32, 3] {
            for m in [1usize, 2, 3, 5, 8] {
                for overlapping in [false, true] {
                    let l = 1 + m * d as usize;
                    let stride = if overlapping { 1 } else { m };
                    let big_m = 1 + (n - l) / stride;
                    for (alpha, tol) in [(2, crate::prec::CLOSED_FORM_VS_SUM_REL), (0, 0.2)] {
                        let h = difference_filter(d, m, alpha == 0);
                        let naive = naive_edf(&h, big_m, stride);
                        let g = edf_greenhall(alpha, d, m, false, overlapping, n).unwrap();
                        assert!(
                            ((g - naive) / naive).abs() < tol,
                            "alpha={alpha} d={d} m={m} ov={overlapping}: {g} vs {naive}"
                        );
                    }
                }
            }
        }
    }

    /// The general form of eq. 10 for unmodified flicker PM against the sum in 50-digit
    /// arithmetic (the fast form that case 3 uses is checked in `kernels`).
    #[test]
    fn flicker_pm_general_basic_sum_cancels() {
        for (d, s, want) in super::super::kernels::FLICKER_PM_BASIC_SUM_MPMATH {
            // The general form cancels (s_x is a second difference of step 1/S of
            // t^2 ln t): about 1e-12 at S ~ 100, 1e-11 at S ~ 1000, 2e-9 at S = 1e5.
            let general = basic_sum(J_MAX, J_MAX, s, Filter::Finite(s), 1, d);
            let tol = if s < 200.0 { 1e-11 } else { 1e-5 };
            assert!(
                ((general - want) / want).abs() < tol,
                "d={d} S={s}: {general}"
            );
        }
    }

    #[test]
    fn domain() {
        assert!(edf_greenhall(-1, 1, 4, false, true, 100).is_none());
        assert!(edf_greenhall(0, 2, 60, false, true, 100).is_none());
        assert!(edf_greenhall(-2, 2, 1, false, true, 100).is_some());
    }
}
