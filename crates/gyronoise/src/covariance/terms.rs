//! The noise terms in per-sample units and the cross-covariance `R(l)` of two Allan
//! second-difference sequences, evaluated without cancellation at any lag.
//!
//! Units: `X_k = theta(k tau0) / tau0` is the running sum of the rate samples, so the
//! second difference `d_i = X_{i+2m} - 2 X_{i+m} + X_i` is in rate units and
//! `OAVAR(m) = sum d_i^2 / (2 m^2 M)`. Every Gaussian term is given by the generalized
//! covariance `G(k)` of `X` (defined up to an even polynomial of degree <= 2, which the
//! taps annihilate; see the parent module), with `G(0) = 0`.

use super::{filter_xcorr_fm, filter_xcorr_pm};

/// One first-order Gauss–Markov term: `G(k) = s2 (-T |k| + T^2 (1 - e^{-|k|/T}))`.
#[derive(Debug, Clone, Copy)]
pub(super) struct Markov {
    /// Stationary variance of the rate, `q_c^2 T_c / 2`.
    pub s2: f64,
    /// Correlation time in samples, `T_c / tau0`.
    pub t: f64,
}

/// One sinusoid, random-phase covariance `G(k) = amp cos(nu k)`.
#[derive(Debug, Clone, Copy)]
pub(super) struct Sine {
    /// `Omega_0^2 / (2 nu^2)`.
    pub amp: f64,
    /// Angular frequency per sample, `2 pi f tau0`.
    pub nu: f64,
}

/// The model in per-sample units (see the parent module for each `G`).
#[derive(Debug, Clone, Default)]
pub(super) struct Model {
    /// White FM: variance per rate sample, `a1 / tau0`; `G = -sy |k| / 2`.
    pub sy: f64,
    /// White PM: variance per angle point in rate units, `a2 / (3 tau0^2)`; `G = se delta_k`.
    pub se: f64,
    /// Random walk FM: `G = c_rw |k|^3`, `c_rw = a3 tau0 / 4`.
    pub c_rw: f64,
    /// Flicker FM: `G = c_fl k^2 ln |k|`, `c_fl = a0 / (4 ln 2)`.
    pub c_fl: f64,
    /// Gauss–Markov terms.
    pub markov: Vec<Markov>,
    /// Sinusoids (deterministic, unknown phase).
    pub sines: Vec<Sine>,
    /// Ramp: `d_i = slope m^2 tau0` for every `i`; this is `slope^2 tau0^2 = 2 a4 tau0^2`,
    /// so `d(m1) d(m2) = ramp m1^2 m2^2`.
    pub ramp: f64,
}

impl Model {
    /// Whether any term other than white FM / white PM is present.
    pub fn has_other(&self) -> bool {
        self.c_rw != 0.0
            || self.c_fl != 0.0
            || !self.markov.is_empty()
            || !self.sines.is_empty()
            || self.ramp != 0.0
    }
}

/// `x^2 ln|x|`, zero at zero.
fn g_fl(x: f64) -> f64 {
    if x == 0.0 {
        0.0
    } else {
        x * x * x.abs().ln()
    }
}

/// `x^2 psi(a / x)` for `|x| >= 2a`: the part of the flicker second difference beyond
/// `2 a^2 ln|x| + 3 a^2`, `psi(u) = (1+u)^2 ln(1+u) + (1-u)^2 ln(1-u) - 3 u^2`.
fn fl_rest(a: f64, ax: f64) -> f64 {
    let u = a / ax;
    let psi = if u >= 0.125 {
        (1.0 + u).powi(2) * u.ln_1p() + (1.0 - u).powi(2) * (-u).ln_1p() - 3.0 * u * u
    } else {
        // psi(u) = -2 sum_{k>=2} u^{2k} / (k (2k-1) (2k-2)); u <= 1/8, 12 terms reach 1e-21.
        let u2 = u * u;
        let mut p = u2 * u2;
        let mut s = 0.0;
        for k in 2..14 {
            let kf = k as f64;
            s += p / (kf * (2.0 * kf - 1.0) * (2.0 * kf - 2.0));
            p *= u2;
        }
        -2.0 * s
    };
    ax * ax * psi
}

/// Centred second difference of the flicker `G`: `G(x+a) - 2 G(x) + G(x-a)` (no `c_fl`).
fn f_fl(a: f64, x: f64) -> f64 {
    let ax = x.abs();
    if ax >= 2.0 * a {
        // G(x +- a) = (x +- a)^2 (ln|x| + ln(1 +- u)), u = a / x: the ln|x| parts give
        // 2 a^2 ln|x| exactly; the rest is x^2 (3 u^2 + psi(u)).
        2.0 * a * a * ax.ln() + 3.0 * a * a + fl_rest(a, ax)
    } else {
        g_fl(x + a) - 2.0 * g_fl(x) + g_fl(x - a)
    }
}

/// `R` of flicker between factors `a <= b` at stencil centre `x0 = l + m2 - m1` (no `c_fl`).
fn r_fl(a: f64, b: f64, x0: f64) -> f64 {
    let ax = x0.abs();
    if ax >= b + 2.0 * a {
        // Every inner stencil is in the series regime: the ln|x| part of the outer second
        // difference is 2 a^2 ln(1 - (b/x0)^2) exactly, the constant drops out, and the
        // psi parts are small (a^4 / x^2) so their own difference loses nothing that
        // matters.
        let v = b / ax;
        2.0 * a * a * (-v * v).ln_1p() + fl_rest(a, ax - b) - 2.0 * fl_rest(a, ax)
            + fl_rest(a, ax + b)
    } else {
        f_fl(a, x0 - b) - 2.0 * f_fl(a, x0) + f_fl(a, x0 + b)
    }
}

/// `u + expm1(-u)` without cancellation.
fn u_plus_expm1(u: f64) -> f64 {
    if u < 0.1 {
        // sum_{n>=2} (-u)^n / n!
        let mut t = u * u / 2.0;
        let mut s = 0.0;
        for n in 2..16 {
            s += t;
            t *= -u / (n + 1) as f64;
        }
        s
    } else {
        u + (-u).exp_m1()
    }
}

/// `u + expm1(-u) - u^2 / 2 = sum_{n>=3} (-u)^n / n!` without cancellation.
fn w3(u: f64) -> f64 {
    if u < 1.0 {
        let mut t = -u * u * u / 6.0;
        let mut s = 0.0;
        for n in 3..30 {
            s += t;
            t *= -u / (n + 1) as f64;
        }
        s
    } else {
        u + (-u).exp_m1() - u * u / 2.0
    }
}

/// Markov `G / s2 + x^2 / 2` at lag `x` for correlation time `t` samples. The added
/// even quadratic is annihilated by the taps; without it a long `T` (where `G` is
/// nearly `-x^2 / 2`) would cost `log10(T / m)` digits.
fn g_gm(t: f64, x: f64) -> f64 {
    -t * t * w3(x.abs() / t)
}

/// Centred second difference of [`g_gm`] (the true one plus `a^2`).
fn f_gm(t: f64, a: f64, x: f64) -> f64 {
    let ax = x.abs();
    if ax >= a {
        // a^2 - t^2 e^{-q} (1 - e^{-p})^2 = t^2 (p - E)(p + E), p = a/t, q = (|x|-a)/t,
        // E = e^{-q/2} (1 - e^{-p}); p - E written as a sum of positive terms.
        let (p, q) = (a / t, (ax - a) / t);
        let em = -(-p).exp_m1();
        let e = (-q / 2.0).exp() * em;
        let pme = u_plus_expm1(p) + em * -(-q / 2.0).exp_m1();
        t * t * pme * (p + e)
    } else {
        g_gm(t, x + a) - 2.0 * g_gm(t, x) + g_gm(t, x - a)
    }
}

/// Markov `R / s2` for factors `a <= b`.
fn r_gm(t: f64, a: f64, b: f64, x0: f64) -> f64 {
    let ax = x0.abs();
    if ax >= a + b {
        let ea = -(-a / t).exp_m1();
        let eb = -(-b / t).exp_m1();
        -t * t * (-(ax - a - b) / t).exp() * ea * ea * eb * eb
    } else {
        f_gm(t, a, x0 - b) - 2.0 * f_gm(t, a, x0) + f_gm(t, a, x0 + b)
    }
}

/// Centred second difference of `|x|^3`.
fn f_rw(a: f64, x: f64) -> f64 {
    let ax = x.abs();
    if ax >= a {
        6.0 * a * a * ax
    } else {
        let c = |v: f64| v.abs().powi(3);
        c(x + a) - 2.0 * c(x) + c(x - a)
    }
}

/// Random-walk `R / c_rw` for factors `a <= b`: zero once all nine lags share a sign.
fn r_rw(a: f64, b: f64, x0: f64) -> f64 {
    if x0.abs() >= a + b {
        0.0
    } else {
        f_rw(a, x0 - b) - 2.0 * f_rw(a, x0) + f_rw(a, x0 + b)
    }
}

/// The per-pair evaluator: factors `m1`, `m2` (any order).
pub(super) struct Pair<'a> {
    pub model: &'a Model,
    pub m1: usize,
    pub m2: usize,
    /// `min(m1, m2)`, `max(m1, m2)` as floats.
    a: f64,
    b: f64,
    /// `m2 - m1`: the stencil centre is `x0 = l + delta`.
    pub delta: i64,
    /// Sinusoid amplitudes of `R_s`: `16 amp sin^2(nu m1/2) sin^2(nu m2/2)`.
    pub sine_b: Vec<f64>,
}

impl<'a> Pair<'a> {
    pub fn new(model: &'a Model, m1: usize, m2: usize) -> Pair<'a> {
        let (f1, f2) = (m1 as f64, m2 as f64);
        let sine_b = model
            .sines
            .iter()
            .map(|s| {
                let (s1, s2) = ((s.nu * f1 / 2.0).sin(), (s.nu * f2 / 2.0).sin());
                16.0 * s.amp * s1 * s1 * s2 * s2
            })
            .collect();
        Pair {
            model,
            m1,
            m2,
            a: f1.min(f2),
            b: f1.max(f2),
            delta: m2 as i64 - m1 as i64,
            sine_b,
        }
    }

    /// `R` of the Gaussian terms other than white FM / PM at real lag `l`.
    pub fn r_other(&self, l: f64) -> f64 {
        let md = self.model;
        let x0 = l + self.delta as f64;
        let mut r = 0.0;
        if md.c_fl != 0.0 {
            r += md.c_fl * r_fl(self.a, self.b, x0);
        }
        if md.c_rw != 0.0 {
            r += md.c_rw * r_rw(self.a, self.b, x0);
        }
        for g in &md.markov {
            r += g.s2 * r_gm(g.t, self.a, self.b, x0);
        }
        r
    }

    /// White-FM `R` at real lag `l` (piecewise linear interpolation of the integer form).
    pub fn r_fm(&self, l: f64) -> f64 {
        if self.model.sy == 0.0 {
            return 0.0;
        }
        let lo = l.floor();
        let t = l - lo;
        let r0 = filter_xcorr_fm(self.m1, self.m2, lo as i64) as f64;
        let r = if t == 0.0 {
            r0
        } else {
            let r1 = filter_xcorr_fm(self.m1, self.m2, lo as i64 + 1) as f64;
            r0 + t * (r1 - r0)
        };
        self.model.sy * r
    }

    /// White-PM `R` at integer lag `l` (zero off the nine tap lags).
    pub fn r_pm(&self, l: i64) -> f64 {
        if self.model.se == 0.0 {
            0.0
        } else {
            self.model.se * filter_xcorr_pm(self.m1, self.m2, l) as f64
        }
    }

    /// The ramp's `d(m1) d(m2)`.
    pub fn ramp(&self) -> f64 {
        self.model.ramp * self.a * self.a * self.b * self.b
    }

    /// The lags (in `l`) where some `R` has a kink or singularity.
    pub fn r_breaks(&self) -> Vec<i64> {
        let (a, b) = (self.a as i64, self.b as i64);
        let mut v = Vec::with_capacity(9);
        for sb in [-b, 0, b] {
            for sa in [-a, 0, a] {
                v.push(sb + sa - self.delta);
            }
        }
        v
    }
}
