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
//! ## Every term: [`oavar_covariance`]
//!
//! The same identity holds for any Gaussian noise and, with cross terms, for a
//! deterministic part. [`oavar_covariance`] evaluates it for the terms of
//! [`Component`] (white FM, white PM, flicker FM, random walk FM, first-order
//! Gauss–Markov, sinusoid, ramp — IEEE Std 952-1997 Annex C / IEEE Std 647-2006
//! Annex J), added independently; it reduces to [`oavar_cov_white`] bit for bit when
//! only the two white terms are present. (`crate::model`'s working covariance still
//! adds its own diagonal approximation for the other terms; the fit layer replaces it
//! with this function.)
//!
//! **Sampling.** A rate sample is the average of the rate over its interval `tau0` and
//! the angle is their running sum (an integrating gyro; the project's simulator, see
//! [`crate::sim`]). Then `d_i` depends only on the angle at the sample times, every
//! closed form of [`Component`] holds exactly at `tau = m tau0` ([`oavar_expected`]),
//! and the covariance below is exact for the discrete record, with no
//! continuous-time approximation. Where a sensor point-samples its rate instead, the
//! Allan variance differs at `tau ~ tau0`: a Gauss–Markov rate sampled as the AR(1)
//! `y_{k+1} = phi y_k + w_k` (variance `s2`) has `AVAR(tau0) = s2 (1 - phi)`, not the
//! integrated process's closed form, which is smaller at `tau0 ~ T_c`; a point-sampled
//! sinusoid lacks the factor `sinc^2(pi f tau0)` of the averaged one; the two agree
//! once `tau >> tau0` and `T_c >> tau0`. The simulator's flicker (a sum of Gauss–Markov
//! poles, [`crate::sim`]) matches the plateau `a0` to 1.5 % at its ends.
//!
//! **The terms as covariances of the angle.** With `X_k = theta(k tau0) / tau0` (the
//! running sum of the rate), `d_i = X_{i+2m} - 2 X_{i+m} + X_i`: taps `(1, -2, 1)` at
//! `(0, m, 2m)`, of zero sum and zero first moment. So
//!
//! `R(l) = Cov(d_i(m1), d_{i+l}(m2)) = sum_{s,t} w1_s w2_t G(l + t - s)`,
//!
//! a nine-term combination of the angle's *generalized covariance* `G` (Matheron,
//! Adv. Appl. Prob. 5, 1973: any `G` with `Var(sum w_k X_k) = sum w_j w_k G(j - k)` for
//! such taps; `G` is fixed up to an even polynomial of degree 2, which the taps
//! annihilate together with every polynomial of degree 3 in the lag). In sample units:
//!
//! | term | `G(k)` | from |
//! |---|---|---|
//! | white FM `a1` | `-(a1/tau0) abs(k) / 2` | random-walk angle |
//! | white PM `a2` | `a2/(3 tau0^2) delta_k` | independent angle errors |
//! | random walk FM `a3` | `(a3 tau0 / 4) abs(k)^3` | integrated Brownian rate, `K^2 = 3 a3` |
//! | flicker FM `a0` | `a0/(4 ln 2) k^2 ln abs(k)` | angle spectrum `~ f^-3`; `-8 G(m) + 2 G(2m) = 8 m^2 C ln 2` gives `AVAR = a0` at every `m` |
//! | Gauss–Markov `q_c, T_c` | `s2 (-T abs(k) + T^2 (1 - e^{-abs(k)/T}))`, `s2 = q_c^2 T_c / 2`, `T = T_c/tau0` | structure function of the integrated Ornstein–Uhlenbeck rate |
//! | sinusoid `Omega_0, f` | `Omega_0^2/(2 nu^2) cos(nu k)`, `nu = 2 pi f tau0` | phase average, see below |
//!
//! Each reproduces its [`Component`] closed form through `AVAR(m) = R(0)/(2 m^2)`
//! (tested). **Flicker** is the exact `1/f` process rather than the simulator's sum of
//! Gauss–Markov poles: it is what the fitted `a0` means (a plateau at every `tau`), it
//! needs no pole layout tied to `N` and `tau0`, and its `R` has the closed form above;
//! records drawn from it exactly (Cholesky of the rate's first differences) confirm it
//! in the tests.
//!
//! **Deterministic parts.** With `d_i = n_i + s_i` (`s_i` deterministic),
//! `Cov(sum (n + s)^2, sum (n' + s')^2) = sum_{i,k} [2 R(k-i)^2 + 4 s_i s'_k R(k-i)]`. A
//! ramp has `s_i = slope m^2 tau0` for every `i` (`a4 = slope^2 / 2`). A sinusoid of fixed
//! unknown phase is deterministic: its own square has no variance, and averaging the
//! cross term over the phase turns `s_i s'_k` into the random-phase covariance
//! `R_s(k - i) = 16 A sin^2(nu m1/2) sin^2(nu m2/2) cos(nu (k - i + m2 - m1))`. Treating
//! the sinusoid as a Gaussian random-phase process instead would add `2 sum c R_s^2`, a
//! variance that does not fall with `N` (a record's sinusoid power does not fluctuate
//! like noise power), so it would be wrong by a term that dominates long records. The
//! covariance returned is the phase average of the covariance given the phase; given the
//! phase, the OAVAR's mean also moves by the sinusoid's `O(1 / (M sin nu))` end effect,
//! which is not a variance and is not included (the tests remove it record by record).
//!
//! So `Cov(OAVAR(m1), OAVAR(m2)) = 2 / (4 m1^2 m2^2 M1 M2) sum_l c(l) [R(l)^2 +
//! 2 R(l) R_det(l)]` with `R` the sum over the Gaussian terms and `R_det` the ramp's
//! `d(m1) d(m2)` plus each sinusoid's `R_s`.
//!
//! **Evaluating `R` without cancellation.** At a lag `x0` far from the taps the nine
//! values of `G` are huge and nearly cancel (`k^2 ln k` at `k = 1e7` against a result
//! of order `m^4 / k^2`). `R` is computed as the outer second difference (factor
//! `max(m1, m2)`) of the inner centred one (factor `min`), each in a form exact for its
//! regime: random walk `6 a^2 abs(x)` and zero once all nine lags share a sign; Markov
//! `-T^2 e^{-(abs(x) - a)/T} (1 - e^{-a/T})^2` in a product form, with the even
//! quadratic removed from `G` so that `T >> m` loses nothing; flicker
//! `2 a^2 ln abs(x) + 3 a^2 + x^2 psi(a/x)` with `psi` by its series
//! `-2 sum_{k>=2} u^{2k} / (k (2k-1)(2k-2))`, and the outer log part as
//! `2 a^2 ln1p(-(b/x0)^2)`; the sinusoid in closed form.
//!
//! **The lag sum in O(log N).** `c(l)` is piecewise linear (kinks at `0`, `M2 - M1`, ends
//! `-(M1 - 1)`, `M2 - 1`) and `R` is analytic between its nine kinks `l + t - s = 0`. On
//! each stretch between consecutive kinks the sum is: the 16 lags next to each end
//! directly; the rest by the Euler–Maclaurin formula (Abramowitz & Stegun 23.1.30) up to
//! the third-derivative term, with the integral by composite 12-point Gauss–Legendre on
//! panels graded so that each panel's centre is three half-widths from the nearest kink
//! (error below `(3 + sqrt 8)^-24`, 4e-19, relative to the panel), and the end
//! derivatives by five-point differences. The first neglected Euler–Maclaurin term is
//! the fifth derivative over 30240 at 16 lags from a kink, for the log kinks of flicker
//! about `1e-9` of the adjacent terms, far below the sum. A sinusoid's cross term
//! `sum g(l) cos(nu l)` with a period under 64 samples, or over more than 200 quarter
//! periods, is summed by repeated summation by parts,
//! `sum_{l>=a} g(l) z^l = z^a/(1-z) sum_k (z/(1-z))^k Delta^k g(a)` (exact for the
//! polynomial `g` of white FM and random walk; asymptotic, truncated at its smallest
//! term, for flicker and Markov), after summing directly or by panels the
//! `20 / abs(1 - z)` lags next to each kink. So a pair of points costs a few thousand
//! evaluations of `R` whatever `N` and `m` are. The test
//! `fast_sum_matches_the_direct_lag_sum` holds the fast sum to `1e-9` of
//! `sqrt(C_ii C_jj)` against the lag-by-lag sum ([`oavar_covariance_naive`]) over
//! factors 1 to `N/2` for every term and mix; measured agreement and timings are in
//! `docs/covariance.md`.
//!
//! **Validation.** `tests/covariance_mc.rs` simulates each term alone and four mixes
//! exactly (independently of this code) and compares the sample covariance of the
//! OAVAR octaves with the formula within 4.5 Monte Carlo standard errors, and the means
//! with [`oavar_expected`].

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

fn bad(name: &'static str, value: impl std::fmt::Display, reason: &str) -> Error {
    Error::invalid(name, value, reason)
}

fn check_coef(name: &'static str, v: f64) -> Result<()> {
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
                        (got - exact).abs() <= crate::prec::EXACT_F64_REL * exact.abs().max(1e-300),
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
                (closed - direct).abs() <= crate::prec::LONG_SUM_REL * direct,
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
