//! What a fit has to tell its reader: a typed [`FitWarning`] per case, shown through
//! `Display`. Code decides on the variant, never on the text.

use super::{ExtraTerm, Quantization, RangeChoice, Term, Weighting, RESOLVED_Z};
use crate::error::Param;
use crate::outliers::{OutlierPolicy, OutlierReport};
use serde::{Deserialize, Serialize};
use std::fmt;

/// Why a coefficient is not resolved.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Unresolved {
    /// Held at the non-negativity bound.
    AtBound,
    /// Its 95 % interval includes zero.
    IntervalIncludesZero {
        /// The value.
        value: f64,
        /// Its standard error (may be NaN when unknown).
        stderr: f64,
    },
    /// The model is rejected by the adequacy test: nothing is resolved.
    ModelRejected,
    /// The record's outliers move the term beyond its error (the default policy, flag,
    /// judges them by their effect: [`crate::fit::apply_outliers`]).
    Outliers,
    /// The tau regions where the model is rejected determine it: leaving them out moves
    /// it by about its own size ([`super::regions`]).
    RegionRejected,
}

/// Where the residuals of a rejected model sit.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ResidualRegion {
    /// First tau of the run of largest standardized residuals, s.
    pub tau_from_s: f64,
    /// Last tau of it, s.
    pub tau_to_s: f64,
    /// Whether the data lie above the model there (else below).
    pub data_above: bool,
    /// The largest standardized (whitened) residual in it.
    pub max_z: f64,
}

/// One warning of a fit.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
#[non_exhaustive]
pub enum FitWarning {
    /// A coefficient the data do not resolve.
    Unresolved {
        /// The term.
        term: Term,
        /// Why.
        why: Unresolved,
    },
    /// The weighted residuals are far above their expectation.
    PoorFit {
        /// The reduced chi-squared.
        reduced_chi2: f64,
    },
    /// GLS was not used: too many points.
    GlsTooManyPoints {
        /// Points in the fit.
        n: usize,
        /// The limit.
        limit: usize,
    },
    /// GLS was not used: the working covariance is not positive definite.
    GlsNotPositiveDefinite,
    /// The counting model: a freely fitted a2 is above the counting value.
    ExcessAngleNoise {
        /// The free a2, deg^2.
        a2: f64,
        /// Its standard error.
        stderr: f64,
        /// Standard errors above the counting value.
        z: f64,
        /// The counting value q^2/4, deg^2.
        counting_a2: f64,
        /// One count, deg.
        count_deg: f64,
        /// Decisive (a2 was fitted) or only suggestive (a2 held, a warning).
        fitted: bool,
    },
    /// The counting model moved the start of the fit range.
    CountingRangeStart {
        /// The start, s.
        tau_s: f64,
        /// One count, deg.
        count_deg: f64,
        /// The randomization constant (counts^2).
        randomized_count_var: f64,
    },
    /// a1 is not resolved because of a counting readout.
    CountingA1Unresolved {
        /// One count, deg.
        count_deg: f64,
        /// From when the counting error is white, s (`None`: no ARW above it).
        white_from_tau_s: Option<f64>,
    },
    /// The bootstrap was over its work limit.
    BootstrapSkipped {
        /// Samples.
        n_samples: usize,
        /// Points.
        n_points: usize,
        /// Fewest replicates.
        min_replicates: usize,
        /// The work limit.
        max_work: u64,
        /// The weighting whose errors are reported instead.
        weighting: Weighting,
    },
    /// The bootstrap failed.
    BootstrapFailed {
        /// The error.
        error: String,
        /// The weighting whose errors are reported instead.
        weighting: Weighting,
    },
    /// The bootstrap errors were scaled for lack of fit.
    BootstrapInflated {
        /// The data's reduced chi-squared.
        reduced_chi2: f64,
        /// The factor on the covariance.
        factor: f64,
    },
    /// Coefficients moved by the bootstrap bias correction.
    BiasCorrected {
        /// (term, change).
        changes: Vec<(Term, f64)>,
    },
    /// Some replicate fits failed.
    ReplicatesFailed {
        /// Failed.
        failed: usize,
        /// Run.
        total: usize,
    },
    /// Fewer replicates than asked for.
    ReplicatesReduced {
        /// Run.
        replicates: usize,
        /// Asked.
        asked: usize,
    },
    /// The automatic range choice left out short-tau points.
    RangeChosen {
        /// The start of the range, s.
        tau_min_s: f64,
        /// The first start on which the model is adequate, s (the range starts a
        /// margin later).
        first_adequate_tau_s: f64,
        /// Points left out at the short end.
        dropped: usize,
        /// The p-value over the whole range.
        p_value_full: f64,
    },
    /// Spectral lines above the fitted band were taken out of the Allan points before
    /// the fit ([`super::lines`]).
    LinesTakenOut {
        /// The lines and how much they held.
        correction: super::lines::LineCorrection,
    },
    /// The model is rejected over the whole range and adequate without the tau regions
    /// listed, which the fit left out ([`super::regions`]).
    RegionsLeftOut {
        /// The regions, the rejected test and the shifts of the coefficients.
        exclusion: super::regions::RegionExclusion,
    },
    /// The adequacy test rejects the model.
    ModelRejected {
        /// The statistic.
        statistic: f64,
        /// Its degrees of freedom.
        dof: usize,
        /// The p-value.
        p_value: f64,
        /// Where the residuals are largest.
        region: Option<ResidualRegion>,
    },
    /// The record holds outliers (see [`crate::outliers`]): how many, where, and what
    /// the fit did with them.
    Outliers {
        /// What the screening found.
        report: OutlierReport,
        /// What the fit did: flag (judged by their effect), remove (fitted the cleaned
        /// record) or keep (fitted the record as it is).
        policy: OutlierPolicy,
        /// Under flag: how far they move each fitted term (empty when the fit of the
        /// cleaned record failed, and then nothing is resolved).
        #[serde(default)]
        effect: Vec<super::OutlierEffect>,
        /// Under flag: the fit reported is that of the record with them replaced (they
        /// are few enough to replace, [`crate::fit::apply_outliers`]).
        #[serde(default)]
        cleaned: bool,
    },
    /// The automatic model choice added Markov and/or sinusoidal terms to eq. 1
    /// (`extra::choose`).
    TermsAdded {
        /// The terms added.
        terms: Vec<ExtraTerm>,
        /// The adequacy p-value of the fit without them (over the whole range when
        /// `widened`).
        p_value_without: f64,
        /// Added to model a sensor's filter: eq. 1 alone was adequate only on a range
        /// cut at the short end, the added term is adequate on a wider one.
        #[serde(default)]
        widened: bool,
    },
    /// A Markov or sinusoidal term the data do not resolve ([`super::extra`]).
    ExtraUnresolved {
        /// The term.
        term: ExtraTerm,
        /// Its amplitude is held at the non-negativity bound.
        at_bound: bool,
        /// Its time or frequency is at the end of its search range.
        at_search_limit: bool,
    },
    /// A datasheet reading (IEEE Std 952-1997 Annex C slope method,
    /// [`super::readings`]) and the fitted term disagree beyond both errors: the
    /// reading's 95 % interval and the fit's do not overlap.
    ReadingDisagrees {
        /// The IEEE term.
        term: Term,
        /// The reading, in the term's IEEE unit.
        reading: f64,
        /// Its 95 % interval.
        reading_low: f64,
        /// Its 95 % interval.
        reading_high: f64,
        /// The fitted term.
        fitted: f64,
        /// Its standard error.
        fitted_stderr: f64,
    },
    /// The record fails the stationarity test ([`crate::davar::stationarity`]): its
    /// segments' Allan curves disagree, so one model of eq. 1 does not describe it all.
    NotStationary {
        /// The tau where the segments disagree most, s.
        change_tau_s: Option<f64>,
        /// The start of the segment that differs most, s.
        change_time_s: Option<f64>,
        /// The end of a warm-up after which the record passes, s (none found: `None`).
        warmup_end_s: Option<f64>,
    },
}

impl FitWarning {
    /// Whether the warning is about one coefficient's resolution (re-judged after the
    /// bootstrap).
    pub fn is_about_a_coefficient(&self) -> bool {
        matches!(self, FitWarning::Unresolved { .. })
    }
}

/// What the least-squares errors of a fit with `w` stand for, when the bootstrap could
/// not run.
fn fallback_note(w: Weighting) -> &'static str {
    match w {
        Weighting::Gls => "the standard errors are the generalized least-squares ones (the white-noise covariance of the Allan points; not calibrated for a counting error that is not white or for the other noise terms)",
        _ => "the standard errors treat the Allan points as independent and understate the error",
    }
}

/// A warning written for a rate in another unit than deg/h ([`FitWarning::in_unit`]).
pub struct InUnit<'a> {
    warning: &'a FitWarning,
    rate_unit: &'a str,
}

impl FitWarning {
    /// The warning with its coefficients' units for a rate in `rate_unit` (`m/s^2` for
    /// an accelerometer): the fit itself does not know what its rate is.
    pub fn in_unit<'a>(&'a self, rate_unit: &'a str) -> InUnit<'a> {
        InUnit {
            warning: self,
            rate_unit,
        }
    }
}

impl fmt::Display for FitWarning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        self.in_unit("deg/h").fmt(f)
    }
}

impl fmt::Display for InUnit<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.warning {
            FitWarning::Unresolved { term, why } => {
                write!(
                    f,
                    "{} ({}) is not resolved by the data: ",
                    term.coefficient_name(),
                    term.meaning()
                )?;
                match why {
                    Unresolved::AtBound => write!(f, "held at the non-negativity bound (zero)"),
                    Unresolved::IntervalIncludesZero { value, stderr } => write!(
                        f,
                        "its 95 % interval includes zero ({:.4e} ± {:.4e} {})",
                        value,
                        RESOLVED_Z * stderr,
                        term.coefficient_unit_for(self.rate_unit)
                    ),
                    Unresolved::ModelRejected => write!(
                        f,
                        "the model is rejected by the adequacy test, so no coefficient is resolved"
                    ),
                    Unresolved::Outliers => write!(
                        f,
                        "the record's outliers move it beyond its error (see the outlier warning; {} fits the record without them)",
                        Param::Outliers.mention_setting(OutlierPolicy::Remove.name())
                    ),
                    Unresolved::RegionRejected => write!(
                        f,
                        "the tau region where the model is rejected determines it (leaving that region out moves it by about its own size, which its error now includes)"
                    ),
                }
            }
            FitWarning::PoorFit { reduced_chi2 } => write!(
                f,
                "the model does not describe the data within their uncertainties (reduced chi-squared {reduced_chi2:.1}); standard errors are scaled up accordingly"
            ),
            FitWarning::GlsTooManyPoints { n, limit } => write!(
                f,
                "generalized least squares skipped: {n} points is over its limit of {limit}; fitted with each point's uncertainty as weight"
            ),
            FitWarning::GlsNotPositiveDefinite => write!(
                f,
                "generalized least squares skipped: the working covariance of the Allan points is not positive definite; fitted with each point's uncertainty as weight"
            ),
            FitWarning::ExcessAngleNoise {
                a2,
                stderr,
                z,
                counting_a2,
                count_deg,
                fitted,
            } => {
                let what = format!(
                    "a2 fitted freely is {a2:.3e} ± {stderr:.2e} deg^2, {z:.1} standard errors above the counting value q^2/4 = {counting_a2:.3e} deg^2 (one count {count_deg:.3e} deg)"
                );
                if *fitted {
                    write!(f, "the data carry more white angle noise than the counting step explains ({what}): a2 is fitted, not held at the counting value")
                } else {
                    write!(f, "the data may carry more white angle noise than the counting step explains ({what}); a2 is held at the counting value — if the readout has other white angle noise, fit it with {}", Param::Quantization.mention_setting(Quantization::Fit.name()))
                }
            }
            FitWarning::CountingRangeStart {
                tau_s,
                count_deg,
                randomized_count_var,
            } => write!(
                f,
                "fit range starts at {tau_s:.4} s: below it the white rate noise has not randomized the counting error (one count {count_deg:.3e} deg; it is white from {randomized_count_var} q^2/a1), so its Allan variance is not q^2/(4 tau^2)"
            ),
            FitWarning::CountingA1Unresolved {
                count_deg,
                white_from_tau_s,
            } => match white_from_tau_s {
                Some(t) => write!(
                    f,
                    "a1 (angle random walk N) is not resolved by the data: with a counting readout of one count = {count_deg:.3e} deg the counting error is white only from about {t:.0} s, and the record does not reach far enough beyond it; below that time the counts do not separate the angle random walk from the counting error"
                ),
                None => write!(
                    f,
                    "a1 (angle random walk N) is not resolved by the data: no angle random walk is seen above the counting error (one count = {count_deg:.3e} deg)"
                ),
            },
            FitWarning::BootstrapSkipped {
                n_samples,
                n_points,
                min_replicates,
                max_work,
                weighting,
            } => write!(
                f,
                "bootstrap skipped: {n_samples} samples x {n_points} points x {min_replicates} replicates is over the work limit of {:.2e}; {}",
                *max_work as f64,
                fallback_note(*weighting)
            ),
            FitWarning::BootstrapFailed { error, weighting } => {
                write!(f, "{error}; {}", fallback_note(*weighting))
            }
            FitWarning::BootstrapInflated {
                reduced_chi2,
                factor,
            } => write!(
                f,
                "the data scatter about the model more than simulated records of the fitted model do (reduced chi-squared {:.2}, {:.0} % above the replicates'); standard errors are scaled up by {:.2}",
                reduced_chi2,
                100.0 * (factor - 1.0),
                factor.sqrt()
            ),
            FitWarning::BiasCorrected { changes } => {
                let list: Vec<String> = changes
                    .iter()
                    .map(|(t, d)| format!("{} by {:+.3e}", t.coefficient_name(), d))
                    .collect();
                write!(
                    f,
                    "bias-corrected by the bootstrap (the estimator's bias on records of the fitted model): {}",
                    list.join(", ")
                )
            }
            FitWarning::ReplicatesFailed { failed, total } => write!(
                f,
                "bootstrap: {failed} of {total} replicate fits failed and were left out"
            ),
            FitWarning::ReplicatesReduced { replicates, asked } => write!(
                f,
                "bootstrap reduced to {replicates} replicates (of {asked}) by the work limit; the standard errors are less precise"
            ),
            FitWarning::RangeChosen {
                tau_min_s,
                first_adequate_tau_s,
                dropped,
                p_value_full,
            } => write!(
                f,
                "fit range starts at {} s (chosen automatically): the model is rejected over the whole range (p = {p_value_full:.2e}) and adequate from {} s, so the {dropped} shortest-tau point(s) are left out{} (a sensor filter or readout shapes the curve there); {} sets the start, {} keeps every point",
                sig3(*tau_min_s),
                sig3(*first_adequate_tau_s),
                if tau_min_s > first_adequate_tau_s {
                    ", one beyond that as a margin"
                } else {
                    ""
                },
                Param::TauMin.mention(),
                Param::Range.mention_setting(RangeChoice::Full.name()),
            ),
            FitWarning::LinesTakenOut { correction } => write!(
                f,
                "{} spectral line(s) above the fitted band (the lowest at {} Hz) were taken out of the Allan variance before the fit (at most {} % of a fitted point, at {} s){}; `gyronoise psd` shows them",
                correction.n_lines,
                sig3(correction.lowest_frequency_hz),
                sig3(100.0 * correction.max_share),
                sig3(correction.at_tau_s),
                if correction.dropped > 0 {
                    format!(", and {} point(s) where they dwarf the noise were left out", correction.dropped)
                } else {
                    String::new()
                },
            ),
            FitWarning::NotStationary {
                change_tau_s,
                change_time_s,
                warmup_end_s,
            } => {
                write!(
                    f,
                    "the record is not stationary: its segments' Allan curves disagree (Bartlett's test, level {})",
                    crate::davar::DEFAULT_LEVEL
                )?;
                if let (Some(t), Some(w)) = (change_tau_s, change_time_s) {
                    let w = if *w == 0.0 { "0".into() } else { sig3(*w) };
                    write!(f, ", most at tau {} s in the segment from {w} s", sig3(*t))?;
                }
                match warmup_end_s {
                    Some(e) => write!(
                        f,
                        "; it is stationary after a warm-up ending at {} s: drop it (gyronoise davar shows how each term moves)",
                        sig3(*e)
                    ),
                    None => write!(f, "; no warm-up end found in the first half: the noise changes along the record (see gyronoise davar)"),
                }
            }
            FitWarning::RegionsLeftOut { exclusion } => {
                let a = exclusion.full;
                let list: Vec<String> = exclusion
                    .regions
                    .iter()
                    .map(|r| {
                        format!(
                            "{} .. {} s (data {} the model)",
                            sig3(r.tau_from_s),
                            sig3(r.tau_to_s),
                            if r.data_above { "above" } else { "below" }
                        )
                    })
                    .collect();
                write!(
                    f,
                    "the model is rejected over the whole range (chi-squared {:.1} on {} degrees of freedom, p = {:.2e}) and adequate without the points at tau {}, which the fit leaves out: something eq. 1 does not describe (a periodic disturbance, a correlated bump, a filter) lifts the curve there; each term's error includes how far leaving them out moves it, and a term they move by about its own size is not resolved",
                    a.statistic,
                    a.dof,
                    a.p_value,
                    list.join(", ")
                )
            }
            FitWarning::ModelRejected {
                statistic,
                dof,
                p_value,
                region,
            } => {
                write!(
                    f,
                    "the model is rejected: it does not describe the Allan points (chi-squared {statistic:.1} on {dof} degrees of freedom, p = {p_value:.2e}); no coefficient is marked resolved"
                )?;
                if let Some(r) = region {
                    write!(
                        f,
                        "; the residuals are largest at tau {} .. {} s, where the data lie {} the model (up to {:.1} standard deviations)",
                        sig3(r.tau_from_s),
                        sig3(r.tau_to_s),
                        if r.data_above { "above" } else { "below" },
                        r.max_z
                    )?;
                }
                Ok(())
            }
            FitWarning::Outliers {
                report,
                policy,
                effect,
                cleaned,
            } => {
                write!(f, "{report}; ")?;
                match policy {
                    OutlierPolicy::Flag if !effect.is_empty() => {
                        write!(f, "judged by their effect (the fit of the record as recorded against the fit with them replaced by the line between their neighbours; a term is moved when the shift exceeds the two fits' standard errors combined): ")?;
                        let list: Vec<String> = effect
                            .iter()
                            .map(|e| {
                                let t = e.term;
                                match (e.shift, e.tolerance) {
                                    (Some(d), Some(tol)) => format!(
                                        "{} moved by {} {} ({} its error {}){}",
                                        t.symbol(),
                                        sig3_signed(d),
                                        t.ieee_unit(),
                                        if e.moved { "beyond" } else { "within" },
                                        sig3(tol),
                                        match (e.moved, *cleaned) {
                                            (false, _) => "",
                                            (true, true) => ", reported from the record with them replaced",
                                            (true, false) => ", not resolved",
                                        }
                                    ),
                                    _ => format!(
                                        "{} cannot be compared (no standard error){}",
                                        t.symbol(),
                                        if *cleaned {
                                            ", reported from the record with them replaced"
                                        } else {
                                            ", not resolved"
                                        }
                                    ),
                                }
                            })
                            .collect();
                        if *cleaned {
                            write!(f, "every term is reported from the record with them replaced (they are at most {} % of the samples); ", sig3(100.0 * crate::fit::MAX_CLEANED_SHARE))?;
                        } else if effect.iter().any(|e| e.moved) {
                            write!(f, "they are more than {} % of the samples, too many to replace without changing the noise; ", sig3(100.0 * crate::fit::MAX_CLEANED_SHARE))?;
                        }
                        write!(
                            f,
                            "{}; {} fits the record without them, {} as it is",
                            list.join(", "),
                            Param::Outliers.mention_setting(OutlierPolicy::Remove.name()),
                            Param::Outliers.mention_setting(OutlierPolicy::Keep.name())
                        )
                    }
                    OutlierPolicy::Flag => write!(
                        f,
                        "their effect could not be judged (no fit of the record with them replaced), so no coefficient is marked resolved ({} fits the record with them replaced by the line between their neighbours, {} fits it as it is)",
                        Param::Outliers.mention_setting(OutlierPolicy::Remove.name()),
                        Param::Outliers.mention_setting(OutlierPolicy::Keep.name())
                    ),
                    OutlierPolicy::Remove => write!(
                        f,
                        "they were replaced by the line between their neighbours before the fit"
                    ),
                    OutlierPolicy::Keep => write!(
                        f,
                        "kept: the fit describes the record with them ({})",
                        Param::Outliers.mention_setting(OutlierPolicy::Keep.name())
                    ),
                }
            }
            FitWarning::TermsAdded {
                terms,
                p_value_without,
                widened,
            } => {
                let list: Vec<String> = terms
                    .iter()
                    .map(|t| format!("{} ({})", t.name(), t.meaning()))
                    .collect();
                if *widened {
                    write!(
                        f,
                        "terms added to eq. 1 by the automatic model choice: {}; without them the model is rejected over the whole range (p = {p_value_without:.2e}) and the short-tau points a sensor filter shapes would be left out; with them the model is adequate on a wider range; N is the white level at tau >> T_c and B the flicker level of a0",
                        list.join(", ")
                    )
                } else {
                    write!(
                        f,
                        "terms added to eq. 1 by the automatic model choice: {}; without them the model is rejected (p = {p_value_without:.2e}); N and B remain the white and flicker levels of a1 and a0",
                        list.join(", ")
                    )
                }
            }
            FitWarning::ReadingDisagrees {
                term,
                reading,
                reading_low,
                reading_high,
                fitted,
                fitted_stderr,
            } => write!(
                f,
                "the datasheet reading of {} ({}) is {} ({} .. {}, 95 %) {} and the fit's {} ± {}: they disagree beyond both errors (the reading is model-free: a bump, a filter or a periodic term near its tau shifts it)",
                term.symbol(),
                term.name(),
                sig3(*reading),
                sig3(*reading_low),
                sig3(*reading_high),
                term.ieee_unit(),
                sig3(*fitted),
                sig3(RESOLVED_Z * fitted_stderr),
            ),
            FitWarning::ExtraUnresolved {
                term,
                at_bound,
                at_search_limit,
            } => {
                write!(
                    f,
                    "the {} term ({}) is not resolved by the data: ",
                    term.name(),
                    term.meaning()
                )?;
                if *at_bound {
                    write!(f, "its amplitude is held at the non-negativity bound (zero)")
                } else if *at_search_limit {
                    write!(
                        f,
                        "its {} is at the end of its search range, so the fitted points do not determine it",
                        match term {
                            ExtraTerm::Markov => "correlation time",
                            ExtraTerm::Sinusoid => "frequency",
                        }
                    )
                } else {
                    write!(f, "the 95 % interval of its amplitude includes zero, or its time or frequency has no standard error")
                }
            }
        }
    }
}

/// [`sig3`] with its sign.
fn sig3_signed(x: f64) -> String {
    if x < 0.0 {
        format!("-{}", sig3(-x))
    } else {
        format!("+{}", sig3(x))
    }
}

/// `x` with three significant digits, without an exponent between 0.01 and 1e5.
fn sig3(x: f64) -> String {
    if !(0.01..1e5).contains(&x) {
        return format!("{x:.2e}");
    }
    let decimals = (2 - x.log10().floor() as i32).max(0) as usize;
    format!("{x:.decimals$}")
}
