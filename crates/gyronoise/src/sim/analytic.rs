//! Analytic Allan variances of the simulator's sensor-like components and output stages
//! (see [`super::sensor`]), rate in deg/h, averaging time `tau` in seconds unless named.
//!
//! - [`WhiteChain`]: white rate noise through the output filters (one-pole low-pass,
//!   moving average, decimation), exact at every `tau = m tau0` from the output's
//!   autocovariance;
//! - [`lsb_avar`]: the rounding to an LSB step, white with `q^2 / 12` per sample once the
//!   noise spans several steps;
//! - [`spikes_avar`]: spikes, white with `p s^2` per sample;
//! - [`markov_avar`] and [`sine_avar`], the Gauss–Markov and sinusoid closed forms of
//!   IEEE Std 952-1997 Annex C. **These two are duplicates by design** of the forms the
//!   fit's noise model owns; they are here so that the simulator can be checked on its
//!   own, and are to be unified with the model's when both exist.

use crate::units::S_PER_H;
use std::f64::consts::PI;

/// The Allan variance at factor `m` of a stationary sequence with autocovariance
/// `r(k)` (lag in samples): half the variance of the difference of two adjacent means of
/// `m` samples, `(1 / 2 m^2) sum_d w(d) r(|d|)` with `w` the autocorrelation of the
/// kernel `(1, ..., 1, -1, ..., -1)`: `w(0) = 2m`, `w(d) = 2m - 3|d|` for `|d| <= m`,
/// `w(d) = -(2m - |d|)` for `m < |d| < 2m`. Costs `2m` evaluations of `r`.
pub fn avar_of_autocov(m: u64, r: impl Fn(u64) -> f64) -> f64 {
    assert!(m >= 1, "the averaging factor m is at least 1");
    let mf = m as f64;
    let mut s = 2.0 * mf * r(0);
    for d in 1..=m {
        s += 2.0 * (2.0 * mf - 3.0 * d as f64) * r(d);
    }
    for d in m + 1..2 * m {
        s -= 2.0 * (2.0 * mf - d as f64) * r(d);
    }
    s / (2.0 * mf * mf)
}

/// White rate noise of ARW coefficient N through the output stages: the one-pole
/// low-pass of time constant `T_c` (pole `a = exp(-h / T_c)`, unit DC gain), the mean of
/// `taps` internal samples, every `decimation`-th internal sample kept, `h = tau0 /
/// decimation`. The output is a stationary sequence whose autocovariance follows from
/// the filters' (the low-pass's output is AR(1) with variance `sigma^2 (1 - a) / (1 +
/// a)`, `sigma^2 = N^2 / h`, and autocovariance `var a^|l|`; the moving average's is
/// its sum over the kernel's lags); the Allan variance is then [`avar_of_autocov`],
/// exact.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WhiteChain {
    /// N, deg/sqrt(h).
    pub arw_deg_per_sqrt_h: f64,
    /// The output interval, s.
    pub tau0_s: f64,
    /// The low-pass time constant, s (`None`: no low-pass).
    pub lowpass_tc_s: Option<f64>,
    /// Moving-average taps (1: none).
    pub taps: u32,
    /// Decimation factor (1: none).
    pub decimation: u32,
}

impl WhiteChain {
    fn h_s(&self) -> f64 {
        self.tau0_s / self.decimation as f64
    }

    /// The low-pass output's autocovariance at internal lag `l`, (deg/h)^2.
    fn lowpass_autocov(&self, l: u64) -> f64 {
        let h = self.h_s();
        let sigma2 = self.arw_deg_per_sqrt_h.powi(2) / (h / S_PER_H);
        match self.lowpass_tc_s {
            None => {
                if l == 0 {
                    sigma2
                } else {
                    0.0
                }
            }
            Some(tc) => {
                let a = (-h / tc).exp();
                // (1 - a) / (1 + a) without cancelling for a near 1.
                let one_minus_a = -(-h / tc).exp_m1();
                sigma2 * one_minus_a / (1.0 + a) * a.powf(l as f64)
            }
        }
    }

    /// The moving average's output autocovariance at internal lag `l`.
    fn internal_autocov(&self, l: u64) -> f64 {
        let n = self.taps as i64;
        if n == 1 {
            return self.lowpass_autocov(l);
        }
        let l = l as i64;
        let mut s = 0.0;
        for d in -(n - 1)..n {
            s += (n - d.abs()) as f64 * self.lowpass_autocov((l + d).unsigned_abs());
        }
        s / (n * n) as f64
    }

    /// The output's autocovariance at lag `k` output samples, (deg/h)^2.
    pub fn autocov(&self, k: u64) -> f64 {
        self.internal_autocov(k * self.decimation as u64)
    }

    /// The Allan variance at `tau = m tau0`, (deg/h)^2.
    pub fn avar(&self, m: u64) -> f64 {
        avar_of_autocov(m, |k| self.autocov(k))
    }
}

/// The Allan variance of the rounding to an LSB step `q` (deg/h) at `tau`, `(q^2 / 12)
/// tau0 / tau`: the rounding error is independent and uniform once the noise spans
/// several steps (its departure from uniform falls as `exp(-2 pi^2 sigma^2 / q^2)`, the
/// same law as the counting readout's, see the module docs of [`super`]).
pub fn lsb_avar(lsb_deg_per_h: f64, tau0_s: f64, tau_s: f64) -> f64 {
    lsb_deg_per_h * lsb_deg_per_h / 12.0 * tau0_s / tau_s
}

/// The Allan variance of spikes of size `s` (deg/h, either sign equally likely) with
/// probability `p` per sample, at `tau`: independent, mean zero, variance `p s^2`, so
/// white: `p s^2 tau0 / tau`.
pub fn spikes_avar(size_deg_per_h: f64, probability: f64, tau0_s: f64, tau_s: f64) -> f64 {
    probability * size_deg_per_h * size_deg_per_h * tau0_s / tau_s
}

/// **Duplicate of the fit model's Gauss–Markov term, to unify.** The Allan variance of
/// a first-order Gauss–Markov rate of amplitude `q_c` (deg/h/sqrt(h)) and correlation
/// time `T_c` (s) at `tau` (s), for means over `tau` of the continuous process (IEEE Std
/// 952-1997, Annex C, Table C.1):
///
/// `sigma^2(tau) = ((q_c T_c)^2 / tau) [1 - (T_c / 2 tau)(3 - 4 e^{-tau/T_c} + e^{-2 tau/T_c})]`,
///
/// which is [`super::flicker::gauss_markov_avar`] with the variance `q_c^2 T_c / 2`.
pub fn markov_avar(qc_deg_per_h_per_sqrt_h: f64, tc_s: f64, tau_s: f64) -> f64 {
    let t_h = tc_s / S_PER_H;
    let s2 = qc_deg_per_h_per_sqrt_h.powi(2) * t_h / 2.0;
    super::flicker::gauss_markov_avar(s2, t_h, tau_s / S_PER_H)
}

/// **Duplicate of the fit model's sinusoid term, to unify.** The Allan variance of a
/// sinusoidal rate of amplitude `Omega_0` (deg/h) and frequency `f` (Hz) at `tau` (s),
/// averaged over the phase (IEEE Std 952-1997, Annex C):
/// `Omega_0^2 (sin^2(pi f tau) / (pi f tau))^2`.
pub fn sine_avar(amplitude_deg_per_h: f64, frequency_hz: f64, tau_s: f64) -> f64 {
    let u = PI * frequency_hz * tau_s;
    if u == 0.0 {
        return 0.0;
    }
    let s = u.sin();
    amplitude_deg_per_h.powi(2) * (s * s / u).powi(2)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The kernel sum against the direct definition on a short AR(1) autocovariance.
    #[test]
    fn kernel_sum_matches_the_two_means_definition() {
        let r = |k: u64| 0.7f64.powi(k as i32);
        for m in [1u64, 2, 3, 7] {
            // Var(mean1 - mean2) / 2 from the double sums.
            let mut v = 0.0;
            let g = |i: u64| if i < m { 1.0 } else { -1.0 };
            for i in 0..2 * m {
                for j in 0..2 * m {
                    v += g(i) * g(j) * r(i.abs_diff(j));
                }
            }
            let want = v / (2.0 * (m * m) as f64);
            let got = avar_of_autocov(m, r);
            assert!(
                (got - want).abs() < crate::prec::KERNEL_VS_DOUBLE_SUM_REL * want.abs().max(1.0),
                "{m}"
            );
        }
    }

    /// White noise: N^2 / tau at every m; the low-pass and a boxcar of D with decimation
    /// by D keep it at long tau.
    #[test]
    fn white_chain_limits() {
        let n = 0.3;
        let plain = WhiteChain {
            arw_deg_per_sqrt_h: n,
            tau0_s: 0.01,
            lowpass_tc_s: None,
            taps: 1,
            decimation: 1,
        };
        for m in [1u64, 2, 10] {
            let want = n * n / (m as f64 * 0.01 / S_PER_H);
            assert!((plain.avar(m) / want - 1.0).abs() < crate::prec::EXACT_F64_REL);
        }
        // Boxcar of D over D internal samples, decimated by D: white at tau0 again.
        let boxcar = WhiteChain {
            taps: 4,
            decimation: 4,
            ..plain
        };
        for m in [1u64, 3, 8] {
            assert!((boxcar.avar(m) / plain.avar(m) - 1.0).abs() < crate::prec::EXACT_F64_REL);
        }
        let lp = WhiteChain {
            lowpass_tc_s: Some(0.05),
            ..plain
        };
        // At tau0 the filter removes most of the variance; at 200 T_c the level is back
        // to N^2 / tau within the (3 T_c / 2 tau) correction of Annex C.
        assert!(lp.avar(1) < 0.2 * plain.avar(1));
        let r = lp.avar(1000) / plain.avar(1000);
        assert!((r - 1.0).abs() < 2.0 * 1.5 * 0.05 / 10.0, "{r}");
    }

    /// A slow low-pass on white noise is the Gauss–Markov process of Annex C with
    /// `q_c T_c = N`: the exact discrete curve meets the continuous closed form.
    #[test]
    fn slow_lowpass_is_annex_c_markov_with_qc_tc_equal_n() {
        let n = 0.3;
        let tau0 = 0.01;
        let tc = 2.0; // 200 samples
        let chain = WhiteChain {
            arw_deg_per_sqrt_h: n,
            tau0_s: tau0,
            lowpass_tc_s: Some(tc),
            taps: 1,
            decimation: 1,
        };
        let qc = n / (tc / S_PER_H);
        for m in [16u64, 64, 256, 1024, 4096] {
            let tau = m as f64 * tau0;
            let exact = chain.avar(m);
            let annex = markov_avar(qc, tc, tau);
            // The sampled filter differs from the continuous one by O(h / T_c).
            assert!(
                (exact / annex - 1.0).abs() < 3.0 * tau0 / tc,
                "m = {m}: {exact} vs {annex}"
            );
        }
    }

    #[test]
    fn markov_limits() {
        // tau << T_c: q_c^2 tau / 3 (a rate random walk); tau >> T_c: (q_c T_c)^2 / tau.
        let (qc, tc) = (20.0, 100.0);
        let short = markov_avar(qc, tc, 0.01);
        let want = qc * qc * (0.01 / S_PER_H) / 3.0;
        assert!((short / want - 1.0).abs() < 1e-4);
        let long = markov_avar(qc, tc, 1e6);
        let want = (qc * tc / S_PER_H).powi(2) / (1e6 / S_PER_H);
        assert!((long / want - 1.0).abs() < 2e-4);
    }

    #[test]
    fn sine_zeros_at_whole_periods() {
        assert!(sine_avar(1.0, 0.5, 2.0) < 1e-30);
        // Maximum where tan(u) = 2u, tau = 0.371 / f: the deviation is 0.7246 Omega_0.
        let peak = (1..1000)
            .map(|j| sine_avar(1.0, 1.0, j as f64 * 1e-3))
            .fold(0.0, f64::max);
        assert!(
            (peak.sqrt() - 0.7246).abs() < crate::prec::SINE_PEAK_ABS,
            "{peak}"
        );
    }
}
