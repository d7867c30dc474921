//! The fit of the noise model with calibrated standard errors: the least-squares fit of
//! [`crate::model`], then the parametric bootstrap of [`crate::uncertainty`] (which sits
//! above the model: the model knows nothing of the bootstrap).

use crate::error::{Error, Param, Result};
use crate::model::{
    apply_verdict, fit_least_squares, fit_unjudged, force_unresolved_a1, judge, noise_terms,
    FitOptions, FitWarning, ModelFit, OutlierEffect, Term, UncertaintyMethod, Unresolved, Verdict,
    MIN_REPLICATES, RESOLVED_Z,
};
use crate::outliers::{OutlierPolicy, OutlierReport};
use crate::tau::TauGrid;
use crate::uncertainty::analytic::apply_analytic;
use crate::uncertainty::{affordable_replicates, bootstrap, simulated_coefficient};
use crate::variance::{Curve, Estimator};

/// The most curve points a fit takes. The automatic range search refits every candidate
/// range and the analytic covariance of the Allan points is a square matrix, so the work
/// grows faster than the square of the points: 2 000 points (`--taus all` on 4 000
/// samples) took 4.7 s, 4 000 took 20 s, 10 000 did not finish in 2 minutes (and 50 000, on
/// 1e5 samples, held 2.4 GB after 10 minutes). The octave grid of any record has at most
/// 64 points, `per-decade:N` about 10 N per decade.
pub const MAX_FIT_POINTS: usize = 2000;

/// Refuses a grid that would give a fit more than [`MAX_FIT_POINTS`] points on a record of
/// `n_samples` samples of `tau0_s` (before the curve is computed: `--taus all` on a long
/// record would first hold tens of times the record in points).
///
/// # Errors
/// [`Error::InvalidParameter`] (of the tau grid), and those of [`TauGrid::resolve`].
pub fn check_grid(
    grid: &TauGrid,
    estimator: Estimator,
    n_samples: usize,
    tau0_s: f64,
) -> Result<()> {
    let n = match grid {
        TauGrid::All => estimator.max_m(n_samples),
        TauGrid::List(taus) => taus.len(),
        g => g
            .resolve(n_samples, tau0_s, estimator.max_m(n_samples))?
            .len(),
    };
    let spelled = match grid {
        TauGrid::Octave => "octave".to_string(),
        TauGrid::Decade => "decade".to_string(),
        TauGrid::PerDecade(k) => format!("per-decade:{k}"),
        TauGrid::All => "all".to_string(),
        TauGrid::List(taus) => format!("a list of {} taus", taus.len()),
    };
    check_points(n, spelled)
}

fn check_points(n_points: usize, grid: impl std::fmt::Display) -> Result<()> {
    if n_points > MAX_FIT_POINTS {
        return Err(Error::invalid(
            Param::Taus,
            grid,
            &format!(
                "a fit takes at most {MAX_FIT_POINTS} taus (its work grows faster than their \
                 square) and this grid gives {n_points}; use octave, decade or per-decade:N"
            ),
        ));
    }
    Ok(())
}

/// Fits eq. 1 to `curve`, with the standard errors `opts.uncertainty` asks for (by
/// default the parametric bootstrap where its work limit allows it, else the analytic
/// covariance of [`crate::uncertainty::analytic`]).
///
/// # Errors
/// [`crate::Error::InvalidParameter`] for an empty term set or a bad tau range,
/// [`crate::Error::TooFewSamples`] when the range holds fewer points than terms,
/// [`crate::Error::Numerical`] for a singular problem; [`crate::Error::InvalidParameter`]
/// for more than [`MAX_FIT_POINTS`] points.
///
/// # Examples
/// ```
/// use gyronoise::fit::fit;
/// use gyronoise::model::{FitOptions, TermSet};
/// use gyronoise::{Curve, CurvePoint, Estimator, SeriesUnit};
/// // An exact ARW-only curve: sigma^2 = a1 / tau_h with a1 = 2e-7 deg^2/h.
/// let points = (0..10).map(|k| {
///     let tau_s = 2f64.powi(k);
///     let v = 2e-7 / (tau_s / 3600.0);
///     CurvePoint { m: 1 << k, tau_s, variance: v, deviation: v.sqrt(), n_terms: 100_000,
///                  edf: None, alpha: None, ci_low: None, ci_high: None }
/// }).collect();
/// let curve = Curve { estimator: Estimator::Oavar, tau0_s: 1.0, n_samples: 1 << 20,
///                     unit: SeriesUnit::DegPerHour, points };
/// let mut o = FitOptions::new();
/// o.terms = "a1".parse().unwrap();
/// // An exact curve has no scatter to bootstrap: take the least-squares errors.
/// o.uncertainty = gyronoise::model::UncertaintyMethod::Independent;
/// let f = fit(&curve, &o).unwrap();
/// assert!((f.coefficients[1].value.unwrap() - 2e-7).abs() < 1e-15);
/// ```
pub fn fit(curve: &Curve, opts: &FitOptions) -> Result<ModelFit> {
    check_points(curve.points.len(), format!("{} points", curve.points.len()))?;
    let readings_curve = curve;
    // Lines above the fitted band are taken out of the points (model/lines.rs).
    let lines = crate::model::lines::corrected(curve, opts);
    let curve = lines.as_ref().map_or(curve, |c| &c.curve);
    let full = fit_calibrated(curve, opts)?;
    // A rejection that sits in a tau region withholds only the terms it determines.
    let mut f = crate::model::regions::leave_out_rejected(curve, opts, &full, &fit_calibrated)
        .unwrap_or(full);
    if let Some(c) = &lines {
        let correction = c.summary(f.tau_range_s);
        f.warnings
            .insert(0, crate::model::FitWarning::LinesTakenOut { correction });
    }
    // The datasheet readings are model-free and choose their own taus from the whole
    // curve.
    attach_readings(readings_curve, &mut f);
    attach_record_lengths(curve, &mut f);
    Ok(f)
}

/// For each term whose interval includes zero (verdict `zero`: present in the fit but
/// not resolved by this record), the record length at which a fit of the fitted model
/// would resolve it, when that is longer than this record (issue 22, item 5).
fn attach_record_lengths(curve: &Curve, f: &mut ModelFit) {
    f.resolving_record_s = [None; 5];
    // Not for a counts readout: its fits are the sweep's runs, read for a1, and the
    // planner's covariance of every zero-verdict nuisance term doubled the time of a
    // sweep (examples/sweep: 0.98 s -> 2.0 s).
    if curve.estimator != crate::Estimator::Oavar || f.counting.is_some() {
        return;
    }
    let model = f.planning_model();
    let (n, length_s) = (curve.n_samples, curve.n_samples as f64 * curve.tau0_s);
    for term in Term::ALL {
        if f.verdict(term) != crate::model::verdict::TermVerdict::Zero {
            continue;
        }
        if let Ok(Some(l)) = crate::plan::resolving_record_s(&model, curve.tau0_s, n, term) {
            if l > length_s {
                f.resolving_record_s[term.index()] = Some(l);
            }
        }
    }
}

/// The fit with its calibrated errors and verdicts, over the points of `curve`.
fn fit_calibrated(curve: &Curve, opts: &FitOptions) -> Result<ModelFit> {
    let mut f = fit_unjudged(curve, opts)?;
    // The bootstrap's replicates would each need the profile over T_c / f_0 of
    // crate::model::extra (tens of refits per replicate): fits with a Markov or
    // sinusoidal term take the analytic errors, whose covariance of the Allan points
    // includes both terms exactly.
    let extra = f.markov.is_some() || f.sinusoid.is_some();
    match opts.uncertainty {
        UncertaintyMethod::Bootstrap if extra => analytic_or_warn(curve, opts, &mut f),
        UncertaintyMethod::Bootstrap => apply_bootstrap(curve, opts, &mut f),
        UncertaintyMethod::Analytic => analytic_or_warn(curve, opts, &mut f),
        UncertaintyMethod::Independent => {}
    }
    apply_verdict(&mut f);
    Ok(f)
}

/// The datasheet readings of the whole curve beside the fit, with a warning for each
/// term where both are resolved and their 95 % intervals do not overlap.
pub fn attach_readings(curve: &Curve, f: &mut ModelFit) {
    let r = crate::model::readings::read(curve);
    f.warnings
        .retain(|w| !matches!(w, FitWarning::ReadingDisagrees { .. }));
    for term in [
        Term::AngleRandomWalk,
        Term::BiasInstability,
        Term::RateRandomWalk,
    ] {
        let Some(reading) = r.get(term) else { continue };
        let t = f.terms.get(term);
        let (Some(v), Some(fitted), Some(se)) = (reading.value, t.value, t.stderr) else {
            continue;
        };
        if !reading.resolved || !f.term_resolved(term) {
            continue;
        }
        let (lo, hi) = (fitted - RESOLVED_Z * se, fitted + RESOLVED_Z * se);
        if hi < reading.low || lo > reading.high {
            f.warnings.push(FitWarning::ReadingDisagrees {
                term,
                reading: v,
                reading_low: reading.low,
                reading_high: reading.high,
                fitted,
                fitted_stderr: se,
            });
        }
    }
    f.readings = Some(r);
}

/// The analytic errors, or the least-squares ones with a warning saying why not.
fn analytic_or_warn(curve: &Curve, opts: &FitOptions, f: &mut ModelFit) {
    if let Err(e) = apply_analytic(curve, opts, f) {
        f.warnings.push(FitWarning::BootstrapFailed {
            error: format!("analytic covariance: {e}"),
            weighting: f.weighting,
        });
        return;
    }
    if let Some(m) = f.counting.filter(|m| !m.resolvable) {
        force_unresolved_a1(f, &m);
    }
}

/// Replaces the least-squares errors of `f` by the bootstrap's (see
/// [`crate::uncertainty`]), or says why not.
fn apply_bootstrap(curve: &Curve, opts: &FitOptions, f: &mut ModelFit) {
    let Some(b) = affordable_replicates(curve, f, &opts.bootstrap) else {
        // Too long to simulate: the analytic covariance needs no record.
        if apply_analytic(curve, opts, f).is_ok() {
            if let Some(m) = f.counting.filter(|m| !m.resolvable) {
                force_unresolved_a1(f, &m);
            }
            return;
        }
        f.warnings.push(FitWarning::BootstrapSkipped {
            n_samples: curve.n_samples,
            n_points: f.n_points,
            min_replicates: MIN_REPLICATES,
            max_work: opts.bootstrap.max_work,
            weighting: f.weighting,
        });
        return;
    };
    // The replicates are refitted on the range and with the terms chosen for the data
    // (their curves hold only its points), without choosing again.
    let inner = FitOptions {
        uncertainty: UncertaintyMethod::Independent,
        range: crate::model::RangeChoice::Full,
        terms: crate::model::TermSet {
            auto: false,
            ..opts.terms
        },
        ..opts.clone()
    };
    let refit = |c: &Curve| fit_least_squares(c, &inner);
    let bs = match bootstrap(curve, f, opts.counting, b, opts.bootstrap.seed, &refit) {
        Ok(bs) => bs,
        Err(e) => {
            f.warnings.push(FitWarning::BootstrapFailed {
                error: e.to_string(),
                weighting: f.weighting,
            });
            return;
        }
    };
    let k = bs.info.chi2_inflation;
    // The p-value of the adequacy test from the replicates' statistics.
    f.adequacy = f
        .adequacy
        .map(|a| a.with_bootstrap(&bs.adequacy_statistics));
    let rejected = f.adequacy.is_some_and(|a| a.verdict == Verdict::Rejected);
    let mut covariance = bs.covariance;
    for row in covariance.iter_mut() {
        for v in row.iter_mut() {
            *v *= k;
        }
    }
    // Bootstrap bias correction (Efron & Tibshirani 1993, §10.6): with a counting
    // readout the counting error is not the white `a2 / tau^2` of eq. 1, and the fit
    // moves part of it into a1; replicates of the fitted model carry the same bias, so
    // `2 v - mean(v*)` removes it to first order. Applied only where that mechanism
    // exists (the replicates simulated the counting readout; the calibration study's
    // regimes b1-b16 are measured with it) and the model describes the data (the
    // adequacy test does not reject it and the bootstrap's lack-of-fit factor is 1):
    // under a model the data reject, the replicates' bias is that of the wrong model, and
    // on real sensor records (issue 11) the correction doubled a0 and a3. Applied when
    // the bias exceeds a quarter of the standard error (below that it is lost in the
    // noise), kept non-negative; the corrected value carries the Monte Carlo error of
    // `mean(v*)`, `se^2 / B`, in its standard error.
    let may_correct = !rejected && bs.info.counting_simulated && k <= 1.0;
    // A nuisance term the first fit did not resolve is simulated as zero
    // (`simulated_coefficient`): the replicates' spread of it is its spread when it is
    // absent, which is smaller than at its fitted value (its own noise is missing from
    // the replicates) and no error of it. Measured: white noise plus a rate random walk
    // at 100 Hz, 0.3 h (examples/imu_csv.py): the replicates' a3 spread was 0.7 % of a3
    // where the least-squares error was over 50 %, which marked a K 13 % off "resolved".
    let simulated_as_zero = |j: usize| {
        f.coefficients[j].value.unwrap_or(0.0) > 0.0 && simulated_coefficient(f, j) == 0.0
    };
    let mut corrected = Vec::new();
    let mut corrected_index = [false; 5];
    let values: Vec<(usize, Option<f64>)> = (0..5)
        .filter(|&j| f.coefficients[j].value.is_some() && !f.coefficients[j].fixed)
        .map(|j| {
            let c = f.coefficients[j];
            let v = c.value.unwrap_or(0.0);
            let bias = bs.info.replicate_mean[j].unwrap_or(v) - v;
            let se = covariance[j][j].max(0.0).sqrt();
            let v = if may_correct
                && !simulated_as_zero(j)
                && !c.at_bound
                && bias.abs() > 0.25 * se
                && v - bias >= 0.0
            {
                corrected.push((Term::from_index(j), -bias));
                corrected_index[j] = true;
                v - bias
            } else {
                v
            };
            (j, (!c.at_bound).then_some(v))
        })
        .collect();
    let replicates = bs.info.replicates.max(1) as f64;
    for j in 0..5 {
        if corrected_index[j] {
            covariance[j][j] *= 1.0 + 1.0 / replicates;
        }
    }
    // A coefficient held at the bound, or not resolved by the first fit, was simulated
    // as zero, so its replicates say little about how large it could be: keep the
    // larger of the bootstrap error and its least-squares error (for one at the bound,
    // the marginal one in the fit with every requested term).
    let stderr: Vec<Option<f64>> = values
        .iter()
        .map(|&(j, v)| {
            let boot = covariance[j][j].max(0.0).sqrt();
            let first = f.coefficients[j].stderr.unwrap_or(0.0);
            Some(match v {
                Some(_) if simulated_as_zero(j) => boot.max(first),
                Some(_) => boot,
                None => boot.max(first),
            })
        })
        .collect();
    for (&(j, _), se) in values.iter().zip(&stderr) {
        if let Some(se) = se {
            covariance[j][j] = se * se;
        }
    }
    let (mut coefficients, mut warnings) = judge(&values, &stderr);
    for j in 0..5 {
        if f.coefficients[j].fixed {
            coefficients[j] = f.coefficients[j];
        }
    }
    // The fit's other messages (range, weighting, counting model) stay; the
    // coefficients' own are judged afresh above, and the poor-fit note gives way to the
    // bootstrap's comparison of the scatter below.
    let kept: Vec<FitWarning> = f
        .warnings
        .iter()
        .filter(|w| !w.is_about_a_coefficient() && !matches!(w, FitWarning::PoorFit { .. }))
        .cloned()
        .collect();
    warnings.splice(0..0, kept);
    if k > 1.0 {
        warnings.push(FitWarning::BootstrapInflated {
            reduced_chi2: f.reduced_chi2,
            factor: k,
        });
    }
    if !corrected.is_empty() {
        warnings.push(FitWarning::BiasCorrected { changes: corrected });
    }
    if bs.info.failed_replicates > 0 {
        warnings.push(FitWarning::ReplicatesFailed {
            failed: bs.info.failed_replicates,
            total: bs.info.failed_replicates + bs.info.replicates,
        });
    }
    if b < opts.bootstrap.replicates {
        warnings.push(FitWarning::ReplicatesReduced {
            replicates: b,
            asked: opts.bootstrap.replicates,
        });
    }
    f.coefficients = coefficients;
    f.terms = noise_terms(&f.coefficients);
    f.covariance = covariance;
    f.uncertainty = bs.info;
    f.warnings = warnings;
    if let Some(m) = f.counting.filter(|m| !m.resolvable) {
        force_unresolved_a1(f, &m);
    }
}

/// The largest share of a record's samples that [`apply_outliers`] replaces to report
/// the cleaned fit. Replacing an isolated sample by the line between its neighbours
/// takes out its own white noise and doubles its neighbours' weight: a window sum of `m`
/// white samples gains about `1.5 sigma^2` per replaced sample, so a share `p` replaced
/// raises the white level by about `1.5 p` of itself: 0.15 % at this limit, under half
/// the standard error of N from a 1e6-sample record (about 0.35 % of a1, regime d of the
/// calibration study). A record with more flagged samples than this holds a noise of
/// its own (bursts, popcorn noise), not outliers to replace.
pub const MAX_CLEANED_SHARE: f64 = 1e-3;

/// Applies `policy` to a fit of a record screened into `report`: with outliers, adds
/// [`FitWarning::Outliers`]. Under [`OutlierPolicy::Flag`] (the default) the outliers are
/// judged by their effect (issue 22, item 2): `cleaned` is the fit of the same record with
/// them replaced ([`crate::outliers::remove`]), and each fitted IEEE term that they move
/// beyond its error ([`OutlierEffect`]: `|recorded - cleaned| > sqrt(se_recorded^2 +
/// se_cleaned^2)`) is a number the outliers made, so it is never reported resolved:
///
/// - when the flagged samples are at most [`MAX_CLEANED_SHARE`] of the record, the fit
///   reported is the cleaned one (its terms are estimated together, so all of them),
///   each term with its own verdict, and the warning lists every term's value as
///   recorded and cleaned. Even a shift within the error is a bias the outliers add:
///   three 30-sigma spikes in 1e6 samples move N by about half its error, and keeping
///   the recorded value covered the truth in 92.5 % of runs where the cleaned one covers
///   it as often as on a record without spikes (docs/calibration.md, regimes i and j);
/// - with more flagged samples the moved terms keep the recorded value and are marked
///   not resolved ([`Unresolved::Outliers`], verdict `outliers`); the others keep their
///   verdict.
///
/// Without `cleaned` (its fit failed) every coefficient is marked not resolved, since
/// the outliers could not be judged. `keep` and `remove` only add the warning.
pub fn apply_outliers(
    fit: &mut ModelFit,
    report: &OutlierReport,
    policy: OutlierPolicy,
    cleaned: Option<&ModelFit>,
) {
    if !report.any() {
        return;
    }
    let mut reported_cleaned = false;
    if policy == OutlierPolicy::Flag {
        let effect: Vec<OutlierEffect> = match cleaned {
            Some(c) => Term::ALL
                .iter()
                .filter_map(|&t| OutlierEffect::of(t, fit, c))
                .collect(),
            None => Vec::new(),
        };
        let share = report.n_samples_flagged as f64 / report.n_samples.max(1) as f64;
        if let Some(c) = cleaned.filter(|_| share <= MAX_CLEANED_SHARE) {
            *fit = c.clone();
            reported_cleaned = true;
        }
        fit.outlier_effect = effect;
        let moved = |t: Term| match cleaned {
            Some(_) => {
                !reported_cleaned && fit.outlier_effect.iter().any(|e| e.term == t && e.moved)
            }
            None => true,
        };
        let marked: Vec<Term> = Term::ALL
            .into_iter()
            .filter(|&t| {
                let c = fit.coefficients[t.index()];
                c.value.is_some() && !c.fixed && moved(t)
            })
            .collect();
        for &t in &marked {
            fit.coefficients[t.index()].resolved = false;
            fit.warnings.push(FitWarning::Unresolved {
                term: t,
                why: Unresolved::Outliers,
            });
        }
        if !marked.is_empty() {
            if let Some(k) = fit.markov.as_mut() {
                k.resolved = false;
            }
            if let Some(s) = fit.sinusoid.as_mut() {
                s.resolved = false;
            }
        }
    }
    fit.warnings.push(FitWarning::Outliers {
        report: report.clone(),
        policy,
        effect: fit.outlier_effect.clone(),
        cleaned: reported_cleaned,
    });
    crate::model::settle_verdicts(fit);
}

#[cfg(test)]
mod outlier_tests {
    use super::*;
    use crate::outliers::{detect, detect_rates};
    use crate::series::Series;
    use crate::units::SeriesUnit;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;
    use rand_distr::StandardNormal;

    fn white(n: usize, seed: u64) -> Vec<f64> {
        let mut r = ChaCha8Rng::seed_from_u64(seed);
        (0..n).map(|_| r.sample::<f64, _>(StandardNormal)).collect()
    }

    #[test]
    fn flag_marks_nothing_resolved_keep_and_clean_leave_the_fit() {
        let y = white(1 << 14, 5);
        let s = Series::from_rate(&y, 1.0, SeriesUnit::DegPerHour).unwrap();
        let c = crate::compute(&s, crate::Estimator::Oavar, &crate::TauGrid::Octave).unwrap();
        let mut o = crate::model::FitOptions::new();
        o.uncertainty = crate::model::UncertaintyMethod::Independent;
        let f = fit(&c, &o).unwrap();
        assert!(f.coefficients[1].resolved);
        let none = detect(&s);
        let mut g = f.clone();
        apply_outliers(&mut g, &none, OutlierPolicy::Flag, None);
        assert_eq!(g, f);
        let mut z = y.clone();
        z[77] += 100.0;
        let r = detect_rates(&z, 1.0);
        assert!(r.any());
        let mut g = f.clone();
        apply_outliers(&mut g, &r, OutlierPolicy::Flag, None);
        assert!(g.coefficients.iter().all(|c| !c.resolved));
        assert!(g.warnings.iter().any(|w| matches!(
            w,
            FitWarning::Unresolved {
                term: Term::AngleRandomWalk,
                why: Unresolved::Outliers
            }
        )));
        assert!(matches!(
            g.warnings.last(),
            Some(FitWarning::Outliers {
                policy: OutlierPolicy::Flag,
                ..
            })
        ));
        let mut k = f.clone();
        apply_outliers(&mut k, &r, OutlierPolicy::Keep, None);
        assert_eq!(k.coefficients, f.coefficients);
        assert_eq!(k.warnings.len(), f.warnings.len() + 1);
    }
}

#[cfg(test)]
mod limit_tests {
    use super::*;
    use crate::units::SeriesUnit;
    use crate::variance::CurvePoint;

    fn arw_curve(n_points: usize) -> Curve {
        let points = (1..=n_points)
            .map(|m| {
                let tau_s = m as f64;
                let v = 2e-7 / (tau_s / 3600.0);
                CurvePoint {
                    m,
                    tau_s,
                    variance: v,
                    deviation: v.sqrt(),
                    n_terms: 100_000,
                    edf: None,
                    alpha: None,
                    ci_low: None,
                    ci_high: None,
                }
            })
            .collect();
        Curve {
            estimator: Estimator::Oavar,
            tau0_s: 1.0,
            n_samples: 2 * n_points + 1,
            unit: SeriesUnit::DegPerHour,
            points,
        }
    }

    #[test]
    fn more_points_than_a_fit_takes_are_refused() {
        let mut o = FitOptions::new();
        o.uncertainty = UncertaintyMethod::Independent;
        let e = fit(&arw_curve(MAX_FIT_POINTS + 1), &o).unwrap_err();
        assert!(
            matches!(
                e,
                Error::InvalidParameter {
                    param: Param::Taus,
                    ..
                }
            ),
            "{e}"
        );
        assert!(fit(&arw_curve(40), &o).is_ok());
        // The grid is judged before any curve exists.
        let n = 2 * MAX_FIT_POINTS;
        assert!(check_grid(&TauGrid::All, Estimator::Oavar, n, 1.0).is_ok());
        assert!(check_grid(&TauGrid::All, Estimator::Oavar, n + 2, 1.0).is_err());
        assert!(check_grid(&TauGrid::Octave, Estimator::Oavar, 1 << 40, 1.0).is_ok());
        assert!(check_grid(&TauGrid::PerDecade(1000), Estimator::Oavar, 1 << 20, 1.0).is_err());
    }
}
