//! Calibration and efficiency study of the a1 uncertainty of `fit` and the b0 interval of
//! `sweep` (issue 4, items 3 and 4).
//!
//! ```text
//! cargo run --release -p gyronoise --example calibration -- --runs 200 --sweeps 100
//!     [--seed S] [--regimes a,b1,b4,b16,c,short,d,e,f,g,h,i,j] [--replicates B] [--samples N]
//!     [--no-lines]
//!     [--weighting gls|uncertainty|none] [--terms a0,a1,...] [--dump]
//!     [--uncertainty bootstrap|analytic|independent]
//! ```
//!
//! For each regime, `--runs` records are simulated with [`gyronoise::sim`] (seeded), read
//! as counts, and fitted by `fit` with the default options (GLS weighting, the counting
//! model for a2, non-negative, all five terms, bootstrap standard errors with the
//! counting readout simulated; `--weighting`/`--terms` change the fit under test,
//! `--replicates 0` replaces the bootstrap by the least-squares errors for quick
//! efficiency runs); `--sweeps` sweeps of five runs (b0 = 14, b1 = 3.8 in 1e-8 deg^2/h,
//! intensities 0.22, 0.36, 0.44, 0.57, 0.68 V as docs/conventions.md §6's campaign 1) are fitted by
//! `sweep`. Regimes (tau0 = 1 s, K = 1.38e5 pulses/rad, bias 10 deg/h, a1 = 20e-8 deg^2/h
//! for the single runs):
//!
//! - `a`: fine readout (256 counts per pulse), ARW dominant from tau0 up; N = 2^17.
//! - `b1`, `b4`, `b16`: the paper's gyro read out at 1, 4, 16 counts per pulse (one
//!   pulse 4.15e-4 deg; with plain counting quantization dominates ARW below
//!   a2/a1 = 775 s, and the counting error is white only from about 0.25 q^2/a1 = 775 s);
//!   N = 2^18 (73 h), so that the fit range reaches 9 h.
//! - `c`: ARW with bias instability B = 0.001 deg/h and rate random walk
//!   K = 0.001 deg/h/sqrt(h), fine readout; N = 2^17 (ARW dominates to about 0.4 h).
//! - `f`, `g`: regimes a and c at N = 2^24 (194 days): over the bootstrap's work limit,
//!   so the default fit's errors are the analytic ones (`--uncertainty analytic` asks
//!   for them in any regime); the table is in docs/calibration.md.
//! - `short`: regime b1 with N = 2^12 (68 min): a1 cannot be resolved; the column
//!   `resolv%` must be near 0 %.
//! - `f` (only when named in `--regimes`): regime a with N = 2^24 (194 days), the a1
//!   coverage at large N; above 2^22 samples `fit` skips the bootstrap, so this regime
//!   measures the fit's non-bootstrap errors (run it alone: `--regimes f --sweeps 0`).
//!
//! Sensor-like regimes (issues 11, 22), in a second table (`sensor_study`): records the
//! eq. 1 simulator cannot make, through [`gyronoise::sim::SensorStages`], analysed by the
//! one pipeline `gyronoise fit` runs ([`gyronoise::analysis::run`]: the outlier screen
//! judging outliers by their effect, the line scan, the curve, the default fit):
//!
//! - `d`: MEMS-like, 1e6 samples at 100 Hz (2.8 h): N = 0.3 deg/sqrt(h), B = 5 deg/h,
//!   K = 10 deg/h/sqrt(h), simulated at 400 Hz, first-order low-pass at 25 Hz (a quarter
//!   of the output rate), a boxcar of 4 and decimation by 4, LSB 0.15 of the output's
//!   per-sample noise (11.9 deg/h); read as a rate. The true N is the white level seen
//!   at tau well above the filter: N^2 plus the rounding's q^2 tau0 / 12 (0.03 %).
//! - `e`: regime c plus a Gauss–Markov bump (q_c = 0.046 deg/h/sqrt(h), T_c = 100 s)
//!   and a 10-minute sinusoid (3e-3 deg/h), each about the level of c's curve where it
//!   peaks; read as counts.
//! - `h`: the third real record of issue 22 as a simulation: 0.9 h at 100 Hz, d's filter
//!   chain, 0.01 deg/s output steps (LSB 36 deg/h), a 0.19 Hz sinusoid of 50 deg/h (a
//!   temperature control cycle: a plateau in the Allan deviation near 2 s), lines of
//!   15 deg/h at 5.8, 8.8, 19.5 and 23.9 Hz, N = 0.3, B = 3 deg/h (a floor near 2 deg/h),
//!   no rate random walk.
//! - `i`: regime d with isolated spikes of 30 sigma of the output's per-sample noise,
//!   either sign, 3 per 1e6 samples on average (the first real record of issue 22).
//! - `j`: regime d with such spikes in 0.03 % of the samples (the second real record).
//!
//! Its columns, for each of N, B, K in their IEEE units: the share of runs resolved
//! (`res%`), the coverage of the 95 % interval among the resolved (`cov|r%`), the share of
//! all runs resolved with the truth outside the interval (`wrong%`, the failure that
//! matters), the share whose reading covers the truth (`read%`: the interval of a
//! resolved term, `[0, upper_95]` of an unresolved one), the mean resolved value over the
//! truth (`/tru`); then the share of records in which outliers were found (`outl%`), in
//! which they moved N beyond its error (`moved%`), whose model the adequacy test rejects
//! (`rej%`), which the fit's stationarity check calls not stationary (`nst%`, false
//! alarms: every record here is stationary), the median start of the fit range and the median seconds per run (with the
//! runs in parallel on every core). `--no-lines` gives the fit no spectral lines (the
//! comparison of docs/fit.md). The table and its command are in docs/calibration.md.
//!
//! Columns: coverage of the nominal 95 % interval a1 ± 1.96 se with the fit under test
//! (`cov`, the bootstrap se by default), with the least-squares se of the `uncertainty`
//! weighting that takes the points as independent (`cov_wls`) and with the GLS
//! least-squares se (`cov_gls`); the mean estimate over the truth (`mean/tru`); the
//! median se over the empirical spread (`se/sd`); the variance of the estimate over the
//! Cramér–Rao bound 2 a1^2 / N of white rate noise alone (`var/CRB`; the bound holds for
//! regime a — elsewhere the column still compares the estimators); the mean squared
//! error over the same bound of the comparison fits — `uncertainty` weighting, GLS,
//! GLS with a2 fitted (`--quantization fit`), unweighted (all with the counting model
//! otherwise) and the MATLAB `allanvar` slope-line reading; the share of runs whose a1
//! is resolved and whose a2 was held at the counting value; and the coverage of the
//! 95 % b0 and b1 intervals of `sweep`, OLS (default, Student t) and weighted by the
//! runs' a1 se (`--weight-by-a1`).
//!
//! ## Measured
//!
//! `--runs 200 --sweeps 100 --seed 7` (2026-12-14, 2 cores, 46 min; default fit: GLS,
//! counting model, bootstrap with 100 replicates):
//!
//! ```text
//! regime       N   cov% cov_wls cov_gls mean/tru  se/sd  var/CRB  wls/CRB  gls/CRB fita2/CRB  unw/CRB matlab/CRB  resolv%  a2fix% b0_ols%  b0_wt% b1_ols% b1_wt%
//! a       131072   94.5    80.5    95.0   0.9994   0.99     1.04     1.10     1.05      2.80     2.02      86.28    100.0   100.0    97.0    95.0   92.0   95.0
//! b1      262144   93.5    97.0    95.5   0.9950   0.97   694.52   837.27   684.95 131072.00   940.35 3100749663.68    100.0   100.0    94.0    95.0   91.0   94.0
//! b4      262144   93.0    93.5    93.5   1.0001   0.96    42.42    54.64    42.28  36124.00    54.17    3187.81    100.0   100.0    99.0    96.0   99.0   98.0
//! b16     262144   97.5    83.5    97.0   0.9995   0.98     4.59     5.31     4.63   1130.02     8.40    1457.32    100.0   100.0    96.0    95.0   96.0   97.0
//! c       131072   95.5    86.0    94.5   1.0003   1.03     0.99     1.06     0.99      2.90     1.60      19.02    100.0   100.0    93.0    96.0   90.0   94.0
//! short     4096  100.0   100.0   100.0   0.0000    inf     0.00  2048.00  2048.00   2048.00 20263984.46 67205251.94      0.0     0.0     0.0   100.0    0.0  100.0
//! ```
//!
//! Reading: the default a1 interval covers 93–97.5 % in every regime, with the median
//! se within 4 % of the empirical spread; least squares that take the points as
//! independent (`cov_wls`) cover 80–86 % where ARW dominates. Where white rate noise is
//! all there is (a) the estimator's variance is 1.04 times the Cramér–Rao bound; the
//! unweighted fit's is 2.0 times, fitting a2 instead of holding it at the counting
//! value 2.8 times, the MATLAB slope-line reading 86 times. In regime b the CRB columns
//! are only a common scale (quantization, not white rate noise, limits a1 there). In
//! `short` (68 min of plain counting) a1 is not resolved in any run, so its interval is
//! not a confident number (the coverage there counts the unresolved interval
//! `[0, inf)`). The b0 interval of `sweep` covers 93–99 % (OLS, the default) and
//! 95–96 % (`--weight-by-a1`); the 99 % (b4, OLS) is 99 of 100 sweeps, which a
//! calibrated 95 % interval gives with probability 3.7 %; a second seed
//! (`--runs 0 --sweeps 100 --regimes b4 --seed 8`) gives 91 % (OLS) and 92 % (weighted),
//! so 95.0 % and 94.0 % over the 200 sweeps of both.
//!

use gyronoise::analysis::{run, AnalysisRequest};
use gyronoise::fit::fit;
use gyronoise::model::{
    FitOptions, FitWarning, ModelFit, Quantization, Term, TermSet, TermVerdict, Weighting,
};
use gyronoise::outliers::OutlierPolicy;
use gyronoise::sim::{
    run_seed, GyroParams, MarkovComponent, OutputKind, SensorStages, Simulator, SineComponent,
    Spikes, WhiteRate,
};
use gyronoise::sweep::{fit_sweep, SweepOptions, SweepRun};
use gyronoise::uncertainty::{Counting, UncertaintyMethod};
use gyronoise::units::A1_PAPER_UNIT_DEG2_PER_H;
use gyronoise::{compute, Curve, Estimator, InputKind, RateUnit, TauGrid};
use rayon::prelude::*;
use std::time::Instant;

const Z95: f64 = 1.959_963_984_540_054;

#[derive(Clone)]
struct Regime {
    name: &'static str,
    what: &'static str,
    base: GyroParams,
}

fn regimes(samples: Option<u64>) -> Vec<Regime> {
    let a1 = 20e-8;
    let base = GyroParams {
        white: WhiteRate::Arw {
            arw_deg_per_sqrt_h: f64::sqrt(a1),
        },
        bias_deg_per_h: 10.0,
        scale_factor_pulses_per_rad: 1.38e5,
        resolution: 256,
        tau0_s: 1.0,
        n_samples: samples.unwrap_or(1 << 17),
        ..GyroParams::default()
    };
    let b = |res: u32| GyroParams {
        resolution: res,
        n_samples: samples.unwrap_or(1 << 18),
        ..base.clone()
    };
    vec![
        Regime {
            name: "a",
            what: "fine readout (256/pulse), ARW",
            base: base.clone(),
        },
        Regime {
            name: "b1",
            what: "paper's gyro, 1 count/pulse",
            base: b(1),
        },
        Regime {
            name: "b4",
            what: "paper's gyro, 4 counts/pulse",
            base: b(4),
        },
        Regime {
            name: "b16",
            what: "paper's gyro, 16 counts/pulse",
            base: b(16),
        },
        Regime {
            name: "c",
            what: "ARW + BI 0.001 + RRW 0.001",
            base: GyroParams {
                bias_instability_deg_per_h: 0.001,
                rrw_deg_per_h_per_sqrt_h: 0.001,
                ..base.clone()
            },
        },
        Regime {
            name: "f",
            what: "regime a at 2^24 samples (194 days)",
            base: GyroParams {
                n_samples: samples.unwrap_or(1 << 24),
                ..base.clone()
            },
        },
        Regime {
            name: "g",
            what: "regime c at 2^24 samples (194 days)",
            base: GyroParams {
                bias_instability_deg_per_h: 0.001,
                rrw_deg_per_h_per_sqrt_h: 0.001,
                n_samples: samples.unwrap_or(1 << 24),
                ..base.clone()
            },
        },
        Regime {
            name: "short",
            what: "paper's gyro, 1/pulse, 2^12 s",
            base: GyroParams {
                n_samples: samples.unwrap_or(1 << 12),
                ..b(1)
            },
        },
    ]
}

/// One analysed run: the fit under test, and the comparison fits.
struct RunResult {
    a1: f64,
    se_boot: f64,
    resolved: bool,
    /// Uncertainty-weighted fit, least-squares se (points taken as independent).
    a1_wls: f64,
    se_wls: f64,
    /// GLS fit, its least-squares se (the working covariance of the points).
    a1_gls: f64,
    se_gls: f64,
    /// GLS with a2 fitted (`Quantization::Fit`).
    a1_fit_a2: f64,
    a1_unweighted: f64,
    a1_matlab: f64,
    /// The counting model held a2 at the counting value.
    a2_fixed: bool,
    /// Start of the fit range, s.
    tau_min_s: f64,
    /// The nuisance coefficients a0, a3, a4 of the fit under test and whether resolved.
    nuisance: [(f64, bool); 3],
    /// The bootstrap's lack-of-fit factor, and whether it bias-corrected a1.
    chi2_inflation: f64,
    bias_corrected: bool,
}

fn curve_of(p: &GyroParams) -> (Curve, Counting) {
    let s = Simulator::new(p)
        .expect("valid parameters")
        .into_series(OutputKind::Counts)
        .expect("series");
    let c = compute(&s, Estimator::Oavar, &TauGrid::Octave).expect("curve");
    (c, Counting::of_series(&s, p.counts_per_rad()))
}

/// The fit under test: the library's defaults (or `--weighting`), with the bootstrap
/// (`--replicates 0`: the least-squares errors only, for quick efficiency runs).
fn default_fit(c: &Curve, k: Counting, cfg: &Config, seed: u64) -> ModelFit {
    let mut o = FitOptions::new();
    if let Some(w) = cfg.weighting {
        o.weighting = w;
    }
    if let Some(t) = cfg.terms {
        o.terms = t;
    }
    o.counting = Some(k);
    o.bootstrap.replicates = cfg.replicates;
    o.bootstrap.seed = seed;
    if cfg.replicates == 0 {
        o.uncertainty = UncertaintyMethod::Independent;
    }
    if let Some(u) = cfg.uncertainty {
        o.uncertainty = u;
    }
    fit(c, &o).expect("fit")
}

/// The MATLAB `allanvar` example's ARW reading: the -1/2 line through the OADEV point
/// whose log-log slope (to the next point) is nearest -1/2, read at tau = 1 h (tau in
/// h, rate in deg/h: N in deg/sqrt(h), a1 = N^2).
fn matlab_a1(c: &Curve) -> f64 {
    let pts = &c.points;
    let mut best = (f64::INFINITY, 0);
    for i in 0..pts.len() - 1 {
        let s = (pts[i + 1].deviation.ln() - pts[i].deviation.ln())
            / (pts[i + 1].tau_s.ln() - pts[i].tau_s.ln());
        if (s + 0.5).abs() < best.0 {
            best = ((s + 0.5).abs(), i);
        }
    }
    let p = &pts[best.1];
    p.variance * p.tau_s / 3600.0
}

fn analyse(p: &GyroParams, cfg: &Config) -> RunResult {
    let (c, k) = curve_of(p);
    let f = default_fit(&c, k, cfg, p.seed ^ 0x5eed);
    // The comparison fits: the same options (counting model included) but another
    // weighting, or a2 fitted, with the least-squares errors.
    let mut o = FitOptions::new();
    if let Some(t) = cfg.terms {
        o.terms = t;
    }
    o.counting = Some(k);
    o.uncertainty = UncertaintyMethod::Independent;
    o.weighting = Weighting::Uncertainty;
    let fw = fit(&c, &o).expect("fit");
    o.weighting = Weighting::Gls;
    let fg = fit(&c, &o).expect("fit");
    o.quantization = Quantization::Fit;
    let fq = fit(&c, &o).expect("fit");
    o.quantization = Quantization::Counting;
    o.weighting = Weighting::None;
    let fu = fit(&c, &o).expect("fit");
    let a1 = |f: &ModelFit| f.coefficients[1].value.unwrap_or(0.0);
    let se = |f: &ModelFit| f.coefficients[1].stderr.unwrap_or(f64::NAN);
    RunResult {
        a1: a1(&f),
        se_boot: se(&f),
        resolved: f.coefficients[1].resolved,
        a1_wls: a1(&fw),
        se_wls: se(&fw),
        a1_gls: a1(&fg),
        se_gls: se(&fg),
        a1_fit_a2: a1(&fq),
        a1_unweighted: a1(&fu),
        a1_matlab: matlab_a1(&c),
        a2_fixed: f.counting.is_some_and(|m| m.a2_fixed),
        tau_min_s: f.tau_range_s.0,
        nuisance: [0, 3, 4].map(|j| {
            let c = f.coefficients[j];
            (c.value.unwrap_or(0.0), c.resolved)
        }),
        chi2_inflation: f.uncertainty.chi2_inflation,
        bias_corrected: f.warnings.iter().any(|w| match w {
            FitWarning::BiasCorrected { changes } => {
                changes.iter().any(|(t, _)| *t == Term::AngleRandomWalk)
            }
            _ => false,
        }),
    }
}

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len() as f64
}

fn var(v: &[f64], about: f64) -> f64 {
    v.iter().map(|x| (x - about).powi(2)).sum::<f64>() / (v.len() as f64 - 1.0)
}

/// The median (NaN for no values: `--runs 0` studies the sweeps alone).
fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v.get(v.len() / 2).copied().unwrap_or(f64::NAN)
}

struct SweepResult {
    ols: bool,
    weighted: bool,
    ols_b1: bool,
    weighted_b1: bool,
}

fn sweep_once(r: &Regime, seed: u64, cfg: &Config) -> SweepResult {
    let (b0, b1) = (14.0, 3.8);
    let ps = [0.22, 0.36, 0.44, 0.57, 0.68];
    let runs: Vec<SweepRun> = ps
        .par_iter()
        .enumerate()
        .map(|(j, &pv)| {
            let p = GyroParams {
                white: WhiteRate::Split {
                    b0_1e8_deg2_per_h: b0,
                    b1_1e8_deg2_per_h_v: b1,
                    intensity_v: pv,
                },
                seed: run_seed(seed, j),
                ..r.base.clone()
            };
            let (c, k) = curve_of(&p);
            let f = default_fit(&c, k, cfg, p.seed ^ 0x5eed);
            let (a1, se) = f.a1_paper_units();
            SweepRun {
                campaign: "c".into(),
                current_ma: j as f64,
                intensity: pv,
                a1,
                a1_stderr: Some(se),
            }
        })
        .collect();
    let o = fit_sweep(&runs, SweepOptions::default()).expect("sweep")[0].clone();
    let w = fit_sweep(
        &runs,
        SweepOptions {
            weight_by_a1_uncertainty: true,
        },
    )
    .expect("sweep")[0]
        .clone();
    let inside = |ci: (f64, f64), t: f64| ci.0 <= t && t <= ci.1;
    if cfg.dump {
        let a: Vec<String> = runs
            .iter()
            .map(|r| format!("{:.3}±{:.3}", r.a1, r.a1_stderr.unwrap_or(f64::NAN)))
            .collect();
        eprintln!(
            "    sweep a1 [{}] b0 ols {:.3}±{:.3} wt {:.3}±{:.3}",
            a.join(" "),
            o.b0,
            o.b0_stderr,
            w.b0,
            w.b0_stderr
        );
    }
    SweepResult {
        ols: inside(o.b0_ci95, b0),
        weighted: inside(w.b0_ci95, b0),
        ols_b1: inside(o.b1_ci95, b1),
        weighted_b1: inside(w.b1_ci95, b1),
    }
}

fn pct(k: usize, n: usize) -> f64 {
    100.0 * k as f64 / n.max(1) as f64
}

/// The study's settings.
struct Config {
    replicates: usize,
    weighting: Option<Weighting>,
    terms: Option<TermSet>,
    /// `--uncertainty`: the method of the fit under test (default: the library's).
    uncertainty: Option<UncertaintyMethod>,
    dump: bool,
    /// `--no-lines`: the fit knows of no spectral lines (the sensor study's comparison).
    no_lines: bool,
}

fn main() {
    let mut runs = 200usize;
    let mut sweeps = 100usize;
    let mut seed = 1u64;
    let mut cfg = Config {
        replicates: gyronoise::uncertainty::DEFAULT_REPLICATES,
        weighting: None,
        terms: None,
        uncertainty: None,
        dump: false,
        no_lines: false,
    };
    let mut samples: Option<u64> = None;
    let mut names: Vec<String> = [
        "a", "b1", "b4", "b16", "c", "short", "d", "e", "h", "i", "j",
    ]
    .map(String::from)
    .to_vec();
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut i = 0;
    while i < args.len() {
        let v = args.get(i + 1).cloned().unwrap_or_default();
        match args[i].as_str() {
            "--runs" => runs = v.parse().expect("--runs N"),
            "--sweeps" => sweeps = v.parse().expect("--sweeps N"),
            "--seed" => seed = v.parse().expect("--seed S"),
            "--replicates" => cfg.replicates = v.parse().expect("--replicates B"),
            "--weighting" => cfg.weighting = Some(v.parse().expect("--weighting W")),
            "--dump" => {
                cfg.dump = true;
                i += 1;
                continue;
            }
            "--no-lines" => {
                cfg.no_lines = true;
                i += 1;
                continue;
            }
            "--uncertainty" => cfg.uncertainty = Some(v.parse().expect("--uncertainty M")),
            "--terms" => cfg.terms = Some(v.parse().expect("--terms a0,a1,...")),
            "--samples" => samples = Some(v.parse::<f64>().expect("--samples N") as u64),
            "--regimes" => names = v.split(',').map(String::from).collect(),
            other => panic!("unknown argument {other}"),
        }
        i += 2;
    }
    let weighting = cfg.weighting.unwrap_or(FitOptions::new().weighting);
    println!(
        "calibration study: {runs} runs and {sweeps} sweeps per regime, seed {seed}, {} bootstrap replicates, fit weighting {}",
        cfg.replicates,
        weighting.name()
    );
    println!(
        "{:<6} {:>7} {:>6} {:>7} {:>7} {:>8} {:>6} {:>8} {:>8} {:>8} {:>9} {:>8} {:>10} {:>8} {:>7} {:>7} {:>7} {:>6} {:>6}",
        "regime", "N", "cov%", "cov_wls", "cov_gls", "mean/tru", "se/sd", "var/CRB", "wls/CRB",
        "gls/CRB", "fita2/CRB", "unw/CRB", "matlab/CRB", "resolv%", "a2fix%", "b0_ols%", "b0_wt%", "b1_ols%", "b1_wt%"
    );
    for r in regimes(samples)
        .into_iter()
        .filter(|r| names.iter().any(|n| n == r.name))
    {
        let t0 = Instant::now();
        let truth = r.base.white.a1_deg2_per_h();
        let n = r.base.n_samples;
        let rs: Vec<RunResult> = (0..runs)
            .into_par_iter()
            .map(|k| {
                let p = GyroParams {
                    seed: run_seed(seed.wrapping_add(1000 * r.name.len() as u64), k)
                        ^ r.name.as_bytes()[0] as u64,
                    ..r.base.clone()
                };
                analyse(&p, &cfg)
            })
            .collect();
        if cfg.dump {
            for x in &rs {
                eprintln!(
                    "    a1 {:.4e} se {:.3e} resolved {} a2_fixed {} tau_min {} gls {:.4e} ± {:.3e} k {:.3} bc {} a0,a3,a4 {:?}",
                    x.a1, x.se_boot, x.resolved, x.a2_fixed, x.tau_min_s, x.a1_gls, x.se_gls, x.chi2_inflation, x.bias_corrected, x.nuisance
                );
            }
        }
        let a1: Vec<f64> = rs.iter().map(|x| x.a1).collect();
        let covered = |v: &dyn Fn(&RunResult) -> (f64, f64)| {
            rs.iter()
                .filter(|x| {
                    let (a, se) = v(x);
                    (a - truth).abs() <= Z95 * se
                })
                .count()
        };
        let cov = covered(&|x| (x.a1, x.se_boot));
        let cov_wls = covered(&|x| (x.a1_wls, x.se_wls));
        let cov_gls = covered(&|x| (x.a1_gls, x.se_gls));
        let m = mean(&a1);
        let v = var(&a1, m);
        let se_med = median(rs.iter().map(|x| x.se_boot).collect());
        // The Cramér–Rao bound of white rate noise alone, 2 a1^2 / N; the comparisons
        // are mean squared errors about the truth over it (the MATLAB reading is biased
        // where quantization or bias instability touch its point). The bound holds for
        // regime a only; elsewhere the ratios still compare the estimators.
        let crb = 2.0 * truth * truth / n as f64;
        let mse = |f: &dyn Fn(&RunResult) -> f64| {
            rs.iter().map(|x| (f(x) - truth).powi(2)).sum::<f64>() / rs.len() as f64 / crb
        };
        let resolved = rs.iter().filter(|x| x.resolved).count();
        let sw: Vec<SweepResult> = (0..sweeps)
            .map(|k| {
                sweep_once(
                    &r,
                    run_seed(seed ^ 0xabcdef ^ r.name.as_bytes()[0] as u64, 10_000 + k),
                    &cfg,
                )
            })
            .collect();
        let c =
            |f: &dyn Fn(&SweepResult) -> bool| pct(sw.iter().filter(|s| f(s)).count(), sw.len());
        println!(
            "{:<6} {:>7} {:>6.1} {:>7.1} {:>7.1} {:>8.4} {:>6.2} {:>8.2} {:>8.2} {:>8.2} {:>9.2} {:>8.2} {:>10.2} {:>8.1} {:>7.1} {:>7.1} {:>7.1} {:>6.1} {:>6.1}",
            r.name,
            n,
            pct(cov, runs),
            pct(cov_wls, runs),
            pct(cov_gls, runs),
            m / truth,
            se_med / v.sqrt(),
            v / crb,
            mse(&|x| x.a1_wls),
            mse(&|x| x.a1_gls),
            mse(&|x| x.a1_fit_a2),
            mse(&|x| x.a1_unweighted),
            mse(&|x| x.a1_matlab),
            pct(resolved, runs),
            pct(rs.iter().filter(|x| x.a2_fixed).count(), runs),
            c(&|s| s.ols),
            c(&|s| s.weighted),
            c(&|s| s.ols_b1),
            c(&|s| s.weighted_b1),
        );
        eprintln!(
            "  [{} ({}): {:.1} s; a1 sd {:.3e}, median se {:.3e}, sqrt(CRB) {:.3e}, truth {:.3e} deg^2/h ({} 1e-8)]",
            r.name,
            r.what,
            t0.elapsed().as_secs_f64(),
            v.sqrt(),
            se_med,
            crb.sqrt(),
            truth,
            truth / A1_PAPER_UNIT_DEG2_PER_H
        );
    }
    sensor_study(&names, samples, runs, seed, &cfg);
}

// ---- Sensor-like regimes (issues 11, 22): filters, output steps, correlated and periodic
// noise, outliers, through the one pipeline `gyronoise fit` runs (analysis::run).

/// A sensor-like regime: eq. 1 parameters, the sensor stages, what the record holds and
/// the true IEEE terms the fit should report (N the white level seen at tau well above
/// the filters, B the flicker floor, K the rate random walk).
#[derive(Clone)]
struct SensorRegime {
    name: &'static str,
    what: &'static str,
    base: GyroParams,
    stages: SensorStages,
    output: OutputKind,
    /// True N, B, K in their IEEE units.
    truth: [f64; 3],
}

/// The IEEE terms the sensor study judges, in the order of `SensorRegime::truth`.
const SENSOR_TERMS: [Term; 3] = [
    Term::AngleRandomWalk,
    Term::BiasInstability,
    Term::RateRandomWalk,
];

/// The MEMS-like part of regime d: N = 0.3 deg/sqrt(h), B = 5 deg/h, K = 10
/// deg/h/sqrt(h) at 100 Hz, 1e6 samples (2.8 h).
fn mems_params(samples: Option<u64>) -> GyroParams {
    GyroParams {
        white: WhiteRate::Arw {
            arw_deg_per_sqrt_h: 0.3,
        },
        bias_instability_deg_per_h: 5.0,
        rrw_deg_per_h_per_sqrt_h: 10.0,
        tau0_s: 0.01,
        n_samples: samples.unwrap_or(1_000_000),
        ..GyroParams::default()
    }
}

/// A MEMS part's output chain for `p`: internal rate 4 / tau0, first-order low-pass at a
/// quarter of the output rate, a boxcar of the 4 internal samples per output sample.
fn mems_chain(p: &GyroParams) -> gyronoise::sim::analytic::WhiteChain {
    let bandwidth = 0.25 / p.tau0_s;
    gyronoise::sim::analytic::WhiteChain {
        arw_deg_per_sqrt_h: p.white.arw_deg_per_sqrt_h(),
        tau0_s: p.tau0_s,
        lowpass_tc_s: Some(1.0 / (2.0 * std::f64::consts::PI * bandwidth)),
        taps: 4,
        decimation: 4,
    }
}

/// The output's per-sample white noise of `p` through [`mems_chain`], deg/h.
fn mems_sigma(p: &GyroParams) -> f64 {
    mems_chain(p).autocov(0).sqrt()
}

/// [`mems_chain`]'s stages with an LSB of `lsb` deg/h (regime d: 0.15 of the output's
/// per-sample white noise).
fn mems_stages(p: &GyroParams, lsb: f64) -> SensorStages {
    let chain = mems_chain(p);
    SensorStages {
        lowpass_bandwidth_hz: Some(0.25 / p.tau0_s),
        decimation: chain.decimation,
        lsb_deg_per_h: Some(lsb),
        ..SensorStages::none()
    }
}

/// A Markov bump near 100 s and a 10-minute sinusoid (a temperature control cycle), each
/// peaking at about the level of regime c's curve there.
fn bump_and_sine() -> SensorStages {
    SensorStages {
        markov: vec![MarkovComponent {
            qc_deg_per_h_per_sqrt_h: 0.046,
            tc_s: 100.0,
        }],
        sines: vec![SineComponent {
            amplitude_deg_per_h: 0.003,
            frequency_hz: 1.0 / 600.0,
            phase_deg: None,
        }],
        ..SensorStages::none()
    }
}

/// A sine of random phase.
fn sine(amplitude_deg_per_h: f64, frequency_hz: f64) -> SineComponent {
    SineComponent {
        amplitude_deg_per_h,
        frequency_hz,
        phase_deg: None,
    }
}

/// The white level a MEMS record of `p` with LSB `q` holds at tau well above the filter:
/// N^2 plus the rounding's white noise, q^2 / 12 per sample (deg/sqrt(h)).
fn mems_true_n(p: &GyroParams, q: f64) -> f64 {
    (p.white.a1_deg2_per_h() + q * q / 12.0 * p.tau0_s / 3600.0).sqrt()
}

fn sensor_regimes(samples: Option<u64>) -> Vec<SensorRegime> {
    let d = mems_params(samples);
    let d_lsb = 0.15 * mems_sigma(&d);
    let d_stages = mems_stages(&d, d_lsb);
    let d_truth = [
        mems_true_n(&d, d_lsb),
        d.bias_instability_deg_per_h,
        d.rrw_deg_per_h_per_sqrt_h,
    ];
    // Isolated spikes of 30 sigma of the output's per-sample noise, either sign.
    let spike_deg_per_h = 30.0 * mems_sigma(&d);
    let spiked = |probability: f64| SensorStages {
        spikes: Some(Spikes {
            size_deg_per_h: spike_deg_per_h,
            probability,
        }),
        ..d_stages.clone()
    };
    // Regime h: the third real record of issue 22 (0.9 h at 100 Hz, 0.01 deg/s steps,
    // a 0.19 Hz temperature-control cycle making a plateau near 2 s, narrow lines at
    // 5.8-23.9 Hz, a flicker floor near 2 deg/h and no rate random walk).
    let h = GyroParams {
        bias_instability_deg_per_h: 3.0,
        rrw_deg_per_h_per_sqrt_h: 0.0,
        n_samples: samples.unwrap_or(324_000),
        ..mems_params(None)
    };
    let h_lsb = 0.01 * 3600.0;
    let h_stages = SensorStages {
        sines: vec![
            sine(50.0, 0.19),
            sine(15.0, 5.8),
            sine(15.0, 8.8),
            sine(15.0, 19.5),
            sine(15.0, 23.9),
        ],
        ..mems_stages(&h, h_lsb)
    };
    let c = regimes(samples)
        .into_iter()
        .find(|r| r.name == "c")
        .expect("regime c")
        .base;
    vec![
        SensorRegime {
            name: "d",
            what: "MEMS-like: 100 Hz, 25 Hz low-pass, decimation 4, LSB 0.15 sigma",
            truth: d_truth,
            base: d.clone(),
            stages: d_stages.clone(),
            output: OutputKind::IdealRate,
        },
        SensorRegime {
            name: "e",
            what: "regime c + Markov bump (T_c 100 s) + 10 min sinusoid",
            truth: [
                c.white.arw_deg_per_sqrt_h(),
                c.bias_instability_deg_per_h,
                c.rrw_deg_per_h_per_sqrt_h,
            ],
            base: c,
            stages: bump_and_sine(),
            output: OutputKind::Counts,
        },
        SensorRegime {
            name: "h",
            what: "0.9 h MEMS: 0.01 deg/s LSB, 0.19 Hz sine, lines 5.8-23.9 Hz, B 3, no K",
            truth: [mems_true_n(&h, h_lsb), h.bias_instability_deg_per_h, 0.0],
            base: h,
            stages: h_stages,
            output: OutputKind::IdealRate,
        },
        SensorRegime {
            name: "i",
            what: "regime d + isolated 30-sigma spikes, 3 per 1e6 samples",
            truth: d_truth,
            base: d.clone(),
            stages: spiked(3e-6),
            output: OutputKind::IdealRate,
        },
        SensorRegime {
            name: "j",
            what: "regime d + 30-sigma spikes in 0.03 % of samples",
            truth: d_truth,
            base: d,
            stages: spiked(3e-4),
            output: OutputKind::IdealRate,
        },
    ]
}

/// One term of one run as the fit reports it, in its IEEE unit.
#[derive(Clone, Copy)]
struct TermRun {
    value: f64,
    se: f64,
    verdict: TermVerdict,
    upper_95: Option<f64>,
}

impl TermRun {
    fn resolved(&self) -> bool {
        self.verdict.is_resolved()
    }

    /// Resolved with `truth` inside `value ± 1.96 se`.
    fn covers(&self, truth: f64) -> bool {
        self.resolved() && (self.value - truth).abs() <= Z95 * self.se
    }

    /// What the user reads covers `truth`: the interval of a resolved term, `[0, upper
    /// 95 %]` of an unresolved one (`[0, inf)` without a bound).
    fn honest(&self, truth: f64) -> bool {
        if self.resolved() {
            self.covers(truth)
        } else {
            self.upper_95.is_none_or(|u| truth <= u)
        }
    }
}

struct SensorResult {
    terms: [TermRun; 3],
    tau_min_s: f64,
    seconds: f64,
    /// The screen found outliers.
    outliers: bool,
    /// The outliers moved N beyond its error.
    n_moved: bool,
    /// The model adequacy test's verdict (`None` when the fit made none).
    rejected: Option<bool>,
    /// The fit's stationarity check called the record not stationary (a false alarm:
    /// these records are stationary).
    not_stationary: bool,
}

/// One run of `r` through `gyronoise fit`'s default chain ([`gyronoise::analysis::run`]:
/// the outlier screen judging outliers by their effect, the curve, the fit).
fn analyse_sensor(r: &SensorRegime, seed: u64, cfg: &Config) -> SensorResult {
    let t0 = Instant::now();
    let p = GyroParams {
        seed,
        ..r.base.clone()
    };
    let s = Simulator::with_stages(&p, &r.stages)
        .expect("valid parameters")
        .into_series(r.output)
        .expect("series");
    let mut o = FitOptions::new();
    if let Some(w) = cfg.weighting {
        o.weighting = w;
    }
    if let Some(t) = cfg.terms {
        o.terms = t;
    }
    o.bootstrap.replicates = cfg.replicates;
    o.bootstrap.seed = seed ^ 0x5eed;
    if cfg.replicates == 0 {
        o.uncertainty = UncertaintyMethod::Independent;
    }
    if let Some(u) = cfg.uncertainty {
        o.uncertainty = u;
    }
    if cfg.no_lines {
        o.spectral_lines = Some(gyronoise::psd::RecordLines {
            lines: Vec::new(),
            bin_hz: 0.0,
            dof: 0.0,
        });
    }
    let input = match r.output {
        OutputKind::Counts => InputKind::Counts {
            scale_factor_per_rad: p.counts_per_rad(),
        },
        _ => InputKind::Rate(RateUnit::DegPerHour),
    };
    let req = AnalysisRequest::fitted(Estimator::Oavar, TauGrid::Octave, o, OutlierPolicy::Flag);
    let a = run(s, input, &req).expect("analysis");
    let f = a.fit.expect("fit");
    let terms = SENSOR_TERMS.map(|t| {
        let k = f.terms.get(t);
        TermRun {
            value: k.value.unwrap_or(0.0),
            se: k.stderr.unwrap_or(f64::INFINITY),
            verdict: f.verdict(t),
            upper_95: f.upper_95(t),
        }
    });
    SensorResult {
        terms,
        tau_min_s: f.tau_range_s.0,
        seconds: t0.elapsed().as_secs_f64(),
        outliers: a.outliers.any(),
        n_moved: f
            .outlier_effect
            .iter()
            .any(|e| e.term == Term::AngleRandomWalk && e.moved),
        rejected: f
            .adequacy
            .map(|a| a.verdict == gyronoise::model::Verdict::Rejected),
        not_stationary: f.stationarity.is_some_and(|s| !s.stationary),
    }
}

/// The sensor-like regimes' table. Per IEEE term (N, B, K): the share of runs resolved
/// (`res`), the coverage of the 95 % interval among the resolved (`cov|r`), the share
/// resolved with the truth outside the interval (`wrong`, the failure that matters, over
/// all runs), the share whose reading covers the truth (`read`: the interval of a resolved
/// term, `[0, upper_95]` of an unresolved one), and the mean resolved value over the
/// truth (`/tru`). Then the share of records with outliers found (`outl%`), with N moved
/// by them (`moved%`), with the model rejected (`rej%`), called not stationary by the
/// fit's check (`nst%`, a false alarm here), the median start of the fit range and the
/// median seconds per run.
fn sensor_study(names: &[String], samples: Option<u64>, runs: usize, seed: u64, cfg: &Config) {
    let chosen: Vec<SensorRegime> = sensor_regimes(samples)
        .into_iter()
        .filter(|r| names.iter().any(|n| n == r.name))
        .collect();
    if chosen.is_empty() {
        return;
    }
    println!();
    print!("{:<6} {:>8}", "regime", "samples");
    for t in ["N", "B", "K"] {
        for c in ["res%", "cov|r%", "wrong%", "read%", "/tru"] {
            print!(" {:>8}", format!("{t}{c}"));
        }
    }
    println!(
        " {:>6} {:>7} {:>6} {:>6} {:>8} {:>6}",
        "outl%", "moved%", "rej%", "nst%", "tau_min", "s/run"
    );
    for r in chosen {
        let t0 = Instant::now();
        let rs: Vec<SensorResult> = (0..runs)
            .into_par_iter()
            .map(|k| {
                analyse_sensor(
                    &r,
                    run_seed(seed.wrapping_add(77) ^ r.name.as_bytes()[0] as u64, k),
                    cfg,
                )
            })
            .collect();
        let n = rs.len();
        let count = |f: &dyn Fn(&SensorResult) -> bool| rs.iter().filter(|x| f(x)).count();
        print!("{:<6} {:>8}", r.name, r.base.n_samples);
        for (j, &truth) in r.truth.iter().enumerate() {
            let resolved = count(&|x| x.terms[j].resolved());
            let covered = count(&|x| x.terms[j].covers(truth));
            let values: Vec<f64> = rs
                .iter()
                .filter(|x| x.terms[j].resolved())
                .map(|x| x.terms[j].value)
                .collect();
            let ratio = if truth > 0.0 && !values.is_empty() {
                format!("{:.3}", mean(&values) / truth)
            } else {
                "-".into()
            };
            print!(
                " {:>8.1} {:>8} {:>8.1} {:>8.1} {:>8}",
                pct(resolved, n),
                if resolved > 0 {
                    format!("{:.1}", pct(covered, resolved))
                } else {
                    "-".into()
                },
                pct(resolved - covered, n),
                pct(count(&|x| x.terms[j].honest(truth)), n),
                ratio
            );
        }
        println!(
            " {:>6.1} {:>7.1} {:>6.1} {:>6.1} {:>8.3} {:>6.2}",
            pct(count(&|x| x.outliers), n),
            pct(count(&|x| x.n_moved), n),
            pct(count(&|x| x.rejected == Some(true)), n),
            pct(count(&|x| x.not_stationary), n),
            median(rs.iter().map(|x| x.tau_min_s).collect()),
            median(rs.iter().map(|x| x.seconds).collect()),
        );
        // Why N was not resolved, by verdict.
        let mut why: Vec<(&str, usize)> = Vec::new();
        for x in rs.iter().filter(|x| !x.terms[0].resolved()) {
            let w = x.terms[0].verdict.name();
            match why.iter_mut().find(|(k, _)| *k == w) {
                Some(e) => e.1 += 1,
                None => why.push((w, 1)),
            }
        }
        if cfg.dump {
            for x in &rs {
                let t = |j: usize| {
                    let k = x.terms[j];
                    format!(
                        "{:.4} ± {:.4} {} (ub {:?})",
                        k.value,
                        k.se,
                        k.verdict.name(),
                        k.upper_95
                    )
                };
                eprintln!(
                    "    N {}  B {}  K {}  tau_min {} rejected {:?} outliers {} moved {} ({:.1} s)",
                    t(0),
                    t(1),
                    t(2),
                    x.tau_min_s,
                    x.rejected,
                    x.outliers,
                    x.n_moved,
                    x.seconds
                );
            }
        }
        eprintln!(
            "  [{} ({}): {:.1} s; true N {:.4} deg/sqrt(h), B {:.4} deg/h, K {:.4} deg/h/sqrt(h); N unresolved by verdict {:?}]",
            r.name,
            r.what,
            t0.elapsed().as_secs_f64(),
            r.truth[0],
            r.truth[1],
            r.truth[2],
            why,
        );
    }
}
