//! Monte Carlo check of `covariance::oavar_covariance`: means, variances and the
//! covariances between octave points of replicated records of every term alone and of
//! mixes, against the formula, with tolerances from the Monte Carlo's own standard
//! error. Fixed seeds. The default cases run 3000 records of 512 samples each; the
//! ignored one is the same at 20 000 records of 2048 samples:
//! `cargo test --release -p gyronoise --test covariance_mc -- --ignored`.

mod covgen;

use covgen::{cases, moments, record, Flicker};
use gyronoise::covariance::{oavar_covariance, oavar_expected, Component, PointSpec};
use gyronoise::variance::oavar;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// Runs one case; returns the worst deviation in standard errors.
fn run(name: &str, comps: &[Component], n: usize, reps: usize, seed: u64) -> f64 {
    let ms: Vec<usize> = (0..)
        .map(|k| 1usize << k)
        .take_while(|&m| 16 * m <= n)
        .collect();
    let pts: Vec<PointSpec> = ms.iter().map(|&m| PointSpec { m }).collect();
    let tau0 = 1.0;
    let fl = comps.iter().find_map(|c| match *c {
        Component::Flicker { a0 } => Some(Flicker::new(n, a0)),
        _ => None,
    });
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let vals: Vec<Vec<f64>> = (0..reps)
        .map(|_| {
            let r = record(&mut rng, n, tau0, comps, fl.as_ref());
            ms.iter()
                .map(|&m| {
                    // The sinusoid's own OAVAR for this record's phase is deterministic
                    // given the phase: the formula is the covariance about it.
                    oavar(&r.x, tau0, m).unwrap().0 - oavar(&r.sine_x, tau0, m).unwrap().0
                })
                .collect()
        })
        .collect();
    let mo = moments(&vals);
    let pred = oavar_covariance(n, tau0, &pts, comps).unwrap();
    let mut worst: f64 = 0.0;
    for (p, &m) in ms.iter().enumerate() {
        let want: f64 = comps
            .iter()
            .filter(|c| !matches!(c, Component::Sinusoid { .. }))
            .map(|c| oavar_expected(tau0, m, c).unwrap())
            .sum();
        let se = (mo.cov[p][p] / reps as f64).sqrt();
        let z = (mo.mean[p] - want) / se;
        assert!(
            z.abs() < 4.5,
            "{name} m {m}: mean {} vs {want} ({z:.1} SE)",
            mo.mean[p]
        );
        for q in 0..=p {
            let z = (mo.cov[p][q] - pred[(p, q)]) / mo.cov_se[p][q];
            worst = worst.max(z.abs());
            assert!(
                z.abs() < 4.5,
                "{name} m {m},{}: MC cov {} vs formula {} ({z:.1} SE)",
                ms[q],
                mo.cov[p][q],
                pred[(p, q)]
            );
        }
    }
    worst
}

#[test]
fn covariance_matches_monte_carlo() {
    for (i, (name, comps)) in cases().into_iter().enumerate() {
        run(name, &comps, 512, 3000, 100 + i as u64);
    }
}

#[test]
#[ignore = "large Monte Carlo (about a minute in release)"]
fn covariance_matches_monte_carlo_large() {
    for (i, (name, comps)) in cases().into_iter().enumerate() {
        let w = run(name, &comps, 2048, 20_000, 200 + i as u64);
        eprintln!("{name}: worst deviation {w:.2} SE");
    }
}
