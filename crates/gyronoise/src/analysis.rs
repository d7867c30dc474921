//! The whole analysis of a record in one call: [`AnalysisRequest`] says what to compute,
//! [`run`] computes it and returns one [`Analysis`]. Every front end builds a request and
//! calls [`run`] (the CLI's `allan`, `fit`, `plot allan`, `imu`, `sweep`, `report` and
//! `store add`, manifest runs, the Python package), so that one record gives one answer
//! whichever front end asked; a front end prints the result and computes nothing.
//!
//! The chain, in this order (docs/architecture.md draws it):
//!
//! 1. with a fit, the tau grid is checked against [`crate::fit::MAX_FIT_POINTS`] before
//!    any curve is computed ([`crate::fit::check_grid`]);
//! 2. the record is screened for outliers under the request's policy
//!    ([`crate::outliers::screen`]: `remove` goes on with the cleaned record);
//! 3. the stability curve is computed ([`crate::compute`]);
//! 4. each point's edf and interval at the request's confidence
//!    ([`crate::confidence::annotate`]), unless the record has gaps (the gap-tolerant
//!    OAVAR has no edf model for them: [`AnalysisWarning::Gaps`] says so);
//! 5. the bias correction of the total/Theo1 estimators when asked;
//! 6. with a fit: the counting readout of a counts input ([`crate::uncertainty::Counting`]),
//!    the noise-model fit ([`crate::fit::fit`]) and the outlier verdict
//!    ([`crate::fit::apply_outliers`]: under `flag`, when outliers were found, the
//!    record with them replaced is curved and fitted too, and a term they move beyond
//!    its error is not resolved).
//!
//! A manifest ([`analyze_manifest`], [`crate::manifest::analyze`]) runs every run through
//! the same [`run`] with [`AnalysisRequest::manifest`], then fits each campaign's
//! `a1 = b0 + b1/P` (eq. 10, docs/conventions.md §6).

use crate::error::{Error, Result};
use crate::manifest::{analyze, sweep_runs, AnalysisOptions, Manifest, RunAnalysis};
use crate::model::{FitOptions, ModelFit};
use crate::outliers::{OutlierPolicy, OutlierReport};
use crate::read::{InputKind, ReadOptions};
use crate::sweep::{fit_sweep, CampaignFit, SweepOptions};
use crate::{Curve, Estimator, Series, TauGrid};
use serde::Serialize;
use std::path::Path;

/// What to compute from one record: the options of every front end, in one place. One
/// request serves many records (the axes of a table, the runs of a manifest).
#[derive(Debug, Clone, PartialEq)]
pub struct AnalysisRequest {
    /// The variance estimator.
    pub estimator: Estimator,
    /// The tau grid.
    pub grid: TauGrid,
    /// The confidence level of the points' intervals.
    pub confidence: f64,
    /// Whether to apply the bias correction (the total and Theo1 estimators).
    pub bias_correction: bool,
    /// What to do with outliers.
    pub outliers: OutlierPolicy,
    /// The noise-model fit, when one is asked for. Its `counting` is filled from the
    /// record's input kind when it is `None`.
    pub fit: Option<FitOptions>,
}

impl AnalysisRequest {
    /// A curve only (`allan`): `estimator` on `grid`, intervals at the default
    /// confidence, no bias correction, outliers flagged.
    pub fn curve(estimator: Estimator, grid: TauGrid) -> Self {
        AnalysisRequest {
            estimator,
            grid,
            confidence: crate::confidence::DEFAULT_CONFIDENCE,
            bias_correction: false,
            outliers: OutlierPolicy::Flag,
            fit: None,
        }
    }

    /// A curve and its noise-model fit (`fit`): intervals at the default confidence
    /// (the fit's weights use the points' edf), outliers under `outliers`.
    pub fn fitted(
        estimator: Estimator,
        grid: TauGrid,
        fit: FitOptions,
        outliers: OutlierPolicy,
    ) -> Self {
        AnalysisRequest {
            outliers,
            fit: Some(fit),
            ..AnalysisRequest::curve(estimator, grid)
        }
    }

    /// The request of a manifest's runs: `opts` fitted, outliers flagged (a manifest has
    /// no outlier key: a run's outliers are judged by their effect).
    pub fn manifest(opts: &AnalysisOptions) -> Self {
        AnalysisRequest::fitted(
            opts.estimator,
            opts.grid.clone(),
            opts.fit.clone(),
            OutlierPolicy::Flag,
        )
    }
}

impl Default for AnalysisOptions {
    /// The commands' defaults: overlapping Allan variance on the octave grid, the default
    /// model fit.
    fn default() -> Self {
        AnalysisOptions {
            estimator: Estimator::Oavar,
            grid: TauGrid::Octave,
            fit: FitOptions::new(),
        }
    }
}

/// A warning of the analysis, typed: each front end says it in its own words.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum AnalysisWarning {
    /// Missing samples (NaN) were skipped by the gap-tolerant OAVAR: a term is used only
    /// when its window has no gap, and the points have no confidence intervals.
    Gaps {
        /// The missing samples.
        n_missing: usize,
    },
    /// The record holds outliers ([`Analysis::outliers`] lists them); the curve is of the
    /// cleaned record under [`OutlierPolicy::Remove`], else of the record as it is.
    Outliers {
        /// The policy the analysis applied.
        policy: OutlierPolicy,
        /// The outlier runs found.
        n_runs: usize,
        /// The outlier samples (the runs' lengths summed).
        n_samples_flagged: usize,
    },
}

/// One record analysed: what [`run`] returns, and what every front end prints.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Analysis {
    /// Rate samples of the record as read (missing ones included).
    pub n_samples: usize,
    /// The stability curve, with intervals unless the record has gaps.
    pub curve: Curve,
    /// What the outlier screen found (the policy is [`AnalysisRequest::outliers`]).
    pub outliers: OutlierReport,
    /// The policy the screen applied.
    pub outlier_policy: OutlierPolicy,
    /// The noise-model fit, when the request asked for one; its own warnings (including
    /// the outlier verdict) are in [`ModelFit::warnings`].
    pub fit: Option<ModelFit>,
    /// The analysis's own warnings, in the order they arose.
    pub warnings: Vec<AnalysisWarning>,
}

/// The stage a [`run`] failed in: a manifest names a failed fit as such.
#[derive(Debug)]
pub(crate) enum Failure {
    /// Before the fit (the grid check, the screen, the curve, the intervals).
    Curve(Error),
    /// The noise-model fit.
    Fit(Error),
}

impl From<Failure> for Error {
    fn from(f: Failure) -> Error {
        match f {
            Failure::Curve(e) | Failure::Fit(e) => e,
        }
    }
}

/// Analyses `series`, read as `input`, as `req` asks (the chain of the module's doc).
///
/// # Errors
/// [`Error::InvalidParameter`] for a grid too long for a fit; those of
/// [`crate::outliers::screen`], [`crate::compute`], [`crate::confidence::annotate`] and
/// [`crate::fit::fit`].
///
/// # Examples
/// ```
/// use gyronoise::analysis::{run, AnalysisRequest};
/// use gyronoise::{Estimator, InputKind, RateUnit, Series, SeriesUnit, TauGrid};
/// // A deterministic white-ish record: a linear congruential sequence, deg/h.
/// let mut x = 1u64;
/// let y: Vec<f64> = (0..4096).map(|_| {
///     x = x.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
///     (x >> 11) as f64 / (1u64 << 53) as f64 - 0.5
/// }).collect();
/// let s = Series::from_rate(&y, 1.0, SeriesUnit::DegPerHour).unwrap();
/// let req = AnalysisRequest::curve(Estimator::Oavar, TauGrid::Octave);
/// let a = run(s, InputKind::Rate(RateUnit::DegPerHour), &req).unwrap();
/// assert!(a.fit.is_none() && !a.curve.points.is_empty());
/// assert!(a.curve.points[0].ci_low.is_some());
/// ```
pub fn run(series: Series, input: InputKind, req: &AnalysisRequest) -> Result<Analysis> {
    run_staged(series, input, req).map_err(Error::from)
}

/// [`run`], saying which stage failed.
pub(crate) fn run_staged(
    series: Series,
    input: InputKind,
    req: &AnalysisRequest,
) -> std::result::Result<Analysis, Failure> {
    let n_samples = series.n_samples();
    if req.fit.is_some() {
        crate::fit::check_grid(&req.grid, req.estimator, n_samples, series.tau0_s())
            .map_err(Failure::Curve)?;
    }
    let (series, outliers) =
        crate::outliers::screen(series, req.outliers).map_err(Failure::Curve)?;
    let curve = curve_of(&series, req).map_err(Failure::Curve)?;
    let warnings = warnings_of(&series, &outliers, req.outliers);
    let fit = match &req.fit {
        None => None,
        Some(opts) => {
            let mut opts = opts.clone();
            if opts.counting.is_none() {
                // A counts record's readout: the bootstrap simulates its counting error.
                opts.counting = crate::uncertainty::Counting::of_input(input, &series);
            }
            // The record's own lines, unless the caller gave them (each record of a
            // comparison, recorded and cleaned, is scanned for its own).
            let scan_lines = opts.spectral_lines.is_none()
                && crate::model::lines::takes_lines(req.estimator, &opts);
            if scan_lines {
                opts.spectral_lines = crate::psd::record_lines(&series);
            }
            let mut f = crate::fit::fit(&curve, &opts).map_err(Failure::Fit)?;
            // Outliers judged by their effect (flag): the same chain on the record with
            // them replaced, run only when some were found. A failure there leaves the
            // effect unknown, and apply_outliers then resolves nothing.
            let cleaned = (req.outliers == OutlierPolicy::Flag && outliers.any())
                .then(|| {
                    let clean = crate::outliers::remove(&series, &outliers).ok()?;
                    let c = curve_of(&clean, req).ok()?;
                    let mut o = opts.clone();
                    if scan_lines {
                        o.spectral_lines = crate::psd::record_lines(&clean);
                    }
                    Some((crate::fit::fit(&c, &o).ok()?, clean))
                })
                .flatten();
            crate::fit::apply_outliers(
                &mut f,
                &outliers,
                req.outliers,
                cleaned.as_ref().map(|(c, _)| c),
            );
            // The stationarity of the record the reported fit is of: the cleaned one when
            // apply_outliers reported the cleaned fit (the curve stays the record's as
            // recorded, with the outliers' warning).
            let reported_cleaned = f
                .warnings
                .iter()
                .any(|w| matches!(w, crate::model::FitWarning::Outliers { cleaned: true, .. }));
            let tested = match &cleaned {
                Some((_, clean)) if reported_cleaned => clean,
                _ => &series,
            };
            f.stationarity = fit_stationarity(tested, &f);
            if let Some(st) = f.stationarity.as_ref().filter(|s| !s.stationary) {
                f.warnings.push(crate::model::FitWarning::NotStationary {
                    change_tau_s: st.change_tau_s,
                    change_time_s: st.change_time_s,
                    warmup_end_s: st.warmup_end_s,
                });
            }
            Some(f)
        }
    };
    Ok(Analysis {
        n_samples,
        curve,
        outliers,
        outlier_policy: req.outliers,
        fit,
        warnings,
    })
}

/// The analysis's warnings on `series` as screened: its gaps, then its outliers.
fn warnings_of(
    series: &Series,
    outliers: &OutlierReport,
    policy: OutlierPolicy,
) -> Vec<AnalysisWarning> {
    let mut warnings = Vec::new();
    if series.n_missing() > 0 {
        warnings.push(AnalysisWarning::Gaps {
            n_missing: series.n_missing(),
        });
    }
    if outliers.any() {
        warnings.push(AnalysisWarning::Outliers {
            policy,
            n_runs: outliers.outliers.len(),
            n_samples_flagged: outliers.n_samples_flagged,
        });
    }
    warnings
}

/// What a streamed analysis ([`run_streamed`]) knows before its first point: the record,
/// the screen's findings and the warnings. Its curve has no points.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StreamedHead {
    /// Rate samples of the record as read (missing ones included).
    pub n_samples: usize,
    /// The curve's estimator, tau0, number of samples and unit, without its points.
    pub curve: Curve,
    /// What the outlier screen found.
    pub outliers: OutlierReport,
    /// The policy the screen applied.
    pub outlier_policy: OutlierPolicy,
    /// The analysis's own warnings, in the order they arose.
    pub warnings: Vec<AnalysisWarning>,
    /// Whether the points carry noise types, edf and intervals (not for a record with
    /// gaps, nor for an estimator without an edf model).
    pub intervals: bool,
}

/// [`run`] for a curve too dense to hold (the `all` grid): steps 2-5 of the chain, the
/// points handed to `sink` a chunk at a time by increasing tau
/// ([`crate::stream::compute_streamed`]), each chunk with the [`StreamedHead`]. They are
/// the points of [`run`]'s curve bit for bit. `sink` is called only once every check has
/// passed, so a sink that writes output writes nothing for a run that fails; a record
/// with no point at all gives no call, and the head is returned in any case.
///
/// # Errors
/// [`Error::InvalidParameter`] for a request with a fit (a fit needs the whole curve:
/// use [`run`]); those of [`crate::outliers::screen`] and
/// [`crate::stream::compute_streamed`]; whatever `sink` returns.
///
/// # Examples
/// ```
/// use gyronoise::analysis::{run, run_streamed, AnalysisRequest};
/// use gyronoise::{Estimator, InputKind, RateUnit, Series, SeriesUnit, TauGrid};
/// let y: Vec<f64> = (0..3000u64).map(|k| ((k * 7919) % 1000) as f64 / 1000.0).collect();
/// let s = Series::from_rate(&y, 1.0, SeriesUnit::DegPerHour).unwrap();
/// let req = AnalysisRequest::curve(Estimator::Oavar, TauGrid::All);
/// let mut points = Vec::new();
/// let head = run_streamed(s.clone(), &req, |_head, chunk| {
///     points.extend_from_slice(chunk);
///     Ok::<(), gyronoise::Error>(())
/// })?;
/// let whole = run(s, InputKind::Rate(RateUnit::DegPerHour), &req)?;
/// assert_eq!(points, whole.curve.points);
/// assert_eq!(head.outliers, whole.outliers);
/// # Ok::<(), gyronoise::Error>(())
/// ```
pub fn run_streamed<E: From<Error>>(
    series: Series,
    req: &AnalysisRequest,
    mut sink: impl FnMut(&StreamedHead, &[crate::CurvePoint]) -> std::result::Result<(), E>,
) -> std::result::Result<StreamedHead, E> {
    if req.fit.is_some() {
        return Err(Error::invalid(
            crate::error::Param::Named("fit"),
            "requested",
            "a fit needs the whole curve; a streamed analysis hands it over in chunks",
        )
        .into());
    }
    let n_samples = series.n_samples();
    let (series, outliers) = crate::outliers::screen(series, req.outliers)?;
    let annotate = intervals_of(&series, req);
    let options = crate::stream::StreamOptions {
        annotate,
        bias_correction: req.bias_correction,
        chunk_points: 0,
    };
    let head = StreamedHead {
        n_samples,
        curve: Curve {
            estimator: req.estimator,
            tau0_s: series.tau0_s(),
            n_samples: series.n_samples(),
            unit: series.unit(),
            points: Vec::new(),
        },
        warnings: warnings_of(&series, &outliers, req.outliers),
        outliers,
        outlier_policy: req.outliers,
        intervals: annotate.is_some(),
    };
    crate::stream::compute_streamed(&series, req.estimator, &req.grid, &options, |points| {
        sink(&head, points)
    })?;
    Ok(head)
}

/// Steps 3-5 of the chain: the curve of `series`, with each point's edf and interval
/// (Greenhall & Riley; a fit's weights use the edf) unless the record has gaps, and the
/// bias correction when asked.
fn curve_of(series: &Series, req: &AnalysisRequest) -> Result<Curve> {
    let mut curve = crate::compute(series, req.estimator, &req.grid)?;
    if let Some((kind, o)) = intervals_of(series, req) {
        crate::confidence::annotate_with(&mut curve, series, kind, &o)?;
    }
    if req.bias_correction {
        crate::variance::apply_bias_correction(&mut curve);
    }
    Ok(curve)
}

/// Whether the points get noise types, edf and intervals, and how (step 4): not for a
/// record with gaps (the gap-tolerant OAVAR has no edf model for them), nor for an
/// estimator without an edf model; at the request's confidence.
fn intervals_of(
    series: &Series,
    req: &AnalysisRequest,
) -> Option<(crate::EdfKind, crate::confidence::AnnotateOptions)> {
    if series.n_missing() > 0 {
        return None;
    }
    let kind = req.estimator.edf_kind()?;
    Some((
        kind,
        crate::confidence::AnnotateOptions {
            confidence: req.confidence,
            ..Default::default()
        },
    ))
}

/// The stationarity verdict a fit carries ([`crate::davar::stationarity`], default
/// options): `None` for a record with gaps (the test has no edf model for them) or too
/// short for the test's segments. Its cost is the segment test's few Allan curves, and
/// on a record that fails it the warm-up search's (docs/davar.md gives the timings).
fn fit_stationarity(series: &Series, fit: &ModelFit) -> Option<crate::davar::Stationarity> {
    let o = crate::davar::DavarOptions::default();
    if series.n_missing() > 0 || series.n_samples() < o.segments * crate::davar::MIN_SEGMENT_SAMPLES
    {
        return None;
    }
    // Tested where the fitted model is power-law noise, whose edf the test uses.
    let model = fit.model();
    crate::davar::stationarity_where(series, &o, &|tau| crate::davar::power_law_taus(&model, tau))
        .ok()
}

/// The test plan from a record (`gyronoise plan FILE`): the record analysed as `fit`
/// analyses it, with the analytic errors (the plan needs the model's values, not their
/// errors, and the analytic errors keep it fast), then planned at its sample interval to
/// `rel_error` at `confidence` ([`crate::plan::plan`]). Returns the analysis (its
/// warnings for the front end to say), the plan's request (for its figure,
/// [`crate::plan::figure_curve`]) and the plan.
///
/// # Errors
/// Those of [`run`] and [`crate::plan::plan`]; [`Error::InvalidParameter`] when the fit
/// leaves every term at zero (nothing to plan for).
pub fn plan_record(
    series: Series,
    input: InputKind,
    rel_error: f64,
    confidence: f64,
) -> Result<(Analysis, crate::plan::PlanRequest, crate::plan::Plan)> {
    let tau0_s = series.tau0_s();
    let fit = FitOptions {
        uncertainty: crate::model::UncertaintyMethod::Analytic,
        ..FitOptions::new()
    };
    let req = AnalysisRequest::fitted(Estimator::Oavar, TauGrid::Octave, fit, OutlierPolicy::Flag);
    let a = run(series, input, &req)?;
    let f = a
        .fit
        .as_ref()
        .ok_or_else(|| Error::Numerical("the analysis of a fit request returned no fit".into()))?;
    let model = f.planning_model();
    if model.coefficients.iter().all(|c| *c == 0.0) {
        return Err(Error::invalid(
            crate::error::Param::Data,
            "all terms zero",
            "the record's fit has no term to plan for",
        ));
    }
    let r = crate::plan::PlanRequest {
        model,
        tau0_s,
        rel_error,
        confidence,
    };
    let p = crate::plan::plan(&r)?;
    Ok((a, r, p))
}

/// A manifest's analysis: its runs, each analysed, and each campaign's sweep fit.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepAnalysis {
    /// The manifest as read.
    pub manifest: Manifest,
    /// Every run's curve and fit, in the manifest's order.
    pub runs: Vec<RunAnalysis>,
    /// Each campaign's b0 and b1 with their errors and intervals, in first-seen order.
    pub campaigns: Vec<CampaignFit>,
}

/// Reads the manifest at `path`, analyses every run with `opts` and fits each campaign's
/// sweep with `sweep`.
///
/// # Errors
/// The manifest's, the first failing run's (named), or the sweep fit's error.
pub fn analyze_manifest(
    path: &Path,
    opts: &AnalysisOptions,
    sweep: SweepOptions,
) -> Result<SweepAnalysis> {
    let manifest = Manifest::load(path)?;
    let runs = analyze(&manifest, opts)?;
    let campaigns = fit_sweep(&sweep_runs(&runs), sweep)?;
    Ok(SweepAnalysis {
        manifest,
        runs,
        campaigns,
    })
}

/// One run's file read with `read` and analysed as `req` asks: what `gyronoise allan
/// FILE` or `gyronoise fit FILE` computes.
///
/// # Errors
/// The reader's (with file, line and column), and those of [`run`].
pub fn analyze_file(path: &Path, read: &ReadOptions, req: &AnalysisRequest) -> Result<Analysis> {
    let series = crate::read::read_series(path, read)?;
    run(series, read.input, req)
}

#[cfg(test)]
mod outlier_effect_tests {
    use super::*;
    use crate::model::{FitWarning, Term, TermVerdict};
    use crate::outliers::OutlierPolicy;
    use crate::{RateUnit, SeriesUnit};

    /// 1e6 samples of white rate noise (1 deg/h per sample at 100 Hz) with spikes of
    /// `size` deg/h about every `every`-th sample from 1000 on (`n_spikes` of them), fitted by
    /// the default chain (outliers flagged, i.e. judged by their effect).
    fn spiked(n_spikes: usize, every: usize, size: f64) -> Analysis {
        let mut y = crate::testutil::white(1_000_000, 31);
        // Each at a pseudo-random place in its stretch of `every` samples: a regular
        // train would be a comb of spectral lines (which the fit takes out as such), and
        // a jitter uniform over the whole spacing leaves none.
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(99);
        for k in 0..n_spikes {
            y[1000 + k * every + rng.random_range(0..every)] += size;
        }
        let s = Series::from_rate(&y, 0.01, SeriesUnit::DegPerHour).unwrap();
        let mut fit = FitOptions::new();
        fit.uncertainty = crate::model::UncertaintyMethod::Analytic;
        let req = AnalysisRequest::fitted(
            Estimator::Oavar,
            TauGrid::Octave,
            fit,
            OutlierPolicy::default(),
        );
        run(s, InputKind::Rate(RateUnit::DegPerHour), &req).unwrap()
    }

    /// Three isolated spikes in 1e6 samples: found, reported with their effect on each
    /// term, and N, which they move by less than its error (3 x 30^2 / 1e6 = 0.3 % of the
    /// white variance, 0.14 % of N, against a standard error of about 0.2 %), is resolved
    /// under the default policy, from the record with them replaced.
    /// The outliers' effect on N.
    fn n_effect(f: &ModelFit) -> &crate::model::OutlierEffect {
        f.outlier_effect
            .iter()
            .find(|e| e.term == Term::AngleRandomWalk)
            .expect("N's effect")
    }

    #[test]
    fn three_isolated_spikes_leave_n_resolved_under_the_default() {
        let a = spiked(3, 300_000, 30.0);
        assert_eq!(a.outliers.outliers.len(), 3);
        let f = a.fit.unwrap();
        assert_eq!(f.verdict(Term::AngleRandomWalk), TermVerdict::Resolved);
        assert!(f.coefficients[1].resolved);
        let e = n_effect(&f);
        assert!(!e.moved, "{e:?}");
        assert!(e.shift.unwrap().abs() <= e.tolerance.unwrap(), "{e:?}");
        // The typed warning carries the same effect, and says where the spikes are.
        assert!(f.warnings.iter().any(|w| matches!(
            w,
            FitWarning::Outliers { report, policy: OutlierPolicy::Flag, effect, cleaned: true }
                if report.outliers.len() == 3 && effect == &f.outlier_effect
        )));
    }

    /// 300 spikes of 30 deg/h (0.03 % of the samples, the second real record of issue
    /// 22) add 300 x 900 / 1e6 = 27 % to the white variance: N moves by tens of its
    /// errors. They are few enough to replace (`MAX_CLEANED_SHARE`), so the fit reported
    /// is the cleaned one: N resolved, near the true N, and the warning gives both values.
    #[test]
    fn a_few_spikes_that_move_n_report_the_cleaned_fit() {
        let a = spiked(300, 3000, 30.0);
        assert_eq!(a.outliers.outliers.len(), 300);
        let f = a.fit.unwrap();
        assert_eq!(f.verdict(Term::AngleRandomWalk), TermVerdict::Resolved);
        let e = n_effect(&f);
        assert!(e.moved, "{e:?}");
        let clean = e.value_cleaned.unwrap();
        assert_eq!(f.terms.arw_deg_per_sqrt_h.value, Some(clean));
        assert!(e.value_recorded > 1.1 * clean, "{e:?}");
        let n_true = (0.01f64 / 3600.0).sqrt();
        let se = f.terms.arw_deg_per_sqrt_h.stderr.unwrap();
        assert!(
            (clean - n_true).abs() <= 3.0 * se,
            "{clean} ± {se} vs {n_true}"
        );
        assert!(f.warnings.iter().any(|w| matches!(
            w,
            FitWarning::Outliers { cleaned: true, effect, .. } if effect == &f.outlier_effect
        )));
        assert!(!f.warnings.iter().any(|w| matches!(
            w,
            FitWarning::Unresolved {
                why: crate::model::Unresolved::Outliers,
                ..
            }
        )));
    }

    /// 2000 spikes of 30 deg/h (0.2 % of the samples, more than `MAX_CLEANED_SHARE`) add
    /// 2000 x 900 / 1e6 = 1.8 times the white variance: N moves from 1 to about 1.67 (in
    /// its unit), hundreds of standard errors; N is not resolved, with verdict
    /// `outliers`, and the cleaned value (near the true N) is given beside it, not in its
    /// place.
    #[test]
    fn many_large_spikes_that_move_n_leave_it_unresolved_with_verdict_outliers() {
        let a = spiked(2000, 499, 30.0);
        assert_eq!(a.outliers.outliers.len(), 2000);
        let f = a.fit.unwrap();
        assert_eq!(f.verdict(Term::AngleRandomWalk), TermVerdict::Outliers);
        assert!(!f.coefficients[1].resolved);
        let e = n_effect(&f);
        assert!(e.moved, "{e:?}");
        let (rec, clean) = (e.value_recorded, e.value_cleaned.unwrap());
        assert!((rec / clean - 2.8f64.sqrt()).abs() < 0.1, "{e:?}");
        // The reported N is the recorded one (withheld as unresolved), not the cleaned.
        assert_eq!(f.terms.arw_deg_per_sqrt_h.value, Some(rec));
        // N's true value: 1 deg/h per sample at 0.01 s, sqrt(tau0_h) deg/sqrt(h).
        let n_true = (0.01f64 / 3600.0).sqrt();
        assert!((clean / n_true - 1.0).abs() < 0.02, "{clean} vs {n_true}");
    }
}

#[cfg(test)]
mod streamed_tests {
    use super::*;
    use crate::testutil::white;
    use crate::{RateUnit, SeriesUnit};

    /// The streamed analysis's points, head and warnings are the whole analysis's under
    /// every policy, with outliers and with gaps, for an estimator with and without an
    /// edf model, in chunks as the sink gets them.
    #[test]
    fn streamed_points_are_the_whole_analysis() {
        let mut y = white(6000, 7);
        y[1000] += 60.0;
        y[4000] -= 60.0;
        let spiked = Series::from_rate(&y, 0.1, SeriesUnit::DegPerHour).unwrap();
        y[2500] = f64::NAN;
        let gapped = Series::from_rate(&y, 0.1, SeriesUnit::DegPerHour).unwrap();
        let input = InputKind::Rate(RateUnit::DegPerHour);
        for series in [&spiked, &gapped] {
            for policy in [
                OutlierPolicy::Flag,
                OutlierPolicy::Remove,
                OutlierPolicy::Keep,
            ] {
                for estimator in [Estimator::Oavar, Estimator::Mtie] {
                    let req = AnalysisRequest {
                        outliers: policy,
                        ..AnalysisRequest::curve(estimator, TauGrid::All)
                    };
                    let what = format!("{policy:?} {estimator:?} gaps={}", series.n_missing());
                    let whole = run(series.clone(), input, &req);
                    let (mut points, mut calls) = (Vec::new(), 0);
                    let streamed = run_streamed(series.clone(), &req, |h, chunk| {
                        assert!(h.curve.points.is_empty());
                        calls += 1;
                        points.extend_from_slice(chunk);
                        Ok::<(), Error>(())
                    });
                    // An estimator without a gap-tolerant form is refused by both, alike
                    // and before any point.
                    let (whole, head) = match (whole, streamed) {
                        (Ok(w), Ok(h)) => (w, h),
                        (Err(a), Err(b)) => {
                            assert_eq!(a.to_string(), b.to_string(), "{what}");
                            assert_eq!(calls, 0, "{what}");
                            continue;
                        }
                        (a, b) => panic!("{what}: {:?} vs {:?}", a.err(), b.err()),
                    };
                    assert!(calls > 0, "{what}");
                    assert_eq!(points, whole.curve.points, "{what}");
                    assert_eq!(head.outliers, whole.outliers, "{what}");
                    assert_eq!(head.warnings, whole.warnings, "{what}");
                    assert_eq!(head.n_samples, whole.n_samples, "{what}");
                    let annotated = whole.curve.points.iter().any(|p| p.edf.is_some());
                    assert_eq!(head.intervals, annotated, "{what}");
                }
            }
        }
    }

    /// A fit needs the whole curve: refused before anything is computed.
    #[test]
    fn a_streamed_fit_is_refused() {
        let s = Series::from_rate(&white(500, 1), 1.0, SeriesUnit::DegPerHour).unwrap();
        let req = AnalysisRequest::fitted(
            Estimator::Oavar,
            TauGrid::All,
            FitOptions::new(),
            OutlierPolicy::Flag,
        );
        let e = run_streamed(s, &req, |_, _| -> Result<()> {
            panic!("no point is handed over")
        })
        .unwrap_err();
        assert!(matches!(e, Error::InvalidParameter { .. }), "{e}");
    }
}

#[cfg(test)]
mod stationarity_tests {
    use super::*;
    use crate::sim::{GyroParams, OutputKind, SensorStages, Simulator, SineComponent, WhiteRate};
    use crate::RateUnit;

    /// A stationary 0.9 h MEMS-like record with a 0.19 Hz temperature-control cycle (the
    /// third real record of issue 22): the test with the power-law edf at every factor
    /// calls it not stationary (the sinusoid's and the filter's taus), the fit's check,
    /// which tests only where the fitted model is power-law noise, does not.
    #[test]
    fn a_sinusoid_and_a_filter_are_not_a_change_of_the_record() {
        let p = GyroParams {
            white: WhiteRate::Arw {
                arw_deg_per_sqrt_h: 0.3,
            },
            bias_instability_deg_per_h: 3.0,
            tau0_s: 0.01,
            n_samples: 324_000,
            seed: 1,
            ..GyroParams::default()
        };
        let stages = SensorStages {
            sines: vec![SineComponent {
                amplitude_deg_per_h: 50.0,
                frequency_hz: 0.19,
                phase_deg: None,
            }],
            lowpass_bandwidth_hz: Some(25.0),
            decimation: 4,
            ..SensorStages::none()
        };
        let s = Simulator::with_stages(&p, &stages)
            .unwrap()
            .into_series(OutputKind::IdealRate)
            .unwrap();
        let every = crate::davar::stationarity(&s, &crate::davar::DavarOptions::default()).unwrap();
        assert!(!every.stationary, "{:?}", every.test);
        let mut o = FitOptions::new();
        o.uncertainty = crate::model::UncertaintyMethod::Analytic;
        let req =
            AnalysisRequest::fitted(Estimator::Oavar, TauGrid::Octave, o, OutlierPolicy::Flag);
        let f = run(s, InputKind::Rate(RateUnit::DegPerHour), &req)
            .unwrap()
            .fit
            .unwrap();
        assert!(f.sinusoid.is_some(), "the model choice finds the cycle");
        let st = f.stationarity.as_ref().expect("tested");
        assert!(st.stationary, "{:?}", st.test);
        assert!(!st.test.taus.is_empty());
        assert!(!f
            .warnings
            .iter()
            .any(|w| matches!(w, crate::model::FitWarning::NotStationary { .. })));
    }
}
