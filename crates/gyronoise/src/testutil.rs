//! Helpers shared by the unit tests: seeded data, naive references' inputs, tolerances.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Asserts `|a - b| <= rel * |b|` (or both tiny).
#[track_caller]
pub fn assert_rel(a: f64, b: f64, rel: f64, what: &str) {
    let ok = (a - b).abs() <= rel * b.abs() || (a - b).abs() < 1e-300;
    assert!(
        ok,
        "{what}: {a} vs {b} (rel {:.3e} > {rel:e})",
        ((a - b) / b).abs()
    );
}

/// `n` standard normal samples from a fixed seed (Box–Muller on ChaCha8).
pub fn white(n: usize, seed: u64) -> Vec<f64> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..n)
        .map(|_| {
            let u1: f64 = 1.0 - rng.random::<f64>();
            let u2: f64 = rng.random::<f64>();
            (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
        })
        .collect()
}

/// The angle array of a rate series (plain summation: the reference for the fast path).
pub fn phase_from_rate(y: &[f64], tau0: f64) -> Vec<f64> {
    let mut x = Vec::with_capacity(y.len() + 1);
    x.push(0.0);
    let mut s = 0.0;
    for v in y {
        s += v * tau0;
        x.push(s);
    }
    x
}

/// Flicker-like rate noise: a sum of first-order Gauss–Markov processes with time
/// constants spaced by 4 (equal power per octave pair), which gives S_y ~ 1/f between
/// the shortest and longest of them.
pub fn flicker(n: usize, seed: u64) -> Vec<f64> {
    let w = white(n * 8, seed);
    let mut y = vec![0.0; n];
    for (j, tc) in [2.0f64, 8.0, 32.0, 128.0, 512.0, 2048.0, 8192.0, 32768.0]
        .iter()
        .enumerate()
    {
        let phi = (-1.0 / tc).exp();
        let g = (1.0 - phi * phi).sqrt();
        let mut s = 0.0;
        for (k, yk) in y.iter_mut().enumerate() {
            s = phi * s + g * w[j * n + k];
            *yk += s;
        }
    }
    y
}

/// The NBS14 1000-point frequency set (NIST SP 1065 p. 108): a Lehmer generator.
pub fn nbs14_1000() -> Vec<f64> {
    let mut n: u64 = 1_234_567_890;
    let mut y = Vec::with_capacity(1000);
    for _ in 0..1000 {
        y.push(n as f64 / 2_147_483_647.0);
        n = (16807 * n) % 2_147_483_647;
    }
    y
}

/// Running sum (no leading zero): `[v0, v0 + v1, ...]`.
pub fn cumsum(v: &[f64]) -> Vec<f64> {
    let mut s = 0.0;
    v.iter()
        .map(|a| {
            s += a;
            s
        })
        .collect()
}
