//! One verdict per physical term (issue 22, item 5): the coefficient `a_k` of eq. 1 and
//! its IEEE term (N, B, Q, K, R) are one physical noise term, so they carry one
//! [`TermVerdict`], computed in one place ([`ModelFit::verdict`]) and written back into
//! [`super::Coefficient::resolved`] by `settle_verdicts`, so that the coefficient and
//! the term can never disagree. An unresolved term carries its 95 % upper bound
//! ([`upper_95`]).

use super::warnings::{FitWarning, Unresolved};
use super::{ModelFit, NoiseTerm, Term, Verdict, RESOLVED_Z};
use serde::{Deserialize, Serialize};

/// The verdict on one physical term, with its reason: one lowercase word in JSON
/// (`terms.*.verdict`, `coefficients.*.verdict`) and CSV (docs/fit.md lists them).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TermVerdict {
    /// Off the bound, its 95 % interval excludes zero, the model is adequate and the
    /// outliers (if any) do not move it beyond its error.
    Resolved,
    /// Its 95 % interval (±1.96 standard errors) includes zero.
    Zero,
    /// Held at the non-negativity bound (zero): the data show none of it.
    Bound,
    /// The adequacy test rejects the model, so its value is not that of a model that
    /// describes the data; or the model is adequate only without a tau region, and that
    /// region determines the term ([`super::regions`]).
    Rejected,
    /// The record's outliers move it beyond its error ([`crate::fit::apply_outliers`]).
    Outliers,
    /// a1 of a counts readout whose record does not reach far enough past the time from
    /// which the counting error is white ([`FitWarning::CountingA1Unresolved`]).
    Counting,
    /// Not fitted but held at a known value (a2 at the counting error).
    Fixed,
    /// Not in the fitted term set.
    Unfitted,
}

impl TermVerdict {
    /// The word of JSON and CSV.
    pub fn name(self) -> &'static str {
        match self {
            TermVerdict::Resolved => "resolved",
            TermVerdict::Zero => "zero",
            TermVerdict::Bound => "bound",
            TermVerdict::Rejected => "rejected",
            TermVerdict::Outliers => "outliers",
            TermVerdict::Counting => "counting",
            TermVerdict::Fixed => "fixed",
            TermVerdict::Unfitted => "unfitted",
        }
    }

    /// Whether the term is resolved.
    pub fn is_resolved(self) -> bool {
        self == TermVerdict::Resolved
    }

    /// Whether the term was fitted and is not resolved (the terms that carry an upper
    /// bound).
    pub fn is_unresolved(self) -> bool {
        !matches!(
            self,
            TermVerdict::Resolved | TermVerdict::Fixed | TermVerdict::Unfitted
        )
    }
}

/// The 95 % upper bound of a non-negative quantity `value` with standard error
/// `stderr`: `value + 1.96 stderr`, never below zero; `None` without a standard error.
/// In the quantity's own unit (it is linear, so any unit scale commutes with it). The
/// one function every front end uses: the fit's `upper_95` (JSON, CSV, table) and the
/// Kalibr yaml's bound of an unresolved term.
///
/// For an IEEE term at zero its standard error is the term its coefficient's
/// one-standard-error value implies ([`super::NoiseTerm::stderr`]), so the bound is
/// `1.96 f(se(a))`, above the transformed coefficient bound `f(1.96 se(a))` for the
/// square-root terms: on the safe side for a bound a filter or a requirement is set by.
pub fn upper_95(value: f64, stderr: Option<f64>) -> Option<f64> {
    let s = stderr.filter(|s| s.is_finite())?;
    Some((value + RESOLVED_Z * s).max(0.0))
}

impl NoiseTerm {
    /// Its 95 % upper bound ([`upper_95`]).
    pub fn upper_95(&self) -> Option<f64> {
        upper_95(self.value?, self.stderr)
    }
}

impl ModelFit {
    /// The verdict on `term` (coefficient and IEEE term alike).
    ///
    /// Resolved is the coefficient's judgement, and for N with a filter-like Markov term
    /// ([`super::MarkovFit::filter`]) that of the white level at `tau >> T_c`
    /// ([`ModelFit::arw_resolved`]). The reason of an unresolved term is the first that
    /// holds of: outliers, model rejected, counting readout, at the bound, interval
    /// includes zero (the first ones make the value itself untrustworthy; the last two
    /// say the data do not show the term).
    pub fn verdict(&self, term: Term) -> TermVerdict {
        let c = self.coefficients[term.index()];
        if c.value.is_none() {
            return TermVerdict::Unfitted;
        }
        if c.fixed {
            return TermVerdict::Fixed;
        }
        if self.arw_or_coefficient_resolved(term) {
            return TermVerdict::Resolved;
        }
        let has = |why: fn(&Unresolved) -> bool| {
            self.warnings.iter().any(|w| match w {
                FitWarning::Unresolved { term: t, why: y } => *t == term && why(y),
                _ => false,
            })
        };
        if has(|y| matches!(y, Unresolved::Outliers)) {
            return TermVerdict::Outliers;
        }
        if self
            .adequacy
            .is_some_and(|a| a.verdict == Verdict::Rejected)
            || has(|y| matches!(y, Unresolved::RegionRejected))
        {
            return TermVerdict::Rejected;
        }
        if term == Term::AngleRandomWalk
            && self
                .warnings
                .iter()
                .any(|w| matches!(w, FitWarning::CountingA1Unresolved { .. }))
        {
            return TermVerdict::Counting;
        }
        if c.at_bound {
            return TermVerdict::Bound;
        }
        TermVerdict::Zero
    }

    /// Whether the coefficient (for N with a filter Markov term: the white level) is
    /// resolved, before [`settle_verdicts`] has made the two one.
    fn arw_or_coefficient_resolved(&self, term: Term) -> bool {
        match term {
            Term::AngleRandomWalk => self.arw_resolved(),
            t => self.coefficients[t.index()].resolved,
        }
    }

    /// The 95 % upper bound of the IEEE term `term` when it is fitted and not resolved
    /// (`None` otherwise, or without a standard error), in its IEEE unit.
    pub fn upper_95(&self, term: Term) -> Option<f64> {
        if !self.verdict(term).is_unresolved() {
            return None;
        }
        self.terms.get(term).upper_95()
    }
}

/// Writes each term's verdict into its coefficient's `resolved` (the one place where a
/// coefficient and its IEEE term are made to agree): with a filter-like Markov term a1
/// shares the white level with it, and its verdict is that of the white level N. A
/// coefficient made resolved that way loses its `Unresolved` warning; one made
/// unresolved gains one. Idempotent.
pub(crate) fn settle_verdicts(f: &mut ModelFit) {
    for term in Term::ALL {
        let v = f.verdict(term);
        let c = &mut f.coefficients[term.index()];
        if c.value.is_none() || c.fixed || c.resolved == v.is_resolved() {
            continue;
        }
        c.resolved = v.is_resolved();
        if c.resolved {
            f.warnings
                .retain(|w| !matches!(w, FitWarning::Unresolved { term: t, .. } if *t == term));
        } else if !f
            .warnings
            .iter()
            .any(|w| matches!(w, FitWarning::Unresolved { term: t, .. } if *t == term))
        {
            let why = match v {
                TermVerdict::Outliers => Unresolved::Outliers,
                TermVerdict::Rejected => Unresolved::ModelRejected,
                TermVerdict::Bound => Unresolved::AtBound,
                _ => Unresolved::IntervalIncludesZero {
                    value: c.value.unwrap_or(0.0),
                    stderr: c.stderr.unwrap_or(f64::NAN),
                },
            };
            f.warnings.push(FitWarning::Unresolved { term, why });
        }
    }
}

/// How far the record's outliers move one IEEE term (issue 22, item 2): the fit of the
/// record as recorded against the fit of the record with them replaced by the line
/// between their neighbours ([`crate::outliers::remove`]), in the term's IEEE unit.
///
/// The rule: the term is **moved** when `|recorded - cleaned| > tolerance`, with
/// `tolerance = sqrt(se_recorded^2 + se_cleaned^2)`, the two fits' standard errors
/// combined (one standard deviation of the difference of two independent estimates).
/// A shift within it is below the term's own stated uncertainty: the recorded value,
/// whose 95 % interval then holds the cleaned one, is the answer. A term without a
/// standard error in either fit counts as moved (its shift cannot be judged).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct OutlierEffect {
    /// The IEEE term.
    pub term: Term,
    /// Its value in the fit of the record as recorded.
    pub value_recorded: f64,
    /// Its value in the fit with the outliers replaced (`None`: not fitted there).
    pub value_cleaned: Option<f64>,
    /// `value_recorded - value_cleaned`: how far the outliers move it.
    pub shift: Option<f64>,
    /// The combined standard error the shift is judged against (`None`: unknown).
    pub tolerance: Option<f64>,
    /// Moved beyond its error: not resolved, verdict [`TermVerdict::Outliers`].
    pub moved: bool,
}

impl OutlierEffect {
    /// The effect on `term` of `recorded` (the fit of the record as it is) against
    /// `cleaned` (the fit with the outliers replaced); `None` when `recorded` did not fit
    /// the term or held it at a known value.
    pub fn of(term: Term, recorded: &ModelFit, cleaned: &ModelFit) -> Option<OutlierEffect> {
        let c = recorded.coefficients[term.index()];
        if c.fixed {
            return None;
        }
        let r = recorded.terms.get(term);
        let k = cleaned.terms.get(term);
        let value_recorded = r.value?;
        let shift = k.value.map(|v| value_recorded - v);
        let tolerance = match (r.stderr, k.stderr) {
            (Some(a), Some(b)) if a.is_finite() && b.is_finite() => Some(a.hypot(b)),
            _ => None,
        };
        let moved = match (shift, tolerance) {
            (Some(d), Some(t)) => d.abs() > t,
            _ => true,
        };
        Some(OutlierEffect {
            term,
            value_recorded,
            value_cleaned: k.value,
            shift,
            tolerance,
            moved,
        })
    }
}
