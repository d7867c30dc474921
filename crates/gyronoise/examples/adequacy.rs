//! False rejection rate of the model adequacy test (issue 11, item 1): records simulated
//! from the model itself are fitted with the default options and the share of fits
//! whose model is rejected is compared with the test's level (1 %).
//!
//! ```text
//! cargo run --release -p gyronoise --example adequacy -- --runs 400
//!     [--seed S] [--regimes a,b4,c] [--replicates B] [--samples N]
//! ```
//!
//! `--replicates 0` (the default here, for speed) takes the chi-squared reference of
//! the least-squares fit; `--replicates B` runs the bootstrap and its reference. Regimes
//! as the `calibration` example: `a` (ARW only, fine readout, N = 2^17), `b4` (the
//! paper's gyro at 4 counts per pulse, N = 2^18), `c` (ARW + B = 0.001 deg/h + K = 0.001
//! deg/h/sqrt(h), fine readout, N = 2^17). Columns: runs, rejected count and share with
//! its binomial standard error, and the share of p-values below 5 % and 10 % (a
//! calibrated p-value is uniform: 5 % and 10 %).
use gyronoise::fit::fit;
use gyronoise::model::{FitOptions, UncertaintyMethod, Verdict};
use gyronoise::sim::{run_seed, GyroParams, OutputKind, Simulator, WhiteRate};
use gyronoise::uncertainty::Counting;
use gyronoise::{compute, Estimator, TauGrid};
use rayon::prelude::*;

struct Config {
    runs: usize,
    seed: u64,
    regimes: Vec<String>,
    replicates: usize,
    samples: Option<u64>,
}

fn parse() -> Config {
    let mut c = Config {
        runs: 400,
        seed: 11,
        regimes: vec!["a".into(), "b4".into(), "c".into()],
        replicates: 0,
        samples: None,
    };
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut i = 0;
    while i < args.len() {
        let v = args.get(i + 1).cloned().unwrap_or_default();
        match args[i].as_str() {
            "--runs" => c.runs = v.parse().expect("--runs N"),
            "--seed" => c.seed = v.parse().expect("--seed S"),
            "--regimes" => c.regimes = v.split(',').map(String::from).collect(),
            "--replicates" => c.replicates = v.parse().expect("--replicates B"),
            "--samples" => c.samples = Some(v.parse().expect("--samples N")),
            other => panic!("unknown argument {other}"),
        }
        i += 2;
    }
    c
}

fn params(regime: &str) -> GyroParams {
    let base = GyroParams {
        white: WhiteRate::Arw {
            arw_deg_per_sqrt_h: 20e-8f64.sqrt(),
        },
        bias_deg_per_h: 10.0,
        ..GyroParams::default()
    };
    match regime {
        "a" => GyroParams {
            resolution: 256,
            n_samples: 1 << 17,
            ..base
        },
        "b4" => GyroParams {
            resolution: 4,
            n_samples: 1 << 18,
            ..base
        },
        "c" => GyroParams {
            resolution: 256,
            n_samples: 1 << 17,
            bias_instability_deg_per_h: 0.001,
            rrw_deg_per_h_per_sqrt_h: 0.001,
            ..base
        },
        other => panic!("unknown regime {other}"),
    }
}

fn main() {
    let cfg = parse();
    println!(
        "regime        N  runs  rejected  rej%   ±se   p<5%  p<10%  reference  (level 1 %, seed {})",
        cfg.seed
    );
    for (ri, regime) in cfg.regimes.iter().enumerate() {
        let mut base = params(regime);
        if let Some(n) = cfg.samples {
            base.n_samples = n;
        }
        let ps: Vec<Option<(f64, Verdict)>> = (0..cfg.runs)
            .into_par_iter()
            .map(|k| {
                let p = GyroParams {
                    seed: run_seed(cfg.seed + 1000 * ri as u64, k),
                    ..base.clone()
                };
                let s = Simulator::new(&p)
                    .ok()?
                    .into_series(OutputKind::Counts)
                    .ok()?;
                let c = compute(&s, Estimator::Oavar, &TauGrid::Octave).ok()?;
                let mut o = FitOptions::new();
                o.counting = Some(Counting::of_series(&s, p.counts_per_rad()));
                if cfg.replicates == 0 {
                    o.uncertainty = UncertaintyMethod::Independent;
                } else {
                    o.bootstrap.replicates = cfg.replicates;
                    o.bootstrap.seed = p.seed;
                }
                let f = fit(&c, &o).ok()?;
                f.adequacy.map(|a| (a.p_value, a.verdict))
            })
            .collect();
        let ok: Vec<(f64, Verdict)> = ps.into_iter().flatten().collect();
        let n = ok.len() as f64;
        let rej = ok.iter().filter(|r| r.1 == Verdict::Rejected).count();
        let share = |lim: f64| 100.0 * ok.iter().filter(|r| r.0 < lim).count() as f64 / n;
        let r = rej as f64 / n;
        println!(
            "{:<6} {:>8} {:>5} {:>9} {:>5.2} {:>5.2} {:>6.1} {:>6.1}  {}",
            regime,
            base.n_samples,
            ok.len(),
            rej,
            100.0 * r,
            100.0 * (r * (1.0 - r) / n).sqrt(),
            share(0.05),
            share(0.10),
            if cfg.replicates == 0 {
                "chi-squared".to_string()
            } else {
                format!("bootstrap B={}", cfg.replicates)
            }
        );
    }
}
