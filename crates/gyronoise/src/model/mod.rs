//! Least-squares fit of the IEEE noise model (docs/conventions.md §5, eq. 1; IEEE Std 952-1997 Annex C,
//! IEEE Std 647-2006):
//!
//! `sigma^2(tau) = a0 + a1/tau + a2/tau^2 + a3*tau + a4*tau^2`
//!
//! with sigma^2 the Allan (or classical) variance of the rate in (deg/h)^2 and **tau in
//! hours**. The model is linear in the coefficients, so each fit is a (weighted) linear
//! least-squares problem, solved by SVD on unit-norm columns for conditioning.
//!
//! - **Weighting** `gls` (default, overlapping Allan variance): generalized least
//!   squares, minimising `r^T C^-1 r` with `C` the working covariance of the Allan
//!   variance points of [`crate::covariance`] — exact for white rate noise (a1) and white
//!   angle noise (a2), whose estimates at different tau are strongly correlated, plus
//!   the Greenhall–Riley edf variance on the diagonal for bias instability, rate random
//!   walk and ramp. `C` is computed from the model (start: the `uncertainty` fit below;
//!   then [`GLS_ITERATIONS`] refits), never from the measured values, which would pull
//!   the fit below the data (Peelle's puzzle). Other estimators, and curves with more
//!   than [`MAX_GLS_POINTS`] points, are fitted with `uncertainty` ([`ModelFit::weighting`]
//!   says which was used).
//!   `uncertainty`: each point is weighted by the inverse variance of its estimate,
//!   `var(sigma^2) = 2 sigma^4 / edf`, with `sigma^2` taken from the model itself
//!   (iteratively reweighted: weighting by the measured value would favour points that
//!   scattered low and bias the fit downwards), the points taken as independent. The edf
//!   is the point's own when the curve carries one, else the white-noise approximation
//!   of NIST SP 1065 §5.2. `none` is ordinary least squares on the variances.
//! - **Counting model** ([`Quantization::Counting`], default, for counts input with a
//!   known counts-per-radian, [`FitOptions::counting`]): the quantization of a counter is
//!   its counting error, `a2 = q^2 / 4` (`Q = q / sqrt(12)`, q one count in deg; IEEE Std
//!   952-1997 Annex C), once the random angle motion over tau has randomized it. a2 is
//!   then held at that value rather than fitted, and the fit starts at
//!   `tau_w = `[`RANDOMIZED_COUNT_VAR`]` q^2 / a1`, the time the angle random walk needs
//!   to spread the phase over half a count rms (found from the data and the fitted a1,
//!   iteratively; docs/conventions.md §5: with plain counting the paper's gyro has `tau_w` = 775 s).
//!   Below `tau_w` the counting error of a steadily turning gyro is a deterministic
//!   pattern, not `q^2 / (4 tau^2)`, and no version of eq. 1 describes it. When the
//!   record does not reach far enough past `tau_w` to fit the terms there, a1 is
//!   reported **not resolved**, with a warning. A freely fitted a2 more than
//!   [`EXCESS_A2_Z`] standard errors above `q^2 / 4` (white angle noise besides the
//!   counting) makes the fit fit a2, with a warning; above [`SUGGESTIVE_A2_Z`] it warns.
//!   Why hold a2: a free a2 is a nuisance parameter strongly correlated with a1 at short
//!   tau; with white rate and white angle noise its Fisher information leaves a1 a
//!   variance of `3 x 2 a1^2 / N`, three times the Cramér–Rao bound of white rate noise
//!   alone (the Whittle information of `S(f) = s_y + 2 s_e (1 - cos 2 pi f)` at small
//!   `s_e`). Holding it at the known counting value brings the fit to the bound: measured
//!   `var(a1) = 1.03 x 2 a1^2 / N` in regime a of the calibration study, against 2.8 with
//!   a2 fitted (see the `calibration` example).
//! - **Non-negativity** (default on): every coefficient is a power and cannot be negative.
//!   The constrained problem is solved exactly by trying every subset of the requested
//!   terms (at most 2^5 = 32) and keeping the best feasible one: the NNLS optimum is the
//!   unconstrained optimum on its own support.
//! - **Standard errors** (default, `uncertainty = bootstrap`): a seeded parametric
//!   bootstrap of the whole estimator, simulating records of the fitted model (with the
//!   real counting readout when [`FitOptions::counting`] is given) and refitting them;
//!   this accounts for the correlation of the Allan points, the reweighting, the bound
//!   and the counting error, and is calibrated by the coverage study. See
//!   [`crate::uncertainty`] for the method, its sources and its size limit (above it
//!   the fit falls back to the least-squares errors below, with a warning).
//!   [`ModelFit::uncertainty`] says what was done.
//! - **Least-squares errors** (`uncertainty = independent`, and the fallback): for
//!   coefficients off the bound, from the covariance of the fit on the active terms,
//!   `(A^T C^-1 A)^-1` for GLS and `(A^T W A)^-1` for the `uncertainty` weighting, scaled
//!   by the reduced chi-squared when that exceeds 1 (and `s^2 (A^T A)^-1` for the
//!   unweighted fit); for a coefficient on the bound, its marginal standard error in the
//!   fit with every requested term. The GLS errors account for the correlation of the
//!   white-noise parts (measured coverage of the nominal 95 % a1 interval 94.5 % in
//!   regimes a and c of the calibration study); the `uncertainty` weighting takes the
//!   points as independent and its errors understate the scatter (80–85 %).
//! - **Resolved**: a coefficient is resolved when it is off the bound and its 95 % interval
//!   (±1.96 standard errors) excludes zero. Unresolved coefficients are reported with a
//!   warning, never silently.
//! - **Default tau range**: every point of the curve with `m <= N/8`, i.e. at least eight
//!   averaging windows of data (edf of roughly 10 or more); `tau_min_s`/`tau_max_s` narrow
//!   it.
//!
//! The code is split by concern: [`terms`] (the model's terms, their IEEE names and
//! units, [`NoiseModel`]), `lsq` (linear least squares, non-negativity), `gls` (the
//! covariance of the Allan points), `weighted` (the fit over one range), `counting`
//! (the counting model), [`warnings`].

pub mod adequacy;
mod counting;
pub mod extra;
mod gls;
pub mod lines;
mod lsq;
mod method;
pub mod range;
pub mod readings;
pub mod regions;
pub mod terms;
pub mod verdict;
pub mod warnings;
mod weighted;

pub use adequacy::{Adequacy, Reference, Verdict, ADEQUACY_LEVEL};
pub(crate) use counting::force_unresolved_a1;
pub(crate) use extra::judge_extras;
pub use extra::{ExtraTerm, MarkovFit, SinusoidFit};
pub(crate) use gls::{points_covariance, OtherEdf};
pub(crate) use lsq::judge;
pub use method::{
    BootstrapOptions, Counting, UncertaintyInfo, UncertaintyMethod, DEFAULT_MAX_WORK,
    DEFAULT_REPLICATES, DEFAULT_SEED, MIN_REPLICATES,
};
pub use range::RangeChoice;
pub use terms::{noise_terms, Markov, NoiseModel, Sinusoid, Term};
pub(crate) use verdict::settle_verdicts;
pub use verdict::{upper_95, OutlierEffect, TermVerdict};
pub use warnings::{FitWarning, ResidualRegion, Unresolved};

use crate::error::{Error, Result};
use crate::variance::{Curve, CurvePoint, Estimator};
use counting::{counting_step_deg, fit_counting};
use serde::{Deserialize, Serialize};
use std::str::FromStr;
use weighted::fit_on;
pub(crate) use weighted::{
    design as design_matrix, Nonlinear, MARKOV_COL, MARKOV_DLN_COL, SINE_COL, SINE_DLN_COL,
};

/// Two-sided 95 % normal quantile, for the "resolved" test.
pub const RESOLVED_Z: f64 = 1.959_963_984_540_054;

/// Default upper limit of the fit range: m <= N / DEFAULT_MAX_M_FRACTION.
pub const DEFAULT_MAX_M_FRACTION: usize = 8;

/// Iterations of reweighting for the `uncertainty` weighting.
pub(crate) const REWEIGHT_ITERATIONS: usize = 6;

/// Iterations of the generalized least squares (covariance from the fit, refit), after
/// the reweighted fit has given the starting coefficients.
pub const GLS_ITERATIONS: usize = 4;

/// The counting error of a counts readout is white once the white rate noise over tau
/// has a variance of at least this many counts squared (0.5 count rms): the phase
/// increment's characteristic function at one count, which measures how far the
/// counting error is from uniform and independent (`q^2 / (4 tau^2)`), is then
/// `exp(-2 pi^2 * 0.25) = 0.007`. From `tau = RANDOMIZED_COUNT_VAR q^2 / a1`.
///
/// Chosen by the calibration study (regime b1, plain counting on the paper's gyro, 100
/// runs, seed 5): at 0.25 the 95 % a1 interval covers 93 %, bootstrap se / spread
/// 0.99, a1 spread 1.4e-8 deg^2/h; the stricter 0.5 (5e-5, fit from 1550 s) loses an
/// octave of the fit range: spread 3.3e-8, se / spread 0.66 (coverage 100 %).
pub const RANDOMIZED_COUNT_VAR: f64 = 0.25;

/// Steps of moving the start of the fit range with the fitted a1 (counting model).
pub(crate) const COUNTING_RANGE_STEPS: usize = 4;

/// A freely fitted a2 this many standard errors above the counting value `q^2 / 4`
/// means the data carry more white angle noise than the counting step explains: a2 is
/// then fitted.
pub const EXCESS_A2_Z: f64 = 8.0;

/// Above this many standard errors (and up to [`EXCESS_A2_Z`]) the fit keeps a2 at the
/// counting value and warns.
pub const SUGGESTIVE_A2_Z: f64 = 4.0;

/// Most points the generalized least squares handles: the covariance is n x n and every
/// bootstrap replicate refits it; octave and decade grids have about 20 points, a log
/// grid of 20 per decade over six decades 120. Denser grids (`all`) are fitted with the
/// `uncertainty` weighting, with a warning.
pub const MAX_GLS_POINTS: usize = 128;

/// Weighting of the fit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum Weighting {
    /// Ordinary least squares.
    None,
    /// Inverse variance of each point's estimate, the points taken as independent.
    Uncertainty,
    /// Generalized least squares with the working covariance of the overlapping Allan
    /// variance points ([`crate::covariance`]): exact for white rate and white angle
    /// noise, the edf-based diagonal for the other terms. Overlapping Allan variance
    /// only; other estimators are fitted with `Uncertainty` (and the fit says so in
    /// [`ModelFit::weighting`]). The default.
    #[default]
    Gls,
}

impl Weighting {
    /// The name on the command line and in JSON.
    pub fn name(self) -> &'static str {
        match self {
            Weighting::None => "none",
            Weighting::Uncertainty => "uncertainty",
            Weighting::Gls => "gls",
        }
    }

    /// A short description for reports.
    pub fn description(self) -> &'static str {
        match self {
            Weighting::None => "none (ordinary least squares)",
            Weighting::Uncertainty => "by each point's uncertainty",
            Weighting::Gls => {
                "by the covariance of the Allan variance points (generalized least squares)"
            }
        }
    }
}

impl FromStr for Weighting {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "none" => Ok(Weighting::None),
            "uncertainty" => Ok(Weighting::Uncertainty),
            "gls" => Ok(Weighting::Gls),
            _ => Err(Error::invalid(
                crate::error::Param::Weighting,
                s,
                "weightings are none, uncertainty and gls",
            )),
        }
    }
}

/// Which terms to fit: any of the five power-law terms of eq. 1, at most one
/// exponentially correlated (first-order Gauss–Markov) term and at most one sinusoid
/// ([`extra`]: one of each is what a single bump or a single periodic disturbance
/// needs, and every further nonlinear parameter multiplies the profile's cost).
///
/// Parsed from a comma list of `a0`..`a4`, `markov` and `sine`; `auto` is the default
/// set, all five power-law terms plus the automatic model choice of `extra::choose`
/// (a Markov and/or sinusoidal term added when the adequacy test rejects eq. 1). An
/// explicit list fits exactly the terms it names.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct TermSet {
    /// a0..a4.
    pub power: [bool; 5],
    /// One exponentially correlated term (IEEE Std 952-1997 Annex C.6).
    #[serde(default)]
    pub markov: bool,
    /// One sinusoidal term (IEEE Std 952-1997 Annex C.7).
    #[serde(default)]
    pub sinusoid: bool,
    /// Add the Markov and sinusoidal terms when the data need them (`extra::choose`).
    #[serde(default)]
    pub auto: bool,
}

impl Default for TermSet {
    /// All five power-law terms, with the automatic choice of the extra terms.
    fn default() -> Self {
        TermSet {
            power: [true; 5],
            markov: false,
            sinusoid: false,
            auto: true,
        }
    }
}

impl TermSet {
    /// Exactly the power-law terms `power`, nothing added.
    pub fn power_law(power: [bool; 5]) -> TermSet {
        TermSet {
            power,
            markov: false,
            sinusoid: false,
            auto: false,
        }
    }

    /// Whether `term` is fitted.
    pub fn has(&self, term: Term) -> bool {
        self.power[term.index()]
    }

    /// Whether any Markov or sinusoidal term is fitted.
    pub fn has_extra(&self) -> bool {
        self.markov || self.sinusoid
    }

    /// The number of parameters requested: one per power-law term, two (amplitude and
    /// time or frequency) per extra term.
    pub fn n_parameters(&self) -> usize {
        self.power.iter().filter(|&&t| t).count()
            + 2 * usize::from(self.markov)
            + 2 * usize::from(self.sinusoid)
    }

    /// The names of the terms, as parsed (`a0,a1,markov`).
    pub fn names(&self) -> Vec<&'static str> {
        let mut v: Vec<&'static str> = Term::ALL
            .iter()
            .filter(|t| self.has(**t))
            .map(|t| t.coefficient_name())
            .collect();
        if self.markov {
            v.push(ExtraTerm::Markov.name());
        }
        if self.sinusoid {
            v.push(ExtraTerm::Sinusoid.name());
        }
        v
    }
}

impl FromStr for TermSet {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        if s.trim() == "auto" {
            return Ok(TermSet::default());
        }
        let mut set = TermSet::power_law([false; 5]);
        for part in s.split(',') {
            let p = part.trim();
            if p == ExtraTerm::Markov.name() {
                set.markov = true;
                continue;
            }
            if p == ExtraTerm::Sinusoid.name() {
                set.sinusoid = true;
                continue;
            }
            let i = Term::ALL
                .iter()
                .position(|t| t.coefficient_name() == p)
                .ok_or_else(|| {
                    Error::invalid(
                        crate::error::Param::Terms,
                        s,
                        "give auto or a comma list of a0, a1, a2, a3, a4, markov, sine (at most one of each)",
                    )
                })?;
            set.power[i] = true;
        }
        Ok(set)
    }
}

/// Options of [`crate::fit::fit`].
#[derive(Debug, Clone, PartialEq, Default)]
pub struct FitOptions {
    /// Weighting.
    pub weighting: Weighting,
    /// Constrain coefficients to be non-negative.
    pub nonneg: bool,
    /// Terms to fit.
    pub terms: TermSet,
    /// Smallest tau used, s.
    pub tau_min_s: Option<f64>,
    /// Largest tau used, s.
    pub tau_max_s: Option<f64>,
    /// How the standard errors are obtained (default: the parametric bootstrap of
    /// [`crate::uncertainty`]).
    pub uncertainty: UncertaintyMethod,
    /// Replicates, seed and size limit of the bootstrap.
    pub bootstrap: BootstrapOptions,
    /// The counting readout of the input, when it was read from counts: the bootstrap
    /// then simulates the real counting error instead of white phase noise, and (with
    /// [`Quantization::Counting`]) the quantization term is taken from it.
    pub counting: Option<Counting>,
    /// How the quantization term a2 is obtained when the counting readout is known.
    pub quantization: Quantization,
    /// How the fit range is chosen (default: automatically, [`range`]).
    pub range: RangeChoice,
    /// The record's spectral lines ([`crate::psd::record_lines`], filled by
    /// [`crate::analysis::run`]): with the automatic range, the Allan variance of the
    /// lines above the fitted band is subtracted from the points before the fit
    /// ([`lines`]).
    pub spectral_lines: Option<crate::psd::RecordLines>,
}

/// How the quantization coefficient a2 is obtained.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum Quantization {
    /// From the counting step, when the input was counts with a known counts-per-radian
    /// ([`FitOptions::counting`]) and a1 and a2 are among the terms (the default): a2 is held at
    /// the counting error `q^2 / 4` (`Q = q / sqrt(12)`, IEEE Std 952-1997 Annex C; one
    /// count `q` in deg) and the fit starts where that error is white, at
    /// [`RANDOMIZED_COUNT_VAR`]` q^2 / a1` (see the module docs). Falls back to
    /// fitting a2, with a warning, when the data carry more white angle noise than the
    /// counting explains. Without a counting readout a2 is fitted.
    #[default]
    Counting,
    /// Fitted like the other coefficients.
    Fit,
}

impl Quantization {
    /// The name on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Quantization::Counting => "counting",
            Quantization::Fit => "fit",
        }
    }
}

impl FromStr for Quantization {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "counting" => Ok(Quantization::Counting),
            "fit" => Ok(Quantization::Fit),
            _ => Err(Error::invalid(
                crate::error::Param::Quantization,
                s,
                "use counting (a2 from the counting step of a counts input) or fit",
            )),
        }
    }
}

/// What the counting model of [`Quantization::Counting`] did.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CountingModel {
    /// One count, deg.
    pub count_deg: f64,
    /// The counting error's a2, `q^2 / 4`, deg^2.
    pub a2_deg2: f64,
    /// Whether a2 was held at it (false: the data needed a larger, fitted a2).
    pub a2_fixed: bool,
    /// The averaging time from which the counting error is white,
    /// [`RANDOMIZED_COUNT_VAR`]` q^2 / a1`, s (`None` when a1 is not resolved at all).
    pub white_from_tau_s: Option<f64>,
    /// Whether the record reaches far enough past it for a1 to be fitted there; when
    /// not, a1 is reported unresolved.
    pub resolvable: bool,
}

impl FitOptions {
    /// The defaults: uncertainty weighting, non-negative, all five terms, default range,
    /// bootstrap standard errors ([`crate::uncertainty::DEFAULT_REPLICATES`] replicates).
    pub fn new() -> Self {
        FitOptions {
            nonneg: true,
            ..Default::default()
        }
    }
}

/// One fitted coefficient.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Coefficient {
    /// The value in docs/conventions.md §5's unit (`None` when the term was not fitted).
    pub value: Option<f64>,
    /// Its standard error.
    pub stderr: Option<f64>,
    /// Resolved by the data: off the bound and its 95 % interval excludes zero.
    pub resolved: bool,
    /// Held at the non-negativity bound (zero).
    pub at_bound: bool,
    /// Not fitted but held at a known value (a2 at the counting error of a counts
    /// readout, see [`Quantization::Counting`]); its standard error is zero.
    #[serde(default)]
    pub fixed: bool,
}

/// A noise term derived from a coefficient, with its standard error.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct NoiseTerm {
    /// The value.
    pub value: Option<f64>,
    /// Its standard error (delta method; for a zero coefficient, the term its
    /// one-standard-error value implies).
    pub stderr: Option<f64>,
}

/// The IEEE noise terms (docs/conventions.md §5 table).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct NoiseTerms {
    /// N = sqrt(a1), deg/sqrt(h).
    pub arw_deg_per_sqrt_h: NoiseTerm,
    /// B = sqrt(a0 pi / (2 ln 2)), deg/h.
    pub bias_instability_deg_per_h: NoiseTerm,
    /// Q = sqrt(a2 / 3), deg.
    pub quantization_deg: NoiseTerm,
    /// K = sqrt(3 a3), deg/h/sqrt(h).
    pub rate_random_walk_deg_per_h_per_sqrt_h: NoiseTerm,
    /// R = sqrt(2 a4), deg/h^2.
    pub rate_ramp_deg_per_h2: NoiseTerm,
}

/// The result of [`crate::fit::fit`] and [`fit_least_squares`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ModelFit {
    /// a0..a4.
    pub coefficients: [Coefficient; 5],
    /// The noise terms.
    pub terms: NoiseTerms,
    /// The tau range of the points used, s.
    pub tau_range_s: (f64, f64),
    /// Number of points used.
    pub n_points: usize,
    /// Weighting used.
    pub weighting: Weighting,
    /// Whether the non-negativity constraint was applied.
    pub nonneg: bool,
    /// Weighted residual sum of squares over the degrees of freedom (weighted fits:
    /// the reduced chi-squared; about 1 when the model fits within the uncertainties).
    pub reduced_chi2: f64,
    /// Covariance of a0..a4 (rows/columns of terms not fitted are zero).
    pub covariance: [[f64; 5]; 5],
    /// How the standard errors and covariance were obtained.
    pub uncertainty: UncertaintyInfo,
    /// The counting model, when a2 was taken from the counting step.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub counting: Option<CountingModel>,
    /// The test of whether the model describes the Allan points (overlapping Allan
    /// variance only; `None` for other estimators or without a degree of freedom).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub adequacy: Option<Adequacy>,
    /// The exponentially correlated term, when one was fitted ([`extra`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub markov: Option<MarkovFit>,
    /// The sinusoidal term, when one was fitted ([`extra`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sinusoid: Option<SinusoidFit>,
    /// Whether the record is stationary and where its warm-up ends
    /// ([`crate::davar::stationarity`]); set by the front end that holds the series
    /// (`fit --json`'s `stationarity`), `None` from the fit alone.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stationarity: Option<crate::davar::Stationarity>,
    /// Warnings (unresolved terms, poor fit, bootstrap skipped); `Display` gives the text.
    pub warnings: Vec<FitWarning>,
    /// The model-free datasheet readings of the whole curve (IEEE Std 952-1997 Annex C
    /// slope method, [`readings`]), filled by [`crate::fit::fit`].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub readings: Option<readings::Readings>,
    /// How far the record's outliers move each fitted IEEE term (the fit of the record
    /// as recorded against the fit with them replaced), filled by
    /// [`crate::fit::apply_outliers`] under [`crate::outliers::OutlierPolicy::Flag`]
    /// when the record holds outliers; empty otherwise.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub outlier_effect: Vec<OutlierEffect>,
    /// For each term whose 95 % interval includes zero because the record is too short:
    /// the record length, s, at which a fit of the fitted model would resolve it
    /// ([`crate::plan::resolving_record_s`], a lower bound), filled by
    /// [`crate::fit::fit`]; `None` for the others.
    #[serde(default)]
    pub resolving_record_s: [Option<f64>; 5],
}

impl ModelFit {
    /// The IEEE terms as the fit reports them, in [`Term::IEEE_ORDER`] ([`Self::terms`]:
    /// N is the white level at tau >> T_c when a filter-like Markov term carries part of
    /// it).
    pub fn ieee_terms(&self) -> [(Term, NoiseTerm); 5] {
        Term::IEEE_ORDER.map(|t| (t, self.terms.get(t)))
    }

    /// The model the test planner takes from this fit ([`crate::plan`]): the
    /// coefficients of eq. 1, a term not fitted or below zero at zero (the planner plans
    /// the power-law terms only, so no Markov or sinusoidal term).
    pub fn planning_model(&self) -> NoiseModel {
        NoiseModel::from_coefficients(self.coefficients.map(|c| c.value.unwrap_or(0.0).max(0.0)))
    }

    /// The model variance at `tau_s` seconds, (deg/h)^2.
    pub fn predict(&self, tau_s: f64) -> f64 {
        self.model().avar(tau_s)
    }

    /// The fitted noise model (terms not fitted are zero), with its Markov and
    /// sinusoidal terms.
    pub fn model(&self) -> NoiseModel {
        self.model_with_extras()
    }

    /// Whether N (`terms.arw_deg_per_sqrt_h`) is resolved. N is `sqrt(a1)`, so a1's
    /// verdict, except where a sensor-filter Markov term carries part of the white level
    /// (`MarkovFit::filter`): then N is the total `sqrt(a1 + (q_c T_c)^2)` and is resolved
    /// when its 95 % interval excludes zero (a1 alone may sit at its bound), never under
    /// a rejected model or when the outliers move it.
    pub fn arw_resolved(&self) -> bool {
        if self.markov.is_none_or(|k| !k.filter) {
            return self.coefficients[1].resolved;
        }
        // Moved by the outliers (crate::fit::apply_outliers judges N itself).
        let flagged = self.warnings.iter().any(|w| {
            matches!(
                w,
                FitWarning::Unresolved {
                    term: Term::AngleRandomWalk,
                    why: Unresolved::Outliers,
                }
            )
        });
        let adequate = !flagged && self.adequacy.is_none_or(|a| a.verdict != Verdict::Rejected);
        let n = self.terms.arw_deg_per_sqrt_h;
        adequate
            && match (n.value, n.stderr) {
                // N^2 = a1 + w excludes zero: N^2 > z se(N^2) = z 2 N se(N).
                (Some(v), Some(se)) => v > 0.0 && v * v > RESOLVED_Z * 2.0 * v * se,
                _ => false,
            }
    }

    /// Whether the IEEE term `term` (`terms`) is resolved: its one verdict
    /// ([`ModelFit::verdict`]), which its coefficient shares.
    pub fn term_resolved(&self, term: Term) -> bool {
        self.verdict(term).is_resolved()
    }

    /// The nonlinear parameters of its extra terms.
    pub(crate) fn nonlinear(&self) -> Nonlinear {
        Nonlinear {
            t_c_s: self.markov.map(|k| k.t_c_s),
            f_hz: self.sinusoid.map(|s| s.f_hz),
        }
    }

    fn model_with_extras(&self) -> NoiseModel {
        let mut m =
            NoiseModel::from_coefficients(self.coefficients.map(|c| c.value.unwrap_or(0.0)));
        if let Some(k) = self.markov.filter(|k| k.q_c_deg_per_h_per_sqrt_h > 0.0) {
            m.markov.push(k.term());
        }
        if let Some(s) = self.sinusoid.filter(|s| s.amplitude_deg_per_h > 0.0) {
            m.sinusoids.push(s.term());
        }
        m
    }

    /// a1 in the paper's unit, 1e-8 deg^2/h, with its standard error.
    pub fn a1_paper_units(&self) -> (f64, f64) {
        let c = self.coefficients[1];
        (
            c.value.unwrap_or(0.0) / crate::units::A1_PAPER_UNIT_DEG2_PER_H,
            c.stderr.unwrap_or(f64::NAN) / crate::units::A1_PAPER_UNIT_DEG2_PER_H,
        )
    }
}

/// The edf of a curve point: its own, or the white-noise approximation of its estimator.
pub fn point_edf(curve: &Curve, p: &CurvePoint) -> f64 {
    if let Some(e) = p.edf {
        return e;
    }
    let m = p.m as f64;
    match curve.estimator {
        Estimator::Oavar => {
            // NIST SP 1065 §5.2, simple approximation for white FM (N phase points).
            let n = curve.n_samples as f64 + 1.0;
            ((3.0 * (n - 1.0) / (2.0 * m) - 2.0 * (n - 2.0) / n) * 4.0 * m * m
                / (4.0 * m * m + 5.0))
                .max(1.0)
        }
        Estimator::Classical => (p.n_terms as f64 - 1.0).max(1.0),
        _ => (p.n_terms as f64).max(1.0),
    }
}
/// Fits eq. 1 to `curve` with the least-squares standard errors (no bootstrap; the fit
/// with calibrated errors is [`crate::fit::fit`]): with the counting model when it
/// applies, else a plain fit of the requested terms. `opts.uncertainty` is not looked
/// at.
///
/// # Errors
/// [`Error::InvalidParameter`] for an empty term set or a bad tau range,
/// [`Error::TooFewSamples`] when the range holds fewer points than terms,
/// [`Error::Numerical`] for a singular problem.
pub fn fit_least_squares(curve: &Curve, opts: &FitOptions) -> Result<ModelFit> {
    let mut f = fit_unjudged(curve, opts)?;
    apply_verdict(&mut f);
    Ok(f)
}

/// [`fit_least_squares`] before the adequacy verdict is applied to the coefficients
/// (the bootstrap simulates the model as fitted, and judges the verdict afterwards).
pub(crate) fn fit_unjudged(curve: &Curve, opts: &FitOptions) -> Result<ModelFit> {
    check_options(opts)?;
    extra::choose(curve, opts, &|c, o| range::choose(c, o, &fit_one_range))
}

/// The fit over the range of `opts` (no automatic choice).
fn fit_one_range(curve: &Curve, opts: &FitOptions) -> Result<ModelFit> {
    match counting_step_deg(curve, opts) {
        Some(q) => fit_counting(curve, opts, q),
        None => fit_on(curve, opts, None, opts.tau_min_s),
    }
}

/// A rejected model resolves nothing: every coefficient is marked unresolved and a
/// warning says where the residuals sit; then each coefficient takes its term's verdict
/// ([`settle_verdicts`]). Idempotent.
pub(crate) fn apply_verdict(f: &mut ModelFit) {
    f.warnings
        .retain(|w| !matches!(w, FitWarning::ModelRejected { .. }));
    let Some(a) = f.adequacy.filter(|a| a.verdict == Verdict::Rejected) else {
        settle_verdicts(f);
        return;
    };
    for c in f.coefficients.iter_mut() {
        c.resolved = false;
    }
    if let Some(k) = f.markov.as_mut() {
        k.resolved = false;
    }
    if let Some(s) = f.sinusoid.as_mut() {
        s.resolved = false;
    }
    f.warnings.push(FitWarning::ModelRejected {
        statistic: a.statistic,
        dof: a.dof,
        p_value: a.p_value,
        region: a.region,
    });
    settle_verdicts(f);
}

pub(crate) fn check_options(opts: &FitOptions) -> Result<()> {
    if opts.terms.n_parameters() == 0 {
        return Err(Error::invalid(
            crate::error::Param::Terms,
            "",
            "at least one term is needed",
        ));
    }
    for (name, v) in [
        (crate::error::Param::TauMin, opts.tau_min_s),
        (crate::error::Param::TauMax, opts.tau_max_s),
    ] {
        if let Some(t) = v {
            if !(t.is_finite() && t > 0.0) {
                return Err(Error::invalid(
                    name,
                    t,
                    "must be a positive number of seconds",
                ));
            }
        }
    }
    if let (Some(lo), Some(hi)) = (opts.tau_min_s, opts.tau_max_s) {
        if lo > hi {
            return Err(Error::invalid(
                crate::error::Param::TauMin,
                lo,
                &format!("larger than the largest tau, {hi} s"),
            ));
        }
    }
    Ok(())
}

/// The points of `curve` in the fit range `[tau_min, tau_max or m <= N/8]`.
pub(crate) fn fit_points<'a>(
    curve: &'a Curve,
    opts: &FitOptions,
    tau_min: Option<f64>,
) -> Vec<&'a CurvePoint> {
    let max_m = (curve.n_samples / DEFAULT_MAX_M_FRACTION).max(1);
    curve
        .points
        .iter()
        .filter(|p| p.variance.is_finite() && p.variance > 0.0)
        .filter(|p| tau_min.is_none_or(|t| p.tau_s >= t * (1.0 - crate::prec::TAU_MATCH_REL)))
        .filter(|p| match opts.tau_max_s {
            Some(t) => p.tau_s <= t * (1.0 + crate::prec::TAU_MATCH_REL),
            None => p.m <= max_m,
        })
        .collect()
}

#[cfg(test)]
mod tests;
#[cfg(test)]
mod tests_adequacy;
#[cfg(test)]
mod tests_extra;
#[cfg(test)]
mod tests_regions;
#[cfg(test)]
mod tests_verdict;
