//! Measured against predicted covariance of overlapping Allan variance points for every
//! noise term alone and for mixes, and the time to build the covariance matrix.
//!
//! `cargo run --release -p gyronoise --example cov_check [reps]` (default 4000 records
//! of 2048 samples per case). Output recorded in docs/covariance.md.

#[path = "../tests/covgen/mod.rs"]
mod covgen;

use covgen::{cases, moments, record, Flicker};
use gyronoise::covariance::{oavar_covariance, oavar_covariance_naive, Component, PointSpec};
use gyronoise::variance::oavar;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::time::Instant;

fn all_terms() -> Vec<Component> {
    vec![
        Component::White { a1: 1.0 },
        Component::WhiteAngle { a2: 0.1 },
        Component::Flicker { a0: 0.01 },
        Component::RandomWalk { a3: 1e-5 },
        Component::Markov {
            q_c: 0.1,
            t_c_s: 3.0,
        },
        Component::Sinusoid {
            amplitude: 0.05,
            f_hz: 0.0137,
        },
        Component::Ramp { a4: 1e-12 },
    ]
}

fn octaves(n: usize) -> Vec<PointSpec> {
    (0..)
        .map(|k| PointSpec { m: 1 << k })
        .take_while(|p| 2 * p.m <= n)
        .collect()
}

fn time_it(n: usize, pts: &[PointSpec], comps: &[Component]) -> f64 {
    let mut best = f64::INFINITY;
    for _ in 0..3 {
        let t = Instant::now();
        let c = oavar_covariance(n, 0.01, pts, comps).unwrap();
        std::hint::black_box(c);
        best = best.min(t.elapsed().as_secs_f64());
    }
    best
}

fn main() {
    let reps: usize = std::env::args()
        .nth(1)
        .map_or(4000, |s| s.parse().expect("reps"));
    let n = 2048;
    let tau0 = 1.0;
    let pts = octaves(n / 8);
    let ms: Vec<usize> = pts.iter().map(|p| p.m).collect();
    println!("## Monte Carlo: {reps} records of {n} samples per case, tau0 = 1 s");
    println!();
    println!(
        "sd = standard deviation of OAVAR(m) relative to its mean; r(m,2m), r(m,4m) correlations."
    );
    println!("Each cell: measured / predicted. `z` = worst |measured - predicted| covariance entry in Monte Carlo standard errors.");
    println!();
    for (i, (name, comps)) in cases().into_iter().enumerate() {
        let fl = comps.iter().find_map(|c| match *c {
            Component::Flicker { a0 } => Some(Flicker::new(n, a0)),
            _ => None,
        });
        let mut rng = ChaCha8Rng::seed_from_u64(1000 + i as u64);
        let vals: Vec<Vec<f64>> = (0..reps)
            .map(|_| {
                let r = record(&mut rng, n, tau0, &comps, fl.as_ref());
                ms.iter()
                    .map(|&m| {
                        oavar(&r.x, tau0, m).unwrap().0 - oavar(&r.sine_x, tau0, m).unwrap().0
                    })
                    .collect()
            })
            .collect();
        let mo = moments(&vals);
        let pred = oavar_covariance(n, tau0, &pts, &comps).unwrap();
        let mut z: f64 = 0.0;
        for p in 0..ms.len() {
            for q in 0..=p {
                z = z.max(((mo.cov[p][q] - pred[(p, q)]) / mo.cov_se[p][q]).abs());
            }
        }
        println!("### {name} (z = {z:.2})");
        println!();
        println!("| m | sd | r(m,2m) | r(m,4m) |");
        println!("|---|---|---|---|");
        for p in 0..ms.len() {
            let sd_m = mo.cov[p][p].sqrt() / mo.mean[p];
            let sd_p = pred[(p, p)].sqrt() / mo.mean[p];
            let corr = |q: usize| -> String {
                if q >= ms.len() {
                    return "".into();
                }
                let cm = mo.cov[p][q] / (mo.cov[p][p] * mo.cov[q][q]).sqrt();
                let cp = pred[(p, q)] / (pred[(p, p)] * pred[(q, q)]).sqrt();
                format!("{cm:.3} / {cp:.3}")
            };
            println!(
                "| {} | {sd_m:.4} / {sd_p:.4} | {} | {} |",
                ms[p],
                corr(p + 1),
                corr(p + 2)
            );
        }
        println!();
    }

    println!("## Time to build the covariance matrix (all seven terms; best of 3, one thread)");
    println!();
    println!("| N | grid | points | seconds |");
    println!("|---|---|---|---|");
    let comps = all_terms();
    for &n in &[1_000_000usize, 10_000_000] {
        let g = octaves(n);
        println!(
            "| {n:e} | octave | {} | {:.4} |",
            g.len(),
            time_it(n, &g, &comps)
        );
    }
    let n = 1_000_000usize;
    let dense: Vec<PointSpec> = {
        let mut v: Vec<usize> = (0..128)
            .map(|k| (10f64.powf(k as f64 * (n as f64 / 2.0).log10() / 127.0)).round() as usize)
            .collect();
        v.dedup();
        v.into_iter().map(|m| PointSpec { m }).collect()
    };
    println!(
        "| {n:e} | log-spaced | {} | {:.4} |",
        dense.len(),
        time_it(n, &dense, &comps)
    );
    let white_only = [
        Component::White { a1: 1.0 },
        Component::WhiteAngle { a2: 0.1 },
    ];
    let g = octaves(10_000_000);
    println!(
        "| 1e7 | octave, white FM + PM only (closed form) | {} | {:.5} |",
        g.len(),
        time_it(10_000_000, &g, &white_only)
    );
    println!();

    println!("## Fast lag sum against the direct lag sum (all seven terms)");
    println!();
    println!("| N | points | max |fast - direct| / sqrt(C_ii C_jj) | fast s | direct s |");
    println!("|---|---|---|---|---|");
    for &n in &[10_000usize, 100_000, 1_000_000] {
        let g = octaves(n);
        let t = Instant::now();
        let f = oavar_covariance(n, 0.01, &g, &comps).unwrap();
        let tf = t.elapsed().as_secs_f64();
        let t = Instant::now();
        let d = oavar_covariance_naive(n, 0.01, &g, &comps).unwrap();
        let td = t.elapsed().as_secs_f64();
        let mut worst: f64 = 0.0;
        for i in 0..g.len() {
            for j in 0..g.len() {
                worst = worst.max((f[(i, j)] - d[(i, j)]).abs() / (d[(i, i)] * d[(j, j)]).sqrt());
            }
        }
        println!("| {n:e} | {} | {worst:.1e} | {tf:.4} | {td:.2} |", g.len());
    }
}
