//! Cost of the fit against the octave Allan pass of the same file (issue 11 item 6:
//! `fit` at most 10x the `allan` pass on 1e7 samples), in one process with the library
//! the `gyronoise fit` and `gyronoise allan` commands call.
//!
//! ```text
//! cargo run --release -p gyronoise --example fit_speed -- [N] [REPS] [METHOD]
//! ```
//!
//! Writes a record of `N` (default 1e7) little-endian f64 rate samples (ARW 0.01
//! deg/sqrt(h), bias instability 0.05 deg/h, rate random walk 0.02 deg/h/sqrt(h),
//! tau0 = 0.01 s, ideal rate output of [`gyronoise::sim`]) to a temporary file, then
//! times, best of `REPS` (default 3): the `allan` pass (read the file, OAVAR on the
//! octave grid) and the `fit` pass (the same, then [`gyronoise::fit::fit`] with the
//! default options, or `METHOD` = bootstrap|analytic|independent). Prints `key value`
//! lines; `ratio` is fit over allan. `bench/fit_speed.sh` runs it.

use gyronoise::fit::fit;
use gyronoise::model::FitOptions;
use gyronoise::read::{read_series, Column, Format, InputKind, ReadOptions};
use gyronoise::sim::{GyroParams, OutputKind, Simulator, WhiteRate};
use gyronoise::units::RateUnit;
use gyronoise::{compute, Estimator, TauGrid};
use std::io::Write;
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let n = args.first().map_or(1e7, |s| s.parse::<f64>().expect("N")) as u64;
    let reps: usize = args.get(1).map_or(3, |s| s.parse().expect("REPS"));
    let mut o = FitOptions::new();
    if let Some(m) = args.get(2) {
        o.uncertainty = m.parse().expect("METHOD");
    }
    let tau0 = 0.01;
    let p = GyroParams {
        white: WhiteRate::Arw {
            arw_deg_per_sqrt_h: 0.01,
        },
        bias_instability_deg_per_h: 0.05,
        rrw_deg_per_h_per_sqrt_h: 0.02,
        tau0_s: tau0,
        n_samples: n,
        seed: 11,
        ..GyroParams::default()
    };
    let s = Simulator::new(&p)
        .expect("parameters")
        .into_series(OutputKind::IdealRate)
        .expect("series");
    let path = std::env::temp_dir().join(format!("fit_speed_{}.f64", std::process::id()));
    {
        let mut f = std::io::BufWriter::new(std::fs::File::create(&path).expect("temp file"));
        for r in s.rates() {
            f.write_all(&r.to_le_bytes()).expect("write");
        }
    }
    drop(s);
    let ro = ReadOptions {
        format: Format::F64,
        input: InputKind::Rate(RateUnit::DegPerHour),
        tau0_s: tau0,
        column: Column::Index(1),
        allow_gaps: false,
        decimal_comma: false,
    };
    let allan = || {
        let s = read_series(&path, &ro).expect("read");
        compute(&s, Estimator::Oavar, &TauGrid::Octave).expect("curve")
    };
    let mut t_allan = f64::INFINITY;
    let mut t_fit = f64::INFINITY;
    let mut t_fit_only = f64::INFINITY;
    let mut method = String::new();
    for _ in 0..reps {
        let t = Instant::now();
        std::hint::black_box(allan());
        t_allan = t_allan.min(t.elapsed().as_secs_f64());
        let t = Instant::now();
        let c = allan();
        let t1 = Instant::now();
        let f = fit(&c, &o).expect("fit");
        t_fit_only = t_fit_only.min(t1.elapsed().as_secs_f64());
        t_fit = t_fit.min(t.elapsed().as_secs_f64());
        method = f.uncertainty.method.name().to_string();
    }
    std::fs::remove_file(&path).ok();
    println!("n_samples {n}");
    println!("uncertainty {method}");
    println!("allan_s {t_allan:.3}");
    println!("fit_s {t_fit:.3}");
    println!("fit_only_s {t_fit_only:.3}");
    println!("ratio {:.2}", t_fit / t_allan);
}
