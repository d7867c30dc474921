//! Flicker (1/f) rate noise as a sum of first-order Gauss–Markov processes.
//!
//! A first-order Gauss–Markov (GM) process of variance `s^2` and correlation time `T`
//! has the one-sided power spectral density `4 s^2 T / (1 + (2 pi f T)^2)`, a Lorentzian
//! with corner `f_c = 1 / (2 pi T)`. Summing GM processes of **equal** variance whose
//! corners are log-spaced with `n` corners per unit of `ln f` gives, between the lowest
//! and the highest corner,
//!
//! `S(f) = sum_i 4 s^2 T_i / (1 + (f / f_i)^2) ≈ n s^2 / f`
//!
//! (replace the sum by `n ∫ d(ln f_i)` and use `∫_0^∞ du / (u^2 + f^2) = pi / (2 f)`).
//! IEEE Std 952 writes bias instability as the two-sided density `B^2 / (2 pi f)`, i.e.
//! the one-sided `h_{-1} / f` with `h_{-1} = B^2 / pi`, whose Allan variance is
//! `2 ln 2 h_{-1} = (2 ln 2 / pi) B^2`. So each pole gets `s^2 = B^2 / (pi n)`.
//!
//! Corners: [`POLES_PER_DECADE`] = 2 per decade (`n = 2 / ln 10`), correlation times
//! `T_i = (sqrt(10) / pi) 10^(i/2) tau0` (1.007, 3.18, 10.07, 31.8, … tau0) up to the
//! first `T_i >= 30 N tau0`. With the exact GM Allan variance (IEEE 952 Table C.1) the
//! equal-variance sum is flat to ±0.03 % (the ripple of two corners per decade) from
//! about `300 tau0` to `N tau0 / 2`.
//!
//! The short-tau end: the rate samples are the poles' values at the sample times, so the
//! fastest poles' spectra fold over at the Nyquist frequency and their discrete Allan
//! variance is not the continuous one. The three fastest poles (T < 16 tau0) therefore
//! get the variances `w_j s^2` with [`FAST_POLE_WEIGHTS`], fitted by least squares so that
//! the exact expected Allan variance of the sampled generator — the discrete AR(1) one of
//! those three plus, for the others, that of the linearly interpolated, decimated poles
//! described below — equals the plateau at m = 1 … 64 (the test re-derives them). That
//! makes the plateau hold from `tau0` on instead of from about `16 tau0`, and needs no
//! pole above the Nyquist frequency.
//!
//! Discretisation: a pole with `T_i < 16 tau0` is the exact AR(1) recursion
//! `v_{k+1} = phi v_k + s sqrt(1 - phi^2) w_k`, `phi = exp(-tau0 / T_i)`, sampled once per
//! rate sample. A slower pole is advanced only every `M_i` samples (`M_i` the largest
//! power of two `<= T_i / (8 tau0)`) by the same exact recursion over `M_i tau0`, and
//! linearly interpolated in between, so it costs one add per sample and one normal
//! draw per `M_i` samples. Linear interpolation multiplies the pole's (aliased)
//! spectrum by `sinc^4(f M_i tau0)`, removing part of its `1/f^2` tail; summed over the
//! poles that is a loss of `1 - kappa(rho)` of the 1/f level, with `rho = M_i tau0 / T_i`
//! in `(1/16, 1/8]`:
//!
//! `kappa(rho) = (2/pi) ∫_0^∞ sinc^4(rho x / 2 pi) sum_k 1 / (1 + (x + 2 pi k / rho)^2) dx`
//!
//! (the pole's share of the 1/f sum, `x = f / f_c`), 2 % to 4 % here. Each decimated pole's
//! variance is raised to `s^2 / kappa(rho)` to make up for it ([`interpolation_kappa`];
//! without it the measured plateau was 2.7 % low). Every pole starts in its stationary
//! distribution, so there is no warm-up transient.
//!
//! Measured (`sim::tests::flicker_plateau_heavy`: 32 seeds of 2^20 samples, overlapping
//! Allan variance over the plateau `(2 ln 2 / pi) B^2`, octaves m = 1 … 4096):
//! 1.014, 0.983, 1.000, 1.006, 1.002, 1.000, 1.004, 1.007, 1.007, 1.005, 0.998, 1.004,
//! 1.000 (statistical 1 sigma 0.03 % at m = 2 to 1.4 % at m = 4096; m = 1 has an edf of
//! about 1), as the exact expectation of the generator predicts (1.014, 0.983, 1.000,
//! 1.006, 1.001, …); beyond m = 4096 within the statistical error (2–15 %).
//!
//! Memory: at most [`MAX_POLES`] poles in a fixed array, independent of N (the number of
//! poles in use grows as `2 log10(30 N) + 1`: 22 for N = 1e9, 43 for the largest u64).

use rand::Rng;
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;

/// Corners per decade of frequency.
pub const POLES_PER_DECADE: f64 = 2.0;

/// Variance factors of the three fastest poles (T = 1.007, 3.18 and 10.07 tau0), which
/// flatten the discrete Allan variance down to `tau0` (see the module docs); the other
/// poles have factor 1.
pub const FAST_POLE_WEIGHTS: [f64; 3] = [1.2958, 1.0880, 1.0059];

/// Capacity of the pole array: enough for any `u64` number of samples.
pub const MAX_POLES: usize = 48;

/// Longest correlation time, as a multiple of the record length `N tau0`.
pub const T_MAX_OVER_RECORD: f64 = 30.0;

/// Ratio of correlation time to update interval above which a pole is decimated.
const DECIMATE_T_OVER_DT: f64 = 8.0;

#[derive(Debug, Clone, Copy, Default)]
struct Pole {
    /// Value at the last update point.
    cur: f64,
    /// Per-sample increment of the linear interpolation.
    slope: f64,
    /// Value at the next update point.
    next: f64,
    /// AR(1) coefficient over one update interval.
    phi: f64,
    /// Innovation standard deviation over one update interval.
    innov: f64,
    /// Samples per update interval (a power of two).
    every: u64,
    /// Samples left until the next update point.
    left: u64,
}

impl Pole {
    /// At an update point: restart exactly from it and draw the next one.
    #[inline]
    fn advance(&mut self, rng: &mut ChaCha8Rng) {
        let v0 = self.next;
        let v1 = self.phi * v0 + self.innov * rng.sample::<f64, _>(StandardNormal);
        self.cur = v0;
        self.next = v1;
        self.slope = (v1 - v0) / self.every as f64;
        self.left = self.every;
    }
}

/// The flicker generator state (fixed size, no heap).
#[derive(Debug, Clone)]
pub(crate) struct Flicker {
    poles: [Pole; MAX_POLES],
    n_poles: usize,
    rng: ChaCha8Rng,
}

/// Correlation times (in units of tau0) of the poles for a record of `n_samples`.
pub(crate) fn pole_times_over_tau0(n_samples: u64) -> impl Iterator<Item = f64> {
    let t_stop = T_MAX_OVER_RECORD * (n_samples.max(1) as f64);
    let r = 10f64.powf(1.0 / POLES_PER_DECADE);
    // The shortest correlation time, in tau0: sqrt(10) / pi.
    let t_min = 10f64.sqrt() / std::f64::consts::PI;
    let mut done = false;
    (0..MAX_POLES).map_while(move |i| {
        if done {
            return None;
        }
        let t = t_min * r.powi(i as i32);
        if t >= t_stop {
            done = true;
        }
        Some(t)
    })
}

/// Variance of each pole for bias instability `b` (in the unit of the rate), before the
/// weights of the fastest poles.
pub(crate) fn pole_variance(b: f64) -> f64 {
    let n = POLES_PER_DECADE / std::f64::consts::LN_10;
    b * b / (std::f64::consts::PI * n)
}

/// The variance factor of pole `i`.
fn pole_weight(i: usize) -> f64 {
    FAST_POLE_WEIGHTS.get(i).copied().unwrap_or(1.0)
}

impl Flicker {
    /// A generator for bias instability `b` (rate unit), `n_samples` samples.
    pub(crate) fn new(b: f64, n_samples: u64, mut rng: ChaCha8Rng) -> Flicker {
        let s = pole_variance(b).sqrt();
        let mut poles = [Pole::default(); MAX_POLES];
        let mut n_poles = 0;
        for (i, t) in pole_times_over_tau0(n_samples).enumerate() {
            let every = if t < 2.0 * DECIMATE_T_OVER_DT {
                1
            } else {
                // Largest power of two <= t / 8.
                let q = (t / DECIMATE_T_OVER_DT).floor() as u64;
                1u64 << (63 - q.max(1).leading_zeros())
            };
            let dt = every as f64 / t;
            let s = if every == 1 {
                s * pole_weight(i).sqrt()
            } else {
                s * (pole_weight(i) / interpolation_kappa(dt)).sqrt()
            };
            let phi = (-dt).exp();
            // 1 - phi^2 without cancellation for slow poles.
            let innov = s * (-(-2.0 * dt).exp_m1()).sqrt();
            let v0 = s * rng.sample::<f64, _>(StandardNormal);
            let v1 = phi * v0 + innov * rng.sample::<f64, _>(StandardNormal);
            poles[i] = Pole {
                cur: v0,
                slope: (v1 - v0) / every as f64,
                next: v1,
                phi,
                innov,
                every,
                left: every,
            };
            n_poles = i + 1;
        }
        Flicker {
            poles,
            n_poles,
            rng,
        }
    }

    /// Number of poles in use.
    pub(crate) fn n_poles(&self) -> usize {
        self.n_poles
    }

    /// Adds the next `out.len()` flicker samples to `out`.
    pub(crate) fn add_to(&mut self, out: &mut [f64]) {
        let rng = &mut self.rng;
        let n = out.len() as u64;
        // The poles with no update point inside this block are linear over it: their
        // sum `a + b j` is added in one pass at the end.
        let (mut a, mut b) = (0.0, 0.0);
        for p in &mut self.poles[..self.n_poles] {
            if p.every > 1 && p.left >= n {
                a += p.cur;
                b += p.slope;
                p.cur += p.slope * n as f64;
                p.left -= n;
                if p.left == 0 {
                    p.advance(rng);
                }
                continue;
            }
            if p.every == 1 {
                // Plain AR(1): `cur` is the current sample, `next` unused.
                let (phi, innov) = (p.phi, p.innov);
                let mut v = p.cur;
                for o in out.iter_mut() {
                    *o += v;
                    v = phi * v + innov * rng.sample::<f64, _>(StandardNormal);
                }
                p.cur = v;
                continue;
            }
            let mut rest = &mut out[..];
            while !rest.is_empty() {
                let take = (p.left.min(rest.len() as u64)) as usize;
                let (head, tail) = rest.split_at_mut(take);
                // cur + slope * j rather than a running sum: no dependency chain, so
                // the loop vectorises.
                let (v, slope) = (p.cur, p.slope);
                for (j, o) in head.iter_mut().enumerate() {
                    *o += v + slope * j as f64;
                }
                p.cur = v + slope * take as f64;
                p.left -= take as u64;
                if p.left == 0 {
                    p.advance(rng);
                }
                rest = tail;
            }
        }
        if a != 0.0 || b != 0.0 {
            for (j, o) in out.iter_mut().enumerate() {
                *o += a + b * j as f64;
            }
        }
    }
}

/// The share `kappa(rho)` of a linearly interpolated Gauss–Markov pole in the 1/f sum,
/// relative to the continuous pole, for an update interval of `rho` correlation times
/// (see the module docs): a least-squares fit `1 - 0.33615 rho + 0.15627 rho^2` to the
/// integral, good to 3e-6 for `rho` in `[1/16, 1/8]` (the test recomputes the integral).
pub fn interpolation_kappa(rho: f64) -> f64 {
    1.0 - 0.336_15 * rho + 0.156_27 * rho * rho
}

/// The Allan variance of a continuous first-order Gauss–Markov process of variance `s2`
/// and correlation time `t`, at averaging time `tau` (same time unit) (IEEE Std 952-1997
/// Table C.1, with `q_c^2 T / 2 = s^2`):
///
/// `sigma^2(tau) = (2 s^2 T / tau) [1 - (T / 2 tau)(3 - 4 e^{-tau/T} + e^{-2 tau/T})]`.
pub fn gauss_markov_avar(s2: f64, t: f64, tau: f64) -> f64 {
    let x = tau / t;
    if x < 1e-3 {
        // Series: 2 s^2 (x/3 - x^2/4 + 7 x^3/60).
        return 2.0 * s2 * (x / 3.0 - x * x / 4.0 + 7.0 * x * x * x / 60.0);
    }
    let e1 = (-x).exp();
    2.0 * s2 / x * (1.0 - (3.0 - 4.0 * e1 + e1 * e1) / (2.0 * x))
}

/// The Allan variance at `tau_s` that the flicker generator's poles give in continuous
/// time (the sum of [`gauss_markov_avar`] over the poles, with their weights), for bias
/// instability `b` and a record of `n_samples` at `tau0_s`. From about `300 tau0` to
/// `N tau0 / 2` it equals `(2 ln 2 / pi) b^2` to within the ripple of the pole spacing;
/// at shorter tau the sampled generator differs from this continuous sum by design (see
/// the module docs).
pub fn flicker_avar_of_poles(b: f64, tau0_s: f64, n_samples: u64, tau_s: f64) -> f64 {
    let s2 = pole_variance(b);
    pole_times_over_tau0(n_samples)
        .enumerate()
        .map(|(i, t)| gauss_markov_avar(s2 * pole_weight(i), t * tau0_s, tau_s))
        .sum()
}

/// The Allan variance at factor `m` of a sampled AR(1) sequence of unit variance whose
/// lag-one correlation is `exp(-1 / t)` (`t` in samples): `(4 V(m) - V(2m)) / (2 m^2)`
/// with `V(m)` the variance of a sum of m consecutive values.
#[cfg(test)]
fn discrete_ar1_avar(m: f64, t: f64) -> f64 {
    let phi = (-1.0 / t).exp();
    let a = -(-1.0 / t).exp_m1();
    let u = -(-m / t).exp_m1();
    let e = 2.0 * m * (1.0 + phi) / a - 2.0 * phi * (2.0 * u + u * u) / (a * a);
    e / (2.0 * m * m)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gm_series_matches_closed_form() {
        for x in [1.1e-3f64, 2e-3, 5e-3] {
            let closed = {
                let e1 = (-x).exp();
                2.0 / x * (1.0 - (3.0 - 4.0 * e1 + e1 * e1) / (2.0 * x))
            };
            let series = 2.0 * (x / 3.0 - x * x / 4.0 + 7.0 * x * x * x / 60.0);
            assert!(
                (closed - series).abs() < crate::prec::GM_SERIES_MEETS_CLOSED_REL * series,
                "{x}"
            );
        }
        // Long tau: white, 2 s^2 T / tau.
        let v = gauss_markov_avar(1.0, 1.0, 1e6);
        assert!((v - 2e-6).abs() < 1e-11);
    }

    #[test]
    fn pole_sum_plateau_is_calibrated() {
        let target = 2.0 * std::f64::consts::LN_2 / std::f64::consts::PI;
        let n = 1u64 << 20;
        for k in 0..40 {
            let tau = 300.0 * 10f64.powf(k as f64 / 10.0);
            if tau > n as f64 / 2.0 {
                break;
            }
            let v = flicker_avar_of_poles(1.0, 1.0, n, tau);
            assert!(
                (v / target - 1.0).abs() < 1.5e-2,
                "tau {tau}: {}",
                v / target
            );
        }
    }

    /// `kappa(rho)` by quadrature on a log grid (the aliasing sum to |k| <= 20).
    fn kappa_by_quadrature(rho: f64) -> f64 {
        let sinc = |u: f64| {
            if u == 0.0 {
                1.0
            } else {
                (std::f64::consts::PI * u).sin() / (std::f64::consts::PI * u)
            }
        };
        let a = rho / (2.0 * std::f64::consts::PI);
        let per_decade = 400.0;
        let (lo, hi) = (-6.0, (2000.0 / rho).log10());
        let steps = ((hi - lo) * per_decade) as usize;
        let mut tot = 1e-6; // ∫_0^1e-6 dx / (1 + x^2)
        for i in 0..steps {
            let x0 = 10f64.powf(lo + i as f64 / per_decade);
            let x1 = 10f64.powf(lo + (i + 1) as f64 / per_decade);
            let x = 0.5 * (x0 + x1);
            let alias: f64 = (-20..=20)
                .map(|k| 1.0 / (1.0 + (x + 2.0 * std::f64::consts::PI * k as f64 / rho).powi(2)))
                .sum();
            tot += sinc(a * x).powi(4) * alias * (x1 - x0);
        }
        2.0 / std::f64::consts::PI * tot
    }

    #[test]
    fn interpolation_kappa_matches_the_integral() {
        for rho in [1.0 / 16.0, 0.09, 1.0 / 8.0] {
            let q = kappa_by_quadrature(rho);
            assert!((interpolation_kappa(rho) - q).abs() < 1e-4, "{rho}: {q}");
        }
    }

    /// The expected overlapping Allan variance at factor `m` of a pole of knot variance 1
    /// and correlation time `t` samples, advanced every `every` samples and linearly
    /// interpolated: the quadratic form of the knots' covariance `phi^|i - j|` with the
    /// coefficients of `S2 - S1` (the sums of the two m-sample windows), averaged over the
    /// windows' `every` start phases.
    fn interpolated_avar(m: usize, t: f64, every: usize) -> f64 {
        let phi = (-(every as f64) / t).exp();
        let mut c = vec![0.0; (2 * m) / every + 3];
        let mut tot = 0.0;
        for r in 0..every {
            c.iter_mut().for_each(|v| *v = 0.0);
            for k in r..r + 2 * m {
                let sign = if k < r + m { -1.0 } else { 1.0 };
                let (j, q) = (k / every, (k % every) as f64 / every as f64);
                c[j] += sign * (1.0 - q);
                c[j + 1] += sign * q;
            }
            let mut qf = 0.0;
            for i in 0..c.len() {
                for j in 0..c.len() {
                    qf += c[i] * c[j] * phi.powi((i as i32 - j as i32).abs());
                }
            }
            tot += qf / (2.0 * (m * m) as f64);
        }
        tot / every as f64
    }

    /// Re-derives [`FAST_POLE_WEIGHTS`]: least squares over m = 1 … 64 of the exact
    /// expected Allan variance of the sampled generator (discrete AR(1) for the three
    /// fastest poles, interpolated decimated poles with their `1 / kappa` for the others;
    /// continuous GM for poles slower than 2e5 samples, whose share is below 1e-5 here),
    /// against the plateau.
    #[test]
    fn fast_pole_weights_flatten_the_short_tau_end() {
        let s2 = pole_variance(1.0);
        let plateau = 2.0 * std::f64::consts::LN_2 / std::f64::consts::PI;
        let times: Vec<f64> = pole_times_over_tau0(1 << 40).collect();
        let ms = [1usize, 2, 3, 4, 6, 8, 12, 16, 24, 32, 48, 64];
        let every = |t: f64| -> usize {
            let q = (t / DECIMATE_T_OVER_DT).floor() as usize;
            1usize << (usize::BITS - 1 - q.leading_zeros())
        };
        let slow = |m: usize| -> f64 {
            times[3..]
                .iter()
                .map(|&t| {
                    let e = every(t);
                    let w = s2 / interpolation_kappa(e as f64 / t);
                    if t < 2e5 {
                        w * interpolated_avar(m, t, e)
                    } else {
                        gauss_markov_avar(w, t, m as f64)
                    }
                })
                .sum()
        };
        let slow_at: Vec<f64> = ms.iter().map(|&m| slow(m)).collect();
        let ms_f: Vec<f64> = ms.iter().map(|&m| m as f64).collect();
        let ms = ms_f;
        let a =
            nalgebra::DMatrix::from_fn(ms.len(), 3, |r, c| s2 * discrete_ar1_avar(ms[r], times[c]));
        let y = nalgebra::DVector::from_fn(ms.len(), |r, _| plateau - slow_at[r]);
        let w = a.clone().svd(true, true).solve(&y, 1e-14).unwrap();
        for j in 0..3 {
            assert!(
                (w[j] - FAST_POLE_WEIGHTS[j]).abs() < 2e-4,
                "weight {j}: {} vs {}",
                w[j],
                FAST_POLE_WEIGHTS[j]
            );
        }
        // The generator with these weights is within 2 % of the plateau from m = 1, and
        // within 1 % from m = 4.
        for (k, &m) in ms.iter().enumerate() {
            let fast: f64 = (0..3)
                .map(|j| FAST_POLE_WEIGHTS[j] * s2 * discrete_ar1_avar(m, times[j]))
                .sum();
            let r = (fast + slow_at[k]) / plateau;
            let tol = if m < 4.0 { 0.02 } else { 0.01 };
            assert!((r - 1.0).abs() < tol, "m = {m}: {r}");
        }
    }

    #[test]
    fn pole_count_is_bounded() {
        assert_eq!(pole_times_over_tau0(1_000_000_000).count(), 22);
        assert!(pole_times_over_tau0(u64::MAX).count() < MAX_POLES);
        assert!(pole_times_over_tau0(1).count() >= 2);
    }
}
