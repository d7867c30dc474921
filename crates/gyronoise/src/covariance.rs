//! Covariance of overlapping Allan variance estimates at different averaging factors,
//! the working covariance of the generalized-least-squares fit ([`crate::model`],
//! `Weighting::Gls`).
//!
//! ## White FM and white PM: exact
//!
//! On `N` rate samples `y_j` (angle points `x_k`, `N + 1` of them) the overlapping Allan
//! variance at factor `m` (NIST SP 1065 eq. 11) is
//!
//! `OAVAR(m) = 1 / (2 m^2 M) sum_{i=0}^{M-1} d_i^2`, `M = N - 2m + 1`,
//!
//! with `d_i = (x_{i+2m} - 2 x_{i+m} + x_i) / tau0` in rate units. For white rate noise
//! `y_j` (variance `s_y`, the a1 term of eq. 1: `s_y = a1 / tau0`) plus white phase noise
//! `e_k` on the angle (in rate units `e_k / tau0` of variance `s_e`, the a2 term:
//! `s_e = a2 / (3 tau0^2)`), `d_i = sum_u h_m(u) y_{i+u} + sum_u g_m(u) e_{i+u}` with the
//! Allan filters `h_m = -1` on `[0, m)`, `+1` on `[m, 2m)` and `g_m = (1, -2, 1)` at
//! `(0, m, 2m)`. The `d_i` are jointly Gaussian, so by the standard result for quadratic
//! forms of a Gaussian vector, `Cov(z'Az, z'Bz) = 2 tr(A S B S)` (e.g. Searle, *Linear
//! Models*, 1971, §2.5; Mathai & Provost, *Quadratic Forms in Random Variables*, 1992,
//! Thm. 3.2b.2), equivalently Isserlis' theorem `Cov(d^2, d'^2) = 2 Cov(d, d')^2`:
//!
//! `Cov(OAVAR(m1), OAVAR(m2)) = 2 / (4 m1^2 m2^2 M1 M2) sum_l c(l) R(l)^2`,
//!
//! where `R(l) = s_y sum_u h_{m1}(u) h_{m2}(u - l) + s_e sum_u g_{m1}(u) g_{m2}(u - l)` is
//! the cross-covariance of the two filtered sequences at lag `l = k - i` and
//! `c(l) = #{(i, k): 0 <= i < M1, 0 <= k < M2, k - i = l}` the number of overlapping
//! index pairs. This is the structure-function covariance of Lesage & Audoin (IEEE
//! Trans. IM 22(2), 1973) and of Greenhall's edf analysis (Greenhall & Riley, PTTI 2003,
//! whose `BasicSum` is the case `m1 = m2`) for two different factors. The white-FM part
//! of `R` is a sum of four box overlaps (piecewise linear in `l`), `c(l)` is piecewise
//! linear, so the sum over its `O(m1 + m2)` lags is evaluated in closed form segment by
//! segment (power sums up to the third), O(1) per pair of points; the white-PM part is
//! non-zero at nine lags at most and summed directly. Checked against the trace formula
//! on explicit matrices and against a Monte Carlo in the tests.
//!
//! ## Other noise types: diagonal
//!
//! For bias instability (flicker FM), rate random walk and ramp the covariance has no
//! such cheap form. Their contribution is added on the diagonal only, from the Greenhall
//! & Riley (2003) edf of the overlapping Allan variance for the term's own noise type
//! (flicker FM, `alpha = -1`, for a0; random walk FM, `alpha = -2`, for a3 and a4):
//! `2 o^2 / edf_o + 4 w o / sqrt(edf_w edf_o)` for other-noise model value `o` and white
//! model value `w` (the second term bounds the white/other cross term of the trace
//! formula by Cauchy–Schwarz). The matrix is a *working* covariance: the GLS estimate
//! stays unbiased for any positive-definite choice; the closer it is to the truth the
//! more efficient the fit. The reported intervals come from the bootstrap
//! ([`crate::uncertainty`]), which does not rely on it.

/// Overlap length of `[a, a + p)` and `[b + l, b + l + q)`.
fn overlap(a: i64, p: i64, b: i64, q: i64, l: i64) -> i64 {
    ((a + p).min(b + l + q) - a.max(b + l)).max(0)
}

/// The Allan filter `h_m` as two signed boxes `(start, length, sign)`.
fn boxes(m: i64) -> [(i64, i64, i64); 2] {
    [(0, m, -1), (m, m, 1)]
}

/// The Allan second-difference taps `g_m` `(position, weight)`.
fn taps(m: i64) -> [(i64, i64); 3] {
    [(0, 1), (m, -2), (2 * m, 1)]
}

/// `sum_u h_{m1}(u) h_{m2}(u - l)`: the white-FM cross-correlation of the Allan filters.
pub fn filter_xcorr_fm(m1: usize, m2: usize, l: i64) -> i64 {
    let (m1, m2) = (m1 as i64, m2 as i64);
    let mut r = 0;
    for (a, p, s1) in boxes(m1) {
        for (b, q, s2) in boxes(m2) {
            r += s1 * s2 * overlap(a, p, b, q, l);
        }
    }
    r
}

/// `sum_u g_{m1}(u) g_{m2}(u - l)`: the white-PM cross-correlation of the taps.
pub fn filter_xcorr_pm(m1: usize, m2: usize, l: i64) -> i64 {
    let mut r = 0;
    for (t1, c1) in taps(m1 as i64) {
        for (t2, c2) in taps(m2 as i64) {
            if t1 - t2 == l {
                r += c1 * c2;
            }
        }
    }
    r
}

/// Number of index pairs `0 <= i < n1`, `0 <= k < n2` with `k - i = l`.
fn pair_count(n1: i64, n2: i64, l: i64) -> i64 {
    (n1.min(n2 - l) - 0i64.max(-l)).max(0)
}

/// `sum_{t=0}^{len-1} (c0 + cs t)(r0 + rs t)^2`.
fn cubic_sum(len: i64, c0: f64, cs: f64, r0: f64, rs: f64) -> f64 {
    let l = len as f64;
    let s0 = l;
    let s1 = l * (l - 1.0) / 2.0;
    let s2 = l * (l - 1.0) * (2.0 * l - 1.0) / 6.0;
    let s3 = s1 * s1;
    c0 * r0 * r0 * s0
        + (2.0 * c0 * r0 * rs + cs * r0 * r0) * s1
        + (c0 * rs * rs + 2.0 * cs * r0 * rs) * s2
        + cs * rs * rs * s3
}

/// `sum_l c(l) Rfm(l)^2` over all lags, in closed form on the segments where both are
/// linear.
fn sum_count_fm2(m1: usize, m2: usize, n1: i64, n2: i64) -> f64 {
    let (i1, i2) = (m1 as i64, m2 as i64);
    let mut bp: Vec<i64> = Vec::with_capacity(24);
    for (a, p, _) in boxes(i1) {
        for (b, q, _) in boxes(i2) {
            bp.extend([a - b - q, a - b, a + p - b - q, a + p - b]);
        }
    }
    // The support of Rfm is (-2 m2, 2 m1); every box breakpoint lies in [-2 m2, 2 m1].
    let (lo, hi) = (-2 * i2, 2 * i1);
    bp.extend([0, n2 - n1, n2, -n1]);
    bp.retain(|&l| l >= lo && l <= hi);
    bp.extend([lo, hi]);
    bp.sort_unstable();
    bp.dedup();
    let mut sum = 0.0;
    for w in bp.windows(2) {
        let (a, b) = (w[0], w[1]);
        let len = b - a;
        let (r0, r1) = (filter_xcorr_fm(m1, m2, a), filter_xcorr_fm(m1, m2, b));
        let (c0, c1) = (pair_count(n1, n2, a), pair_count(n1, n2, b));
        let rs = (r1 - r0) as f64 / len as f64;
        let cs = (c1 - c0) as f64 / len as f64;
        sum += cubic_sum(len, c0 as f64, cs, r0 as f64, rs);
    }
    // The last breakpoint itself (zero at the end of the support, kept for clarity).
    let last = *bp.last().unwrap_or(&0);
    let r = filter_xcorr_fm(m1, m2, last) as f64;
    sum + pair_count(n1, n2, last) as f64 * r * r
}

/// White-noise levels of a working covariance, per rate sample, in the rate unit squared.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WhiteLevels {
    /// Variance of the white rate noise per sample, `a1 / tau0` (white FM).
    pub rate: f64,
    /// Variance of the white angle noise per sample in rate units, `a2 / (3 tau0^2)`
    /// (white PM; quantization).
    pub angle: f64,
}

/// `Cov(OAVAR(m1), OAVAR(m2))` for white rate and white angle noise at `levels`, the
/// estimates having `n1`, `n2` terms (`N - 2m + 1` each on `N` samples). Exact for
/// Gaussian noise (see the module docs); O(1).
pub fn oavar_cov_white(m1: usize, n1: usize, m2: usize, n2: usize, levels: WhiteLevels) -> f64 {
    if m1 == 0 || m2 == 0 || n1 == 0 || n2 == 0 {
        return 0.0;
    }
    let (c1, c2) = (n1 as i64, n2 as i64);
    let (sy, se) = (levels.rate, levels.angle);
    let mut s = sy * sy * sum_count_fm2(m1, m2, c1, c2);
    if se != 0.0 {
        // The white-PM cross-correlation lives on at most nine lags t1 - t2.
        let mut lags: Vec<i64> = Vec::with_capacity(9);
        for (t1, _) in taps(m1 as i64) {
            for (t2, _) in taps(m2 as i64) {
                lags.push(t1 - t2);
            }
        }
        lags.sort_unstable();
        lags.dedup();
        for l in lags {
            let rp = filter_xcorr_pm(m1, m2, l) as f64;
            let rf = filter_xcorr_fm(m1, m2, l) as f64;
            let c = pair_count(c1, c2, l) as f64;
            s += c * (2.0 * sy * se * rf * rp + se * se * rp * rp);
        }
    }
    let (f1, f2) = (m1 as f64, m2 as f64);
    2.0 * s / (4.0 * f1 * f1 * f2 * f2 * n1 as f64 * n2 as f64)
}

mod lagsum;
mod terms;

use crate::error::{Error, Result};
use nalgebra::DMatrix;

/// One term of the noise model, in the series' own rate unit and seconds
/// (`AVAR(tau)` of each as given; see the module docs for the process behind each).
#[non_exhaustive]
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Component {
    /// White rate noise (angle random walk): `AVAR = a1 / tau`.
    White {
        /// `a1` in rate^2 s.
        a1: f64,
    },
    /// White angle noise (white PM; counting error `q^2 / 4` once randomized):
    /// `AVAR = a2 / tau^2`.
    WhiteAngle {
        /// `a2` in rate^2 s^2.
        a2: f64,
    },
    /// Flicker rate noise (bias instability): `AVAR = a0`.
    Flicker {
        /// `a0` in rate^2.
        a0: f64,
    },
    /// Rate random walk: `AVAR = a3 tau`.
    RandomWalk {
        /// `a3` in rate^2 / s.
        a3: f64,
    },
    /// Deterministic rate ramp: `AVAR = a4 tau^2`.
    Ramp {
        /// `a4` in rate^2 / s^2.
        a4: f64,
    },
    /// First-order Gauss–Markov rate noise, `d omega = -omega / T_c dt + q_c dW`
    /// (IEEE Std 952-1997 Annex C):
    /// `AVAR = (q_c T_c)^2 / tau [1 - T_c / (2 tau) (3 - 4 e^{-tau/T_c} + e^{-2 tau/T_c})]`.
    Markov {
        /// `q_c` in rate / sqrt(s).
        q_c: f64,
        /// Correlation time `T_c` in seconds.
        t_c_s: f64,
    },
    /// A sinusoidal rate `Omega_0 sin(2 pi f t + phi)` of fixed unknown phase:
    /// `AVAR = Omega_0^2 (sin^2(pi f tau) / (pi f tau))^2` (averaged over the phase).
    Sinusoid {
        /// `Omega_0` in the rate unit.
        amplitude: f64,
        /// Frequency `f` in Hz.
        f_hz: f64,
    },
}

/// One overlapping-Allan-variance point: the averaging factor `m` (`tau = m tau0`),
/// estimated from all `N - 2m + 1` overlapping second differences of the record.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PointSpec {
    /// Averaging factor.
    pub m: usize,
}

fn bad(name: &str, value: impl std::fmt::Display, reason: &str) -> Error {
    Error::InvalidParameter {
        name: name.to_string(),
        value: value.to_string(),
        reason: reason.to_string(),
    }
}

fn check_coef(name: &str, v: f64) -> Result<()> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(bad(name, v, "must be finite and >= 0"))
    }
}

fn check_tau0(tau0_s: f64) -> Result<()> {
    if tau0_s.is_finite() && tau0_s > 0.0 {
        Ok(())
    } else {
        Err(bad("tau0_s", tau0_s, "must be finite and > 0"))
    }
}

/// The model in per-sample units.
fn model_of(tau0_s: f64, comps: &[Component]) -> Result<terms::Model> {
    let mut md = terms::Model::default();
    for c in comps {
        match *c {
            Component::White { a1 } => {
                check_coef("a1", a1)?;
                md.sy += a1 / tau0_s;
            }
            Component::WhiteAngle { a2 } => {
                check_coef("a2", a2)?;
                md.se += a2 / (3.0 * tau0_s * tau0_s);
            }
            Component::Flicker { a0 } => {
                check_coef("a0", a0)?;
                md.c_fl += a0 / (4.0 * std::f64::consts::LN_2);
            }
            Component::RandomWalk { a3 } => {
                check_coef("a3", a3)?;
                md.c_rw += a3 * tau0_s / 4.0;
            }
            Component::Ramp { a4 } => {
                check_coef("a4", a4)?;
                md.ramp += 2.0 * a4 * tau0_s * tau0_s;
            }
            Component::Markov { q_c, t_c_s } => {
                check_coef("q_c", q_c)?;
                if !(t_c_s.is_finite() && t_c_s > 0.0) {
                    return Err(bad("t_c_s", t_c_s, "must be finite and > 0"));
                }
                if q_c > 0.0 {
                    md.markov.push(terms::Markov {
                        s2: q_c * q_c * t_c_s / 2.0,
                        t: t_c_s / tau0_s,
                    });
                }
            }
            Component::Sinusoid { amplitude, f_hz } => {
                if !amplitude.is_finite() {
                    return Err(bad("amplitude", amplitude, "must be finite"));
                }
                check_coef("f_hz", f_hz)?;
                let nu = 2.0 * std::f64::consts::PI * f_hz * tau0_s;
                // A sinusoid of zero frequency is a constant rate: no Allan variance.
                if amplitude != 0.0 && nu > 0.0 {
                    md.sines.push(terms::Sine {
                        amp: amplitude * amplitude / (2.0 * nu * nu),
                        nu,
                    });
                }
            }
        }
    }
    Ok(md)
}

fn check_points(n_samples: usize, points: &[PointSpec]) -> Result<()> {
    for p in points {
        if p.m == 0 {
            return Err(bad("m", 0, "the averaging factor must be >= 1"));
        }
        if n_samples < 2 * p.m {
            return Err(Error::TooFewSamples {
                what: format!("an overlapping Allan variance at m = {}", p.m),
                needed: 2 * p.m as u64,
                have: n_samples as u64,
            });
        }
    }
    Ok(())
}

/// `Cov(OAVAR(m1), OAVAR(m2))` for one pair of points: the white closed form plus the
/// lag sum of every other term, fast (`naive = false`) or lag by lag.
fn pair_cov(md: &terms::Model, n: usize, m1: usize, m2: usize, naive: bool) -> f64 {
    let (n1, n2) = (n - 2 * m1 + 1, n - 2 * m2 + 1);
    let levels = WhiteLevels {
        rate: md.sy,
        angle: md.se,
    };
    let white = oavar_cov_white(m1, n1, m2, n2, levels);
    if !md.has_other() {
        return white;
    }
    let ps = lagsum::PairSum {
        pair: terms::Pair::new(md, m1, m2),
        n1: n1 as i64,
        n2: n2 as i64,
    };
    let s = if naive { ps.direct() } else { ps.fast() };
    let (f1, f2) = (m1 as f64, m2 as f64);
    white + 2.0 * s / (4.0 * f1 * f1 * f2 * f2 * n1 as f64 * n2 as f64)
}

fn covariance_with(
    n_samples: usize,
    tau0_s: f64,
    points: &[PointSpec],
    comps: &[Component],
    naive: bool,
) -> Result<DMatrix<f64>> {
    check_tau0(tau0_s)?;
    check_points(n_samples, points)?;
    let md = model_of(tau0_s, comps)?;
    let k = points.len();
    let mut c = DMatrix::zeros(k, k);
    for i in 0..k {
        for j in 0..=i {
            let v = pair_cov(&md, n_samples, points[i].m, points[j].m, naive);
            c[(i, j)] = v;
            c[(j, i)] = v;
        }
    }
    Ok(c)
}

/// The covariance matrix of the overlapping Allan variance at `points` on a record of
/// `n_samples` rate samples at interval `tau0_s`, for the noise model `comps` (terms
/// add; the Gaussian ones are independent). In the rate unit to the fourth power.
/// Exact for the model (see the module docs for the processes and the sum's error
/// bound); O(log N) per pair of points.
///
/// # Errors
/// [`Error::InvalidParameter`] for a non-positive `tau0_s`, `m = 0`, a negative or
/// non-finite coefficient; [`Error::TooFewSamples`] for a point with `2m > N`.
pub fn oavar_covariance(
    n_samples: usize,
    tau0_s: f64,
    points: &[PointSpec],
    comps: &[Component],
) -> Result<DMatrix<f64>> {
    covariance_with(n_samples, tau0_s, points, comps, false)
}

/// [`oavar_covariance`] summed lag by lag: the naive O(N) per pair reference the fast
/// path is tested against. For tests and studies only.
///
/// # Errors
/// As [`oavar_covariance`].
pub fn oavar_covariance_naive(
    n_samples: usize,
    tau0_s: f64,
    points: &[PointSpec],
    comps: &[Component],
) -> Result<DMatrix<f64>> {
    covariance_with(n_samples, tau0_s, points, comps, true)
}

/// The expected overlapping Allan variance of one term at factor `m`
/// (`tau = m tau0_s`) for the sampling of the module docs (rate samples are averages
/// over their interval; the angle is their running sum): exact, the closed forms of
/// [`Component`] at `tau = m tau0`; the sinusoid's averaged over its phase.
///
/// # Errors
/// As [`oavar_covariance`] for the arguments.
pub fn oavar_expected(tau0_s: f64, m: usize, comp: &Component) -> Result<f64> {
    check_tau0(tau0_s)?;
    if m == 0 {
        return Err(bad("m", 0, "the averaging factor must be >= 1"));
    }
    model_of(tau0_s, std::slice::from_ref(comp))?;
    let tau = m as f64 * tau0_s;
    Ok(match *comp {
        Component::White { a1 } => a1 / tau,
        Component::WhiteAngle { a2 } => a2 / (tau * tau),
        Component::Flicker { a0 } => a0,
        Component::RandomWalk { a3 } => a3 * tau,
        Component::Ramp { a4 } => a4 * tau * tau,
        Component::Markov { q_c, t_c_s } => {
            let r = tau / t_c_s;
            // 3 - 4 e^{-r} + e^{-2r} = expm1(-2r) - 4 expm1(-r); for small r the bracket
            // is sum_{n>=3} (-1)^(n+1) r^(n-1) (2^n - 4) / (2 n!) = r^2/3 - r^3/4 + ...
            let bracket = if r < 0.1 {
                let mut s = 0.0;
                let mut t = r * r / 6.0; // r^(n-1) / n! at n = 3
                for n in 3..20 {
                    let sign = if n % 2 == 1 { 1.0 } else { -1.0 };
                    s += sign * t * (2f64.powi(n) - 4.0) / 2.0;
                    t *= r / (n + 1) as f64;
                }
                s
            } else {
                1.0 - ((-2.0 * r).exp_m1() - 4.0 * (-r).exp_m1()) / (2.0 * r)
            };
            (q_c * t_c_s).powi(2) / tau * bracket
        }
        Component::Sinusoid { amplitude, f_hz } => {
            let x = std::f64::consts::PI * f_hz * tau;
            if x == 0.0 {
                0.0
            } else {
                let s = x.sin();
                amplitude * amplitude * (s * s / x).powi(2)
            }
        }
    })
}

#[cfg(test)]
mod tests_general;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::variance::oavar;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;
    use rand_distr::{Distribution, StandardNormal};

    /// The OAVAR(m) quadratic form on z = (y_0..y_{N-1}, e_0..e_N) as an explicit matrix.
    fn form(n: usize, m: usize) -> Vec<Vec<f64>> {
        let dim = 2 * n + 1;
        let terms = n - 2 * m + 1;
        let mut a = vec![vec![0.0; dim]; dim];
        for i in 0..terms {
            let mut f = vec![0.0; dim];
            for u in 0..2 * m {
                f[i + u] = if u < m { -1.0 } else { 1.0 };
            }
            f[n + i] += 1.0;
            f[n + i + m] -= 2.0;
            f[n + i + 2 * m] += 1.0;
            for r in 0..dim {
                for c in 0..dim {
                    a[r][c] += f[r] * f[c] / (2.0 * (m * m * terms) as f64);
                }
            }
        }
        a
    }

    /// 2 tr(A S B S) with S diagonal.
    fn trace_cov(a: &[Vec<f64>], b: &[Vec<f64>], s: &[f64]) -> f64 {
        let d = s.len();
        let mut t = 0.0;
        for i in 0..d {
            for j in 0..d {
                t += a[i][j] * s[j] * b[j][i] * s[i];
            }
        }
        2.0 * t
    }

    #[test]
    fn matches_the_trace_formula() {
        let n = 23;
        let (sy, se) = (1.7, 0.6);
        let ms = [1, 2, 3, 5, 8, 11];
        let forms: Vec<_> = ms.iter().map(|&m| form(n, m)).collect();
        for (p, &m1) in ms.iter().enumerate() {
            for (q, &m2) in ms.iter().enumerate() {
                // Both noises, white FM alone and white PM alone.
                for (ry, re) in [(sy, se), (sy, 0.0), (0.0, se)] {
                    let s: Vec<f64> = (0..2 * n + 1)
                        .map(|k| if k < n { ry } else { re })
                        .collect();
                    let exact = trace_cov(&forms[p], &forms[q], &s);
                    let got = oavar_cov_white(
                        m1,
                        n - 2 * m1 + 1,
                        m2,
                        n - 2 * m2 + 1,
                        WhiteLevels {
                            rate: ry,
                            angle: re,
                        },
                    );
                    assert!(
                        (got - exact).abs() <= 1e-12 * exact.abs().max(1e-300),
                        "m {m1},{m2} levels {ry},{re}: {got} vs {exact}"
                    );
                }
            }
        }
    }

    /// Large factors and long records: the closed form against the direct lag sum.
    #[test]
    fn closed_form_matches_the_direct_lag_sum() {
        let n = 100_003usize;
        for (m1, m2) in [
            (1, 1),
            (1, 4096),
            (3000, 4096),
            (12_345, 777),
            (25_000, 25_000),
        ] {
            let (c1, c2) = ((n - 2 * m1 + 1) as i64, (n - 2 * m2 + 1) as i64);
            let mut direct = 0.0;
            for l in -2 * m2 as i64..=2 * m1 as i64 {
                let r = filter_xcorr_fm(m1, m2, l) as f64;
                direct += pair_count(c1, c2, l) as f64 * r * r;
            }
            let closed = sum_count_fm2(m1, m2, c1, c2);
            assert!(
                (closed - direct).abs() <= 1e-10 * direct,
                "{m1},{m2}: {closed} vs {direct}"
            );
        }
    }

    /// Monte Carlo: the sample covariance of OAVAR at m = 1, 2, 4 over seeded records of
    /// white FM plus white PM agrees with the formula.
    #[test]
    fn matches_monte_carlo() {
        let (n, reps) = (200, 4000);
        let levels = WhiteLevels {
            rate: 1.0,
            angle: 0.3,
        };
        let ms = [1usize, 2, 4];
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let mut vals = vec![[0.0; 3]; reps];
        for v in vals.iter_mut() {
            let mut x = vec![0.0; n + 1];
            let mut acc = 0.0;
            for k in 0..=n {
                let e: f64 = StandardNormal.sample(&mut rng);
                x[k] = acc + levels.angle.sqrt() * e;
                if k < n {
                    let y: f64 = StandardNormal.sample(&mut rng);
                    acc += levels.rate.sqrt() * y;
                }
            }
            for (j, &m) in ms.iter().enumerate() {
                v[j] = oavar(&x, 1.0, m).unwrap().0;
            }
        }
        for p in 0..3 {
            for q in 0..3 {
                let mp = vals.iter().map(|v| v[p]).sum::<f64>() / reps as f64;
                let mq = vals.iter().map(|v| v[q]).sum::<f64>() / reps as f64;
                let c =
                    vals.iter().map(|v| (v[p] - mp) * (v[q] - mq)).sum::<f64>() / (reps - 1) as f64;
                let (m1, m2) = (ms[p], ms[q]);
                let f = oavar_cov_white(m1, n - 2 * m1 + 1, m2, n - 2 * m2 + 1, levels);
                // The sample covariance of 4000 replicates is known to a few per cent.
                assert!(
                    (c / f - 1.0).abs() < 0.12,
                    "m {m1},{m2}: MC {c}, formula {f}"
                );
            }
        }
    }
}
