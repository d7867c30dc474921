//! The terms of the noise model and the one place where a coefficient of eq. 1 becomes
//! an IEEE noise term and back (IEEE Std 952-1997 Annex C, Table C.1; IEEE Std 647-2006
//! Annex C): [`Term`] for the five power-law terms, [`Markov`] and [`Sinusoid`] for the
//! exponentially correlated and periodic terms, and [`NoiseModel`], the whole model with
//! its Allan variance.
//!
//! Units: rate in the series' unit (deg/h for gyros), **tau in hours** in the
//! coefficients of eq. 1, seconds in the arguments of [`NoiseModel::avar`].

use super::{Coefficient, NoiseTerm, NoiseTerms};
use serde::{Deserialize, Serialize};
use std::f64::consts::{LN_2, PI};

/// Seconds per hour, for tau in the model.
const S_PER_H: f64 = crate::units::S_PER_H;

/// One power-law term of eq. 1, `a_k tau^p`, in index order a0..a4.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub enum Term {
    /// a0, flicker rate noise: bias instability B.
    BiasInstability,
    /// a1, white rate noise: angle random walk N.
    AngleRandomWalk,
    /// a2, white angle noise: quantization Q.
    Quantization,
    /// a3, random walk of the rate: rate random walk K.
    RateRandomWalk,
    /// a4, rate ramp R.
    RateRamp,
}

impl Term {
    /// The five terms in index order a0..a4.
    pub const ALL: [Term; 5] = [
        Term::BiasInstability,
        Term::AngleRandomWalk,
        Term::Quantization,
        Term::RateRandomWalk,
        Term::RateRamp,
    ];

    /// The five terms in the order the tables and JSON documents list the IEEE terms:
    /// N, B, Q, K, R.
    pub const IEEE_ORDER: [Term; 5] = [
        Term::AngleRandomWalk,
        Term::BiasInstability,
        Term::Quantization,
        Term::RateRandomWalk,
        Term::RateRamp,
    ];

    /// The term of coefficient `a<j>`.
    ///
    /// # Panics
    /// For `j > 4`.
    pub fn from_index(j: usize) -> Term {
        Term::ALL[j]
    }

    /// The index of its coefficient (0 for a0 ... 4 for a4).
    pub fn index(self) -> usize {
        self as usize
    }

    /// The coefficient's name, `a0` .. `a4`.
    pub fn coefficient_name(self) -> &'static str {
        ["a0", "a1", "a2", "a3", "a4"][self.index()]
    }

    /// The power of tau (in hours) the coefficient multiplies.
    pub fn power(self) -> i32 {
        [0, -1, -2, 1, 2][self.index()]
    }

    /// The coefficient's unit (rate in deg/h, tau in h).
    pub fn coefficient_unit(self) -> &'static str {
        [
            "(deg/h)^2",
            "deg^2/h",
            "deg^2",
            "(deg/h)^2/h",
            "(deg/h)^2/h^2",
        ][self.index()]
    }

    /// The coefficient's unit for a rate in `rate_unit` (tau in h): [`Term::coefficient_unit`]
    /// for deg/h, `(m/s^2)^2 h` for an accelerometer's a1.
    pub fn coefficient_unit_for(self, rate_unit: &str) -> String {
        if rate_unit == "deg/h" {
            return self.coefficient_unit().to_string();
        }
        let tau = ["", " h", " h^2", "/h", "/h^2"][self.index()];
        format!("({rate_unit})^2{tau}")
    }

    /// The IEEE noise term it stands for, with its symbol: "bias instability B".
    pub fn meaning(self) -> &'static str {
        [
            "bias instability B",
            "angle random walk N",
            "quantization Q",
            "rate random walk K",
            "rate ramp R",
        ][self.index()]
    }

    /// The IEEE symbol: B, N, Q, K, R.
    pub fn symbol(self) -> &'static str {
        ["B", "N", "Q", "K", "R"][self.index()]
    }

    /// The IEEE term's name without its symbol: "bias instability".
    pub fn name(self) -> &'static str {
        [
            "bias instability",
            "angle random walk",
            "quantization",
            "rate random walk",
            "rate ramp",
        ][self.index()]
    }

    /// The IEEE term's unit.
    pub fn ieee_unit(self) -> &'static str {
        ["deg/h", "deg/sqrt(h)", "deg", "deg/h/sqrt(h)", "deg/h^2"][self.index()]
    }

    /// The JSON key of the IEEE term (units in the name).
    pub fn ieee_key(self) -> &'static str {
        [
            "bias_instability_deg_per_h",
            "arw_deg_per_sqrt_h",
            "quantization_deg",
            "rate_random_walk_deg_per_h_per_sqrt_h",
            "rate_ramp_deg_per_h2",
        ][self.index()]
    }

    /// `k` of `term = sqrt(k a)` (IEEE Std 952-1997 Table C.1 with tau in hours):
    /// `B = sqrt(a0 pi / (2 ln 2))` (the flicker floor of the Allan deviation is
    /// `B sqrt(2 ln 2 / pi)`), `N = sqrt(a1)`, `Q = sqrt(a2 / 3)`, `K = sqrt(3 a3)`,
    /// `R = sqrt(2 a4)`.
    pub fn ieee_factor(self) -> f64 {
        match self {
            Term::BiasInstability => PI / (2.0 * LN_2),
            Term::AngleRandomWalk => 1.0,
            Term::Quantization => 1.0 / 3.0,
            Term::RateRandomWalk => 3.0,
            Term::RateRamp => 2.0,
        }
    }

    /// The IEEE term of coefficient `a` (a negative coefficient counts as zero).
    pub fn ieee_from_coefficient(self, a: f64) -> f64 {
        (self.ieee_factor() * a.max(0.0)).sqrt()
    }

    /// The coefficient of IEEE term `v` (the inverse of [`Term::ieee_from_coefficient`]).
    pub fn coefficient_from_ieee(self, v: f64) -> f64 {
        v * v / self.ieee_factor()
    }

    /// The term's contribution `a tau_h^p` to the Allan variance at `tau_h` hours.
    pub fn avar(self, a: f64, tau_h: f64) -> f64 {
        a * tau_h.powi(self.power())
    }

    /// The IEEE term with its standard error from a fitted coefficient (delta method;
    /// for a zero coefficient, the term its one-standard-error value implies).
    pub fn ieee_with_stderr(self, c: &Coefficient) -> NoiseTerm {
        let k = self.ieee_factor();
        match c.value {
            None => NoiseTerm {
                value: None,
                stderr: None,
            },
            Some(a) => {
                let value = self.ieee_from_coefficient(a);
                let stderr = c.stderr.map(|s| {
                    if value > 0.0 {
                        k * s / (2.0 * value)
                    } else {
                        (k * s).sqrt()
                    }
                });
                NoiseTerm {
                    value: Some(value),
                    stderr,
                }
            }
        }
    }
}

/// The noise terms of IEEE Std 952-1997 Table C.1 from the coefficients.
impl NoiseTerms {
    /// The IEEE term of `term`.
    pub fn get(&self, term: Term) -> NoiseTerm {
        match term {
            Term::BiasInstability => self.bias_instability_deg_per_h,
            Term::AngleRandomWalk => self.arw_deg_per_sqrt_h,
            Term::Quantization => self.quantization_deg,
            Term::RateRandomWalk => self.rate_random_walk_deg_per_h_per_sqrt_h,
            Term::RateRamp => self.rate_ramp_deg_per_h2,
        }
    }
}

/// The IEEE terms of the coefficients `c` (docs/conventions.md §5 table).
pub fn noise_terms(c: &[Coefficient; 5]) -> NoiseTerms {
    let t = |term: Term| term.ieee_with_stderr(&c[term.index()]);
    NoiseTerms {
        bias_instability_deg_per_h: t(Term::BiasInstability),
        arw_deg_per_sqrt_h: t(Term::AngleRandomWalk),
        quantization_deg: t(Term::Quantization),
        rate_random_walk_deg_per_h_per_sqrt_h: t(Term::RateRandomWalk),
        rate_ramp_deg_per_h2: t(Term::RateRamp),
    }
}

/// Exponentially correlated (first-order Gauss–Markov) rate noise, IEEE Std 952-1997
/// Annex C.6: autocorrelation `(q_c^2 T_c / 2) exp(-|t| / T_c)`, Allan variance
/// `(q_c T_c)^2 / tau [1 - T_c / (2 tau) (3 - 4 e^{-tau/T_c} + e^{-2 tau/T_c})]`.
/// For `tau >> T_c` it is white rate noise of level `N^2 = (q_c T_c)^2`; for
/// `tau << T_c` a rate random walk `q_c^2 tau / 3` (K = q_c).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Markov {
    /// Amplitude q_c, deg/h/sqrt(h) (the rate random walk seen at tau << T_c).
    pub q_c_deg_per_h_per_sqrt_h: f64,
    /// Correlation time T_c, s.
    pub t_c_s: f64,
}

impl Markov {
    /// Its Allan variance at `tau_s` seconds, (deg/h)^2.
    pub fn avar(&self, tau_s: f64) -> f64 {
        let t_c = self.t_c_s / S_PER_H;
        let tau = tau_s / S_PER_H;
        let q = self.q_c_deg_per_h_per_sqrt_h;
        let x = tau / t_c;
        let bracket = if x < 1e-3 {
            // 1 - (3 - 4 e^-x + e^-2x) / (2x) = x^2/3 - x^3/4 + 7 x^4 / 60 - ...: the
            // closed form cancels catastrophically at small x.
            x * x / 3.0 - x * x * x / 4.0 + 7.0 * x.powi(4) / 60.0
        } else {
            1.0 - (3.0 - 4.0 * (-x).exp() + (-2.0 * x).exp()) / (2.0 * x)
        };
        (q * t_c).powi(2) / tau * bracket
    }

    /// The white level it adds at `tau >> T_c`, `(q_c T_c)^2`, deg^2/h (a1's unit).
    pub fn white_level_deg2_per_h(&self) -> f64 {
        (self.q_c_deg_per_h_per_sqrt_h * self.t_c_s / S_PER_H).powi(2)
    }

    /// The variance of the process itself, `q_c^2 T_c / 2`, (deg/h)^2.
    pub fn process_variance(&self) -> f64 {
        self.q_c_deg_per_h_per_sqrt_h.powi(2) * self.t_c_s / S_PER_H / 2.0
    }
}

/// Sinusoidal rate noise `Omega_0 sin(2 pi f_0 t + phi)`, IEEE Std 952-1997 Annex C.7:
/// Allan variance `Omega_0^2 (sin^2(pi f_0 tau) / (pi f_0 tau))^2`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Sinusoid {
    /// Amplitude Omega_0, deg/h.
    pub amplitude_deg_per_h: f64,
    /// Frequency f_0, Hz.
    pub f_hz: f64,
}

impl Sinusoid {
    /// Its Allan variance at `tau_s` seconds, (deg/h)^2.
    pub fn avar(&self, tau_s: f64) -> f64 {
        let u = PI * self.f_hz * tau_s;
        if u == 0.0 {
            return 0.0;
        }
        let s = u.sin();
        self.amplitude_deg_per_h.powi(2) * (s * s / u).powi(2)
    }
}

/// The noise model: the five coefficients of eq. 1 and any exponentially correlated and
/// sinusoidal terms, with their Allan variance. Built from a fit
/// ([`super::ModelFit::model`]) or from a simulator's parameters
/// ([`crate::sim::ModelTruth`]).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct NoiseModel {
    /// a0..a4 (rate in deg/h, tau in h); a term not in the model is zero.
    pub coefficients: [f64; 5],
    /// Exponentially correlated terms.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub markov: Vec<Markov>,
    /// Sinusoidal terms.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub sinusoids: Vec<Sinusoid>,
}

impl NoiseModel {
    /// The model of eq. 1 with coefficients `a0..a4`.
    pub fn from_coefficients(coefficients: [f64; 5]) -> NoiseModel {
        NoiseModel {
            coefficients,
            ..Default::default()
        }
    }

    /// The model of the IEEE terms `[B, N, Q, K, R]` (units of [`Term::ieee_unit`]).
    pub fn from_ieee(terms: [f64; 5]) -> NoiseModel {
        let mut c = [0.0; 5];
        for t in Term::ALL {
            c[t.index()] = t.coefficient_from_ieee(terms[t.index()]);
        }
        NoiseModel::from_coefficients(c)
    }

    /// Coefficient of `term`.
    pub fn coefficient(&self, term: Term) -> f64 {
        self.coefficients[term.index()]
    }

    /// The IEEE value of `term` (from its coefficient).
    pub fn ieee(&self, term: Term) -> f64 {
        term.ieee_from_coefficient(self.coefficient(term))
    }

    /// The power-law part of the Allan variance at `tau_s` seconds, (deg/h)^2.
    pub fn power_law_avar(&self, tau_s: f64) -> f64 {
        let t = tau_s / S_PER_H;
        Term::ALL
            .iter()
            .map(|term| term.avar(self.coefficient(*term), t))
            .sum()
    }

    /// The model Allan variance at `tau_s` seconds, (deg/h)^2: eq. 1 plus the Markov
    /// and sinusoidal terms.
    pub fn avar(&self, tau_s: f64) -> f64 {
        self.power_law_avar(tau_s)
            + self.markov.iter().map(|m| m.avar(tau_s)).sum::<f64>()
            + self.sinusoids.iter().map(|s| s.avar(tau_s)).sum::<f64>()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ieee_conversions_round_trip() {
        for t in Term::ALL {
            for v in [0.0, 1e-3, 0.25, 7.0] {
                let a = t.coefficient_from_ieee(v);
                assert!(
                    (t.ieee_from_coefficient(a) - v).abs()
                        <= crate::prec::IEEE_ROUND_TRIP_REL * v.max(1.0)
                );
            }
        }
        // IEEE Std 952 Table C.1: the flicker floor of the ADEV is B sqrt(2 ln 2 / pi).
        let b = 0.01;
        let a0 = Term::BiasInstability.coefficient_from_ieee(b);
        assert!((a0.sqrt() - b * (2.0 * LN_2 / PI).sqrt()).abs() < 1e-16);
        let m = NoiseModel::from_ieee([b, 0.0, 0.0, 0.0, 0.0]);
        assert!((m.avar(123.0) - a0).abs() < crate::prec::BIAS_INSTABILITY_A0_ABS);
    }

    #[test]
    fn markov_limits() {
        let m = Markov {
            q_c_deg_per_h_per_sqrt_h: 2.0,
            t_c_s: 10.0,
        };
        // tau << T_c: q_c^2 tau / 3 (tau in h); tau >> T_c: (q_c T_c)^2 / tau.
        let tau = 1e-4;
        let rrw = 4.0 * (tau / S_PER_H) / 3.0;
        assert!(
            (m.avar(tau) / rrw - 1.0).abs() < 1e-4,
            "{}",
            m.avar(tau) / rrw
        );
        let tau = 1e6;
        let white = m.white_level_deg2_per_h() / (tau / S_PER_H);
        assert!((m.avar(tau) / white - 1.0).abs() < 2e-5);
        // The series and the closed form agree where they meet.
        let x = 1e-3 * 10.0 / S_PER_H * S_PER_H;
        let a = m.avar(x * (1.0 - 1e-9));
        let b = m.avar(x * (1.0 + 1e-9));
        assert!(
            (a / b - 1.0).abs() < crate::prec::GM_SERIES_MEETS_CLOSED_REL,
            "{a} {b}"
        );
    }

    #[test]
    fn sinusoid_zeros_and_peak() {
        let s = Sinusoid {
            amplitude_deg_per_h: 3.0,
            f_hz: 0.1,
        };
        // Zero at tau = k / f0, the largest value 0.52 Omega_0^2 near tau = 0.371 / f0.
        assert!(s.avar(10.0) < 1e-25);
        let peak = (1..1000)
            .map(|k| s.avar(k as f64 * 0.01))
            .fold(0.0, f64::max);
        assert!(
            (peak / 9.0 - 0.5252).abs() < crate::prec::SINE_PEAK_ABS,
            "{}",
            peak / 9.0
        );
    }
}
