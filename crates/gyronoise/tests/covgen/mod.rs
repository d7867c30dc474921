//! Plain generators of records for the covariance Monte Carlo (shared by
//! `tests/covariance_mc.rs` and `examples/cov_check.rs`): each term simulated exactly for
//! the sampling of `gyronoise::covariance` (a rate sample is the average of the rate over
//! its interval; the angle is the running sum), independently of the covariance code.

#![allow(dead_code)]

use gyronoise::covariance::Component;
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use std::f64::consts::{LN_2, PI};

fn nrm(rng: &mut ChaCha8Rng) -> f64 {
    StandardNormal.sample(rng)
}

/// Exact Gaussian flicker FM: the rate's first differences `z_j = y_{j+1} - y_j` are
/// stationary with covariance the fourth difference of `G(k) = a0 / (4 ln 2) k^2 ln|k|`
/// (the generalized covariance of the flicker angle); drawn through their Cholesky
/// factor.
pub struct Flicker {
    chol: Vec<Vec<f64>>,
    scale: f64,
}

impl Flicker {
    pub fn new(n: usize, a0: f64) -> Flicker {
        let g = |k: f64| if k == 0.0 { 0.0 } else { k * k * k.abs().ln() };
        let rho =
            |l: f64| g(l - 2.0) - 4.0 * g(l - 1.0) + 6.0 * g(l) - 4.0 * g(l + 1.0) + g(l + 2.0);
        let d = n - 1;
        let r: Vec<f64> = (0..d).map(|l| rho(l as f64)).collect();
        let mut c = vec![vec![0.0; d]; d];
        for i in 0..d {
            for j in 0..=i {
                let mut s = r[i - j];
                for k in 0..j {
                    s -= c[i][k] * c[j][k];
                }
                c[i][j] = if i == j { s.sqrt() } else { s / c[j][j] };
            }
        }
        Flicker {
            chol: c,
            scale: (a0 / (4.0 * LN_2)).sqrt(),
        }
    }

    /// Adds one record's flicker rate to `y` (length `n`).
    pub fn add(&self, rng: &mut ChaCha8Rng, y: &mut [f64]) {
        let d = self.chol.len();
        let w: Vec<f64> = (0..d).map(|_| nrm(rng)).collect();
        let mut acc = 0.0;
        for i in 0..d {
            let z: f64 = self.chol[i][..=i].iter().zip(&w).map(|(c, w)| c * w).sum();
            acc += self.scale * z;
            y[i + 1] += acc;
        }
    }
}

/// One record of rate samples for the Gaussian and deterministic terms, and the angle
/// points (`n + 1`, in rate * s) with the white angle noise; the sinusoids' own angle
/// is returned apart (`sine_x`), so that a test can remove their phase-dependent part.
pub struct Record {
    pub x: Vec<f64>,
    pub sine_x: Vec<f64>,
}

pub fn record(
    rng: &mut ChaCha8Rng,
    n: usize,
    tau0: f64,
    comps: &[Component],
    flicker: Option<&Flicker>,
) -> Record {
    let mut y = vec![0.0; n];
    let mut ys = vec![0.0; n];
    let mut e2 = 0.0;
    for c in comps {
        match *c {
            Component::White { a1 } => {
                let s = (a1 / tau0).sqrt();
                y.iter_mut().for_each(|v| *v += s * nrm(rng));
            }
            Component::WhiteAngle { a2 } => e2 += a2 / (3.0 * tau0 * tau0),
            Component::Flicker { .. } => flicker.expect("flicker generator").add(rng, &mut y),
            Component::RandomWalk { a3 } => {
                // Brownian rate K W(t), K^2 = 3 a3: interval mean = endpoint mean plus
                // the bridge's independent part of variance K^2 tau0 / 12.
                let k = (3.0 * a3).sqrt();
                let mut w = 0.0;
                for v in y.iter_mut() {
                    let w1 = w + k * tau0.sqrt() * nrm(rng);
                    *v += (w + w1) / 2.0 + k * (tau0 / 12.0).sqrt() * nrm(rng);
                    w = w1;
                }
            }
            Component::Ramp { a4 } => {
                let slope = (2.0 * a4).sqrt();
                for (j, v) in y.iter_mut().enumerate() {
                    *v += slope * (j as f64 + 0.5) * tau0;
                }
            }
            Component::Markov { q_c, t_c_s } => {
                // Exact discretisation of the Ornstein–Uhlenbeck rate and its integral
                // over each interval, jointly Gaussian given the start.
                let (t, h) = (t_c_s, tau0);
                let phi = (-h / t).exp();
                let s2 = q_c * q_c * t / 2.0;
                let v11 = s2 * (1.0 - phi * phi);
                let v12 = q_c * q_c * t * t * (1.0 - phi).powi(2) / 2.0;
                let v22 =
                    q_c * q_c * t * t * (h - 2.0 * t * (1.0 - phi) + t * (1.0 - phi * phi) / 2.0);
                let l11 = v11.sqrt();
                let l21 = v12 / l11;
                let l22 = (v22 - l21 * l21).max(0.0).sqrt();
                let mut w = s2.sqrt() * nrm(rng);
                for v in y.iter_mut() {
                    let (z1, z2) = (nrm(rng), nrm(rng));
                    let integral = w * t * (1.0 - phi) + l21 * z1 + l22 * z2;
                    w = phi * w + l11 * z1;
                    *v += integral / h;
                }
            }
            Component::Sinusoid { amplitude, f_hz } => {
                let om = 2.0 * PI * f_hz;
                let ph = rng.random::<f64>() * 2.0 * PI;
                for (j, v) in ys.iter_mut().enumerate() {
                    let (t0, t1) = (j as f64 * tau0, (j + 1) as f64 * tau0);
                    *v += amplitude * ((om * t0 + ph).cos() - (om * t1 + ph).cos()) / (om * tau0);
                }
            }
            _ => unreachable!("a term the generator does not know"),
        }
    }
    let mut x = vec![0.0; n + 1];
    let mut sine_x = vec![0.0; n + 1];
    let se = e2.sqrt();
    for k in 1..=n {
        x[k] = x[k - 1] + tau0 * (y[k - 1] + ys[k - 1]);
        sine_x[k] = sine_x[k - 1] + tau0 * ys[k - 1];
    }
    if se > 0.0 {
        x.iter_mut().for_each(|v| *v += tau0 * se * nrm(rng));
    }
    Record { x, sine_x }
}

/// Sample moments of replicated OAVAR vectors: means, covariance, and the standard
/// error of each covariance entry (from the spread of the centred products).
pub struct Moments {
    pub mean: Vec<f64>,
    pub cov: Vec<Vec<f64>>,
    pub cov_se: Vec<Vec<f64>>,
}

pub fn moments(v: &[Vec<f64>]) -> Moments {
    let (r, k) = (v.len(), v[0].len());
    let rf = r as f64;
    let mean: Vec<f64> = (0..k)
        .map(|p| v.iter().map(|x| x[p]).sum::<f64>() / rf)
        .collect();
    let mut cov = vec![vec![0.0; k]; k];
    let mut cov_se = vec![vec![0.0; k]; k];
    for p in 0..k {
        for q in 0..k {
            let prods: Vec<f64> = v
                .iter()
                .map(|x| (x[p] - mean[p]) * (x[q] - mean[q]))
                .collect();
            let c = prods.iter().sum::<f64>() / (rf - 1.0);
            let var = prods.iter().map(|t| (t - c).powi(2)).sum::<f64>() / (rf - 1.0);
            cov[p][q] = c;
            cov_se[p][q] = (var / rf).sqrt();
        }
    }
    Moments { mean, cov, cov_se }
}

/// The cases of the check: every term alone and mixes (shared by the test and the
/// `cov_check` example).
pub fn cases() -> Vec<(&'static str, Vec<Component>)> {
    let white = Component::White { a1: 1.0 };
    vec![
        ("white", vec![white]),
        ("white angle", vec![Component::WhiteAngle { a2: 1.0 }]),
        ("flicker", vec![Component::Flicker { a0: 1.0 }]),
        ("random walk", vec![Component::RandomWalk { a3: 0.01 }]),
        (
            "markov Tc=5",
            vec![Component::Markov {
                q_c: 1.0,
                t_c_s: 5.0,
            }],
        ),
        (
            "white+flicker+rw",
            vec![
                white,
                Component::Flicker { a0: 0.1 },
                Component::RandomWalk { a3: 0.003 },
            ],
        ),
        (
            "white+markov",
            vec![
                white,
                Component::Markov {
                    q_c: 0.3,
                    t_c_s: 10.0,
                },
            ],
        ),
        (
            "white+sinusoid",
            vec![
                white,
                Component::Sinusoid {
                    amplitude: 0.5,
                    f_hz: 0.023,
                },
            ],
        ),
        ("white+ramp", vec![white, Component::Ramp { a4: 1e-6 }]),
    ]
}
