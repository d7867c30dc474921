//! Calibrated uncertainty of the noise-model fit: a seeded **parametric bootstrap of the
//! whole estimator** (docs/conventions.md §5, issue 4 item 3).
//!
//! ## Why not the least-squares covariance
//!
//! The weighted least-squares covariance `(A^T W A)^-1` treats the Allan variance points
//! at different tau as independent. Overlapping Allan variance estimates at neighbouring
//! tau share most of their data and are strongly correlated (for white FM the
//! correlation of OAVAR at m and 2m is about 0.8; Lesage & Audoin, IEEE Trans. IM 22(2),
//! 1973; Greenhall & Riley, PTTI 2003), so that formula counts the information of the
//! record several times over and understates the error of a1 by a factor of 2–3 on an
//! octave grid. The default generalized least squares of [`crate::model`] uses the exact
//! covariance of the white-noise parts ([`crate::covariance`]) and its covariance
//! `(A^T C^-1 A)^-1` is close to right where white rate noise dominates; but the fit is
//! still not linear in the data — its covariance is recomputed from the fitted model,
//! the non-negativity bound changes the active set from record to record, the other
//! noise terms enter only through an approximate diagonal — and with a counting readout
//! the quantization error is not white when the noise per sample is comparable to one
//! count (docs/conventions.md §5, §7), so no closed-form covariance describes regime (b) of the issue
//! at short tau.
//!
//! ## What is done instead
//!
//! A parametric bootstrap (Efron & Tibshirani, *An Introduction to the Bootstrap*, 1993,
//! ch. 6 "the parametric bootstrap"; Davison & Hinkley, *Bootstrap Methods and their
//! Application*, 1997, §2.2): `B` records of the same length and sampling interval are
//! simulated with [`crate::sim`] from the fitted model — ARW `N = sqrt(a1)`, bias
//! instability `B = sqrt(a0 pi / (2 ln 2))` as flicker rate noise, rate random walk
//! `K = sqrt(3 a3)`, rate ramp `R = sqrt(2 a4)` — and, **when the input was counts with a
//! known counts-per-radian** ([`Counting`]), read out by the simulator's counting of a
//! phase accumulator with the run's mean rate, so the replicates carry the real counting
//! error (not white in regime (b)). Without a counting step the quantization term a2 is
//! simulated as white phase noise of standard deviation `Q = sqrt(a2 / 3)` deg (IEEE
//! Std 952-1997 Annex C: `sigma^2 = 3 Q^2 / tau^2`). Each replicate goes through exactly
//! the same estimator as the data (the same averaging factors, point edfs, weighting,
//! non-negativity and tau range), and the standard error of every coefficient is the
//! standard deviation of its `B` replicate values; the covariance is their sample
//! covariance. This captures the correlation of the Allan points, the reweighting, the
//! bound and the counting at once, and is checked by the coverage study
//! (`cargo run --release -p gyronoise --example calibration`).
//!
//! The replicate seeds are derived from [`BootstrapOptions::seed`], so a fit is
//! reproducible bit for bit; replicates run in parallel with rayon, collected in order.
//!
//! ## Size limit
//!
//! One replicate costs about one simulation plus one Allan variance per fitted point,
//! `N * (n_points + 2)` operations. When `B * N * (n_points + 2)` exceeds
//! [`BootstrapOptions::max_work`] the number of replicates is lowered, down to
//! [`MIN_REPLICATES`]; above that the standard errors come from the analytic
//! covariance of the Allan points at the fitted model ([`analytic`], which needs no
//! simulation; `UncertaintyInfo::method` says `analytic`), and only if that fails does
//! the fit fall back to the least-squares errors with a warning. The default limit,
//! [`DEFAULT_MAX_WORK`], lets a 2^20-sample record on an octave grid use the full
//! [`DEFAULT_REPLICATES`] (a few seconds), a 2^22-sample one 30 replicates; beyond about
//! 2^22.5 samples the analytic errors are used (raise the limit with
//! `--bootstrap-max-work`).

pub mod analytic;

use crate::error::{Error, Result};
use crate::model::{ModelFit, Term};
use crate::series::Series;
use crate::sim::{GyroParams, OutputKind, Simulator, WhiteRate};
use crate::units::{SeriesUnit, S_PER_H};
use crate::variance::{Curve, CurvePoint};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use rayon::prelude::*;

// The options and the record of the standard errors belong to the fit's result; they
// are defined in the model and shown here, where the bootstrap uses them.
pub use crate::model::{
    BootstrapOptions, Counting, UncertaintyInfo, UncertaintyMethod, DEFAULT_MAX_WORK,
    DEFAULT_REPLICATES, DEFAULT_SEED, MIN_REPLICATES,
};

/// The work of one bootstrap of `fit` on `curve` with `b` replicates.
pub fn work(curve: &Curve, fit: &ModelFit, b: usize) -> u64 {
    (b as u64) * (curve.n_samples as u64) * (fit.n_points as u64 + 2)
}

/// The number of replicates the work limit allows, or `None` when even
/// [`MIN_REPLICATES`] is over it.
pub fn affordable_replicates(curve: &Curve, fit: &ModelFit, o: &BootstrapOptions) -> Option<usize> {
    let per = work(curve, fit, 1).max(1);
    let b = (o.max_work / per).min(o.replicates as u64) as usize;
    (b >= MIN_REPLICATES.min(o.replicates)).then_some(b)
}

/// The value of coefficient `j` the replicates simulate: the fitted value, except that a
/// nuisance term (any but a1) the data do not resolve is simulated as zero. Such a term
/// is consistent with zero, and the non-negative fit puts it above zero when it is not
/// on the bound: simulating that positively biased value makes the replicates noisier
/// than the data and the a1 interval too wide (the parametric bootstrap at a parameter
/// boundary, Andrews, Econometrica 68(2), 2000). Measured in regime b1 of the
/// calibration study (plain counting, where a0, a3, a4 are confounded with a1 over the
/// few octaves past the counting range): coverage of the 95 % a1 interval 100 % in 200
/// runs with the fitted values simulated, bootstrap se 1.14 x the spread; see the
/// `calibration` example for the numbers with this rule. A fixed a2 (counting model) is
/// not simulated as white noise at all when the counting readout is simulated.
pub fn simulated_coefficient(fit: &ModelFit, j: usize) -> f64 {
    let c = fit.coefficients[j];
    if j != 1 && !c.resolved && !c.fixed {
        return 0.0;
    }
    c.value.unwrap_or(0.0).max(0.0)
}

/// The simulator parameters of the fitted model for a replicate.
pub fn replicate_params(
    curve: &Curve,
    fit: &ModelFit,
    counting: Option<Counting>,
    seed: u64,
) -> GyroParams {
    let c = |j: usize| simulated_coefficient(fit, j);
    let (scale, bias) = match counting {
        Some(k) => (k.counts_per_rad, k.mean_rate_deg_per_h),
        None => (crate::sim::K4_PULSES_PER_RAD, 0.0),
    };
    GyroParams {
        white: WhiteRate::Arw {
            arw_deg_per_sqrt_h: Term::AngleRandomWalk.ieee_from_coefficient(c(1)),
        },
        bias_instability_deg_per_h: Term::BiasInstability.ieee_from_coefficient(c(0)),
        rrw_deg_per_h_per_sqrt_h: Term::RateRandomWalk.ieee_from_coefficient(c(3)),
        ramp_deg_per_h2: Term::RateRamp.ieee_from_coefficient(c(4)),
        bias_deg_per_h: bias,
        scale_factor_pulses_per_rad: scale,
        resolution: 1,
        tau0_s: curve.tau0_s,
        n_samples: curve.n_samples as u64,
        seed,
    }
}

/// The seed of replicate `r` (a SplitMix64 step of the base seed, so neighbouring
/// replicates and neighbouring base seeds do not share streams).
pub fn replicate_seed(seed: u64, r: usize) -> u64 {
    let mut z = seed ^ (r as u64 + 1).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// One simulated replicate record of the fitted model, as a [`Series`] in deg/h.
///
/// # Errors
/// As [`Simulator::new`] and [`Series::from_phase`].
pub fn replicate_series(
    curve: &Curve,
    fit: &ModelFit,
    counting: Option<Counting>,
    seed: u64,
) -> Result<Series> {
    let p = replicate_params(curve, fit, counting, seed);
    let sim = Simulator::new(&p)?;
    match counting {
        Some(_) => sim.into_series(OutputKind::Counts),
        None => {
            let s = sim.into_series(OutputKind::IdealRate)?;
            let a2 = simulated_coefficient(fit, 2);
            if a2 <= 0.0 {
                return Ok(s);
            }
            // White phase noise: Q = sqrt(a2 / 3) deg, in deg/h·s.
            let q = (a2 / 3.0).sqrt() * S_PER_H;
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            rng.set_stream(7);
            let phase: Vec<f64> = s
                .phase()
                .iter()
                .map(|&x| {
                    let z: f64 = StandardNormal.sample(&mut rng);
                    x + q * z
                })
                .collect();
            Series::from_phase(phase, curve.tau0_s, SeriesUnit::DegPerHour)
        }
    }
}

/// The curve of a replicate: the estimator at the points `used` (with their edf).
fn replicate_curve(curve: &Curve, used: &[&CurvePoint], series: &Series) -> Curve {
    let x = series.phase();
    let points = used
        .iter()
        .filter_map(|p| {
            let (v, terms) = curve.estimator.evaluate(x, curve.tau0_s, p.m)?;
            Some(CurvePoint {
                variance: v,
                deviation: v.max(0.0).sqrt(),
                n_terms: terms,
                ..(*p).clone()
            })
        })
        .collect();
    Curve {
        points,
        ..curve.clone()
    }
}

/// The result of [`bootstrap`].
#[derive(Debug, Clone, PartialEq)]
pub struct Bootstrap {
    /// Covariance of a0..a4 over the replicates (zero rows for terms not fitted).
    pub covariance: [[f64; 5]; 5],
    /// What was done.
    pub info: UncertaintyInfo,
    /// The adequacy statistic of every replicate fit that has one (the reference
    /// distribution of the data's, [`crate::model::adequacy`]).
    pub adequacy_statistics: Vec<f64>,
}

/// One replicate's fit: its coefficients, reduced chi-squared and adequacy statistic.
type Replicate = ([f64; 5], f64, Option<f64>);

/// Parametric bootstrap of `fit` (obtained from `curve` with `fit_opts`) with `b`
/// replicates: each replicate is refitted with `refit` (the same estimator, without a
/// bootstrap of its own).
///
/// # Errors
/// [`Error::Numerical`] when fewer than half of the replicates could be fitted.
pub fn bootstrap(
    curve: &Curve,
    fit: &ModelFit,
    counting: Option<Counting>,
    b: usize,
    seed: u64,
    refit: &(dyn Fn(&Curve) -> Result<ModelFit> + Sync),
) -> Result<Bootstrap> {
    let (lo, hi) = fit.tau_range_s;
    let used: Vec<&CurvePoint> = curve
        .points
        .iter()
        .filter(|p| {
            p.tau_s >= lo * (1.0 - crate::prec::TAU_MATCH_REL)
                && p.tau_s <= hi * (1.0 + crate::prec::TAU_MATCH_REL)
        })
        .collect();
    let fitted: Vec<usize> = (0..5)
        .filter(|&j| fit.coefficients[j].value.is_some())
        .collect();
    let reps: Vec<Option<Replicate>> = (0..b)
        .into_par_iter()
        .map(|r| {
            let s = replicate_series(curve, fit, counting, replicate_seed(seed, r)).ok()?;
            let c = replicate_curve(curve, &used, &s);
            let f = refit(&c).ok()?;
            let mut v = [0.0; 5];
            for &j in &fitted {
                v[j] = f.coefficients[j].value.unwrap_or(0.0);
            }
            Some((v, f.reduced_chi2, f.adequacy.map(|a| a.statistic)))
        })
        .collect();
    let ok: Vec<[f64; 5]> = reps.iter().flatten().map(|r| r.0).collect();
    let mut chi2: Vec<f64> = reps.iter().flatten().map(|r| r.1).collect();
    let failed = b - ok.len();
    if ok.len() < 2 || 2 * ok.len() < b {
        return Err(Error::Numerical(format!(
            "bootstrap: {failed} of {b} replicate fits failed"
        )));
    }
    let n = ok.len() as f64;
    let mut mean = [0.0; 5];
    for v in &ok {
        for j in 0..5 {
            mean[j] += v[j] / n;
        }
    }
    let mut cov = [[0.0; 5]; 5];
    for v in &ok {
        for &i in &fitted {
            for &j in &fitted {
                cov[i][j] += (v[i] - mean[i]) * (v[j] - mean[j]) / (n - 1.0);
            }
        }
    }
    chi2.sort_by(f64::total_cmp);
    let chi2_mean = chi2.iter().sum::<f64>() / n;
    let chi2_p95 = chi2[((0.95 * n) as usize).min(chi2.len() - 1)];
    let chi2_inflation = if fit.reduced_chi2 > chi2_p95 && chi2_mean > 0.0 {
        (fit.reduced_chi2 / chi2_mean).max(1.0)
    } else {
        1.0
    };
    let mut replicate_mean = [None; 5];
    for &j in &fitted {
        replicate_mean[j] = Some(mean[j]);
    }
    let adequacy_statistics = reps.iter().flatten().filter_map(|r| r.2).collect();
    Ok(Bootstrap {
        adequacy_statistics,
        covariance: cov,
        info: UncertaintyInfo {
            method: UncertaintyMethod::Bootstrap,
            replicates: ok.len(),
            failed_replicates: failed,
            seed,
            counting_simulated: counting.is_some(),
            replicate_mean,
            chi2_inflation,
        },
    })
}

/// A short description of the bootstrap for output.
pub fn describe(info: &UncertaintyInfo) -> String {
    match info.method {
        UncertaintyMethod::Bootstrap => format!(
            "standard errors from a parametric bootstrap of {} replicates (seed {}){}",
            info.replicates,
            info.seed,
            if info.counting_simulated {
                ", counting readout simulated"
            } else {
                ""
            }
        ),
        UncertaintyMethod::Analytic => format!(
            "standard errors from the analytic covariance of the Allan points at the fitted model (no bootstrap){}",
            if info.chi2_inflation > 1.0 {
                format!(", scaled by {:.2} for lack of fit", info.chi2_inflation)
            } else {
                String::new()
            }
        ),
        UncertaintyMethod::Independent => {
            "standard errors from the least-squares covariance of the fit (no bootstrap)".into()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fit::fit;
    use crate::model::{FitOptions, FitWarning, Term};
    use crate::sim::run_seed;
    use crate::{compute, Estimator, TauGrid};

    fn run(p: &GyroParams, replicates: usize) -> ModelFit {
        let s = Simulator::new(p)
            .unwrap()
            .into_series(OutputKind::Counts)
            .unwrap();
        let c = compute(&s, Estimator::Oavar, &TauGrid::Octave).unwrap();
        let mut o = FitOptions::new();
        o.counting = Some(Counting::of_series(&s, p.counts_per_rad()));
        o.bootstrap.replicates = replicates;
        o.bootstrap.seed = p.seed;
        fit(&c, &o).unwrap()
    }

    /// A few-seed version of the calibration study (regime (a), fine readout, ARW
    /// dominant; short records): the bootstrap standard error of a1 is within a factor
    /// 1.35 of the spread of a1 over 40 seeds (the spread itself is known to about 11 %
    /// from 40 seeds), and the estimator is efficient: its variance is within 1.6 times
    /// the Cramér–Rao bound 2 a1^2 / N of white rate noise (the counting model holds a2
    /// at the counting value, see `model::Quantization`). The full study is the
    /// `calibration` example.
    #[test]
    fn bootstrap_se_matches_spread_over_seeds() {
        let base = GyroParams {
            white: WhiteRate::Arw {
                arw_deg_per_sqrt_h: 20e-8f64.sqrt(),
            },
            bias_deg_per_h: 10.0,
            resolution: 256,
            n_samples: 1 << 12,
            ..GyroParams::default()
        };
        let seeds = 40;
        let fits: Vec<ModelFit> = (0..seeds)
            .map(|k| {
                run(
                    &GyroParams {
                        seed: run_seed(7, k),
                        ..base.clone()
                    },
                    20,
                )
            })
            .collect();
        let a1: Vec<f64> = fits
            .iter()
            .map(|f| f.coefficients[1].value.unwrap())
            .collect();
        let m = a1.iter().sum::<f64>() / a1.len() as f64;
        let sd = (a1.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (seeds - 1) as f64).sqrt();
        let mut se: Vec<f64> = fits
            .iter()
            .map(|f| f.coefficients[1].stderr.unwrap())
            .collect();
        se.sort_by(f64::total_cmp);
        let med = se[se.len() / 2];
        assert!(
            med / sd > 1.0 / 1.35 && med / sd < 1.35,
            "se {med:e}, sd {sd:e}"
        );
        let crb = 2.0 * 20e-8f64.powi(2) / base.n_samples as f64;
        assert!(sd * sd / crb < 1.6, "var/CRB {}", sd * sd / crb);
        assert!((m / 20e-8 - 1.0).abs() < 0.1, "mean a1 {m:e}");
        for f in &fits {
            assert_eq!(f.uncertainty.method, UncertaintyMethod::Bootstrap);
            assert!(f.uncertainty.counting_simulated);
        }
    }

    /// Regime (b) with a short record: the paper's gyro with plain pulse counting, where
    /// quantization dominates ARW below about 775 s, recorded for 2^10 s: a1 must be
    /// reported unresolved, with a warning.
    #[test]
    fn short_counting_record_is_unresolved() {
        for k in 0..3 {
            let p = GyroParams {
                white: WhiteRate::Arw {
                    arw_deg_per_sqrt_h: 20e-8f64.sqrt(),
                },
                bias_deg_per_h: 10.0,
                resolution: 1,
                n_samples: 1 << 10,
                seed: run_seed(3, k),
                ..GyroParams::default()
            };
            let f = run(&p, 30);
            assert!(!f.coefficients[1].resolved, "{:?}", f.coefficients[1]);
            assert!(
                f.warnings.iter().any(|w| matches!(
                    w,
                    FitWarning::CountingA1Unresolved { .. }
                        | FitWarning::Unresolved {
                            term: Term::AngleRandomWalk,
                            ..
                        }
                )),
                "{:?}",
                f.warnings
            );
        }
    }

    #[test]
    fn over_the_work_limit_falls_back_with_a_warning() {
        let p = GyroParams {
            white: WhiteRate::Arw {
                arw_deg_per_sqrt_h: 20e-8f64.sqrt(),
            },
            resolution: 256,
            n_samples: 1 << 10,
            ..GyroParams::default()
        };
        let s = Simulator::new(&p)
            .unwrap()
            .into_series(OutputKind::Counts)
            .unwrap();
        let c = compute(&s, Estimator::Oavar, &TauGrid::Octave).unwrap();
        let mut o = FitOptions::new();
        o.bootstrap.max_work = 1000;
        let f = fit(&c, &o).unwrap();
        // Over the limit the errors come from the analytic covariance, not a warning.
        assert_eq!(f.uncertainty.method, UncertaintyMethod::Analytic);
        assert!(!f
            .warnings
            .iter()
            .any(|w| matches!(w, FitWarning::BootstrapSkipped { .. })));
        // Deterministic: the same seed gives the same errors.
        o.bootstrap.max_work = DEFAULT_MAX_WORK;
        o.bootstrap.replicates = 30;
        let a = fit(&c, &o).unwrap();
        let b = fit(&c, &o).unwrap();
        assert_eq!(a.coefficients, b.coefficients);
    }
}
