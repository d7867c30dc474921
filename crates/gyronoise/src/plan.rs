//! The test planner (docs/plan.md): how long a record must be for the noise-model fit
//! to resolve each term of eq. 1 to a requested relative error at a confidence.
//!
//! At a model (the fitted one, or datasheet values) and a record of `N` samples, the
//! overlapping Allan points on the fit's grid (octave factors up to `N / 8`,
//! [`crate::model::DEFAULT_MAX_M_FRACTION`]) have the exact covariance `C` of
//! [`crate::covariance::oavar_covariance`] — the one the fit's analytic errors use
//! ([`crate::uncertainty::analytic`]). The fit of the model's terms `A` weighted by
//! `C^-1` (the fit's GLS in the limit its working covariance reaches) has the
//! coefficient covariance `V = (A^T C^-1 A)^-1` (Gauss–Markov theorem; Kariya & Kurata,
//! *Generalized Least Squares*, 2004, §2.3), so the relative standard error of a
//! coefficient is `sqrt(V_jj) / a_j` and that of its IEEE term (a square root of the
//! coefficient, IEEE Std 952-1997 Table C.1) half of it (delta method). A term is
//! resolved to relative error `E` at confidence `C` when `z se / term <= E`,
//! `z = Phi^-1((1 + C) / 2)`. The record length is the smallest `N` that reaches it,
//! found by doubling then bisection in `N`.
//!
//! For white rate noise alone the bound is `var(a1) >= 2 a1^2 / N` (docs/plan.md), so the
//! relative error of N falls no faster than `1 / sqrt(2 N)`: the test `white_noise_bound` holds the
//! planner to it. Longer-tau terms (B, K) need records many times the tau where they
//! dominate.

use crate::covariance::{oavar_covariance, PointSpec};
use crate::error::{Error, Param, Result};
use crate::model::{NoiseModel, Term, DEFAULT_MAX_M_FRACTION};
use crate::uncertainty::analytic::components;
use crate::units::S_PER_H;
use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};
use statrs::distribution::{ContinuousCDF, Normal};

/// Fewest samples the planner considers (an octave grid of 4 points).
pub const MIN_PLAN_SAMPLES: usize = 64;
/// Longest record the planner looks for, samples (above it the term is "not
/// reachable": 2^40 samples is 35 000 years at 1 ms).
pub const MAX_PLAN_SAMPLES: usize = 1 << 40;
/// A term's share of the model's Allan variance that puts a tau in its range.
pub const TAU_RANGE_SHARE: f64 = 0.25;
/// Relative precision of the bisection in `N`.
const BISECT_REL: f64 = 0.01;

/// What to plan for.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanRequest {
    /// The model (coefficients of eq. 1, rate in deg/h, tau in h): a term with a zero
    /// coefficient is not fitted and not planned.
    pub model: NoiseModel,
    /// Sample interval, s.
    pub tau0_s: f64,
    /// Requested relative error of each term (0.1 for 10 %).
    pub rel_error: f64,
    /// Confidence of the requested error (0.95).
    pub confidence: f64,
}

/// The plan for one term.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TermPlan {
    /// The term.
    pub term: Term,
    /// Its value (IEEE unit, [`Term::ieee_unit`]).
    pub value: f64,
    /// Record length needed, s (`None`: not within [`MAX_PLAN_SAMPLES`]).
    pub record_length_s: Option<f64>,
    /// Samples needed.
    pub n_samples: Option<usize>,
    /// The taus where the term makes at least [`TAU_RANGE_SHARE`] of the model's Allan
    /// variance, on the grid of the planned record (or the tau of its largest share when
    /// it never does), s.
    pub tau_range_s: Option<(f64, f64)>,
}

/// The plan.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Plan {
    /// Sample interval, s.
    pub tau0_s: f64,
    /// Requested relative error.
    pub rel_error: f64,
    /// Its confidence.
    pub confidence: f64,
    /// The normal quantile `z` of the confidence.
    pub z: f64,
    /// One entry per planned term, in [`Term::ALL`] order.
    pub terms: Vec<TermPlan>,
    /// Record length resolving every term, s (the longest of the terms').
    pub record_length_s: Option<f64>,
}

fn check(r: &PlanRequest) -> Result<()> {
    if !(r.tau0_s.is_finite() && r.tau0_s > 0.0) {
        return Err(Error::invalid(Param::Tau0, r.tau0_s, "must be positive"));
    }
    if !(r.rel_error.is_finite() && r.rel_error > 0.0 && r.rel_error < 1.0) {
        return Err(Error::invalid(
            Param::Named("rel_error"),
            r.rel_error,
            "the relative error must be between 0 and 1",
        ));
    }
    crate::confidence::check_confidence(r.confidence)?;
    if r.model
        .coefficients
        .iter()
        .any(|c| !(c.is_finite() && *c >= 0.0))
    {
        return Err(Error::invalid(
            Param::Named("model"),
            format!("{:?}", r.model.coefficients),
            "every coefficient must be finite and >= 0",
        ));
    }
    if r.model.coefficients.iter().all(|c| *c == 0.0) {
        return Err(Error::invalid(
            Param::Named("model"),
            "all zero",
            "give at least one noise term",
        ));
    }
    Ok(())
}

fn factors(n: usize) -> Vec<usize> {
    let top = n / DEFAULT_MAX_M_FRACTION;
    std::iter::successors(Some(1usize), |m| m.checked_mul(2))
        .take_while(|&m| m <= top)
        .collect()
}

/// The relative standard error of each IEEE term of `model` (zero coefficients: `None`)
/// from a record of `n_samples` at `tau0_s`, fitting exactly the model's non-zero terms.
///
/// # Errors
/// [`Error::TooFewSamples`] for fewer points than terms; [`Error::Numerical`] when the
/// points' covariance is not positive definite.
pub fn relative_errors(
    model: &NoiseModel,
    tau0_s: f64,
    n_samples: usize,
) -> Result<[Option<f64>; 5]> {
    let active: Vec<Term> = Term::ALL
        .into_iter()
        .filter(|t| model.coefficient(*t) > 0.0)
        .collect();
    let ms = factors(n_samples);
    if ms.len() <= active.len() {
        return Err(Error::TooFewSamples {
            what: "a plan's fit".into(),
            needed: (DEFAULT_MAX_M_FRACTION << (active.len() + 1)) as u64,
            have: n_samples as u64,
        });
    }
    let pts: Vec<PointSpec> = ms.iter().map(|&m| PointSpec { m }).collect();
    let c = oavar_covariance(n_samples, tau0_s, &pts, &components(model))?;
    // Columns scaled by the coefficient: V is then the relative covariance directly,
    // and the columns are of comparable size.
    let a = DMatrix::from_fn(ms.len(), active.len(), |i, j| {
        let t = active[j];
        t.avar(model.coefficient(t), ms[i] as f64 * tau0_s / S_PER_H)
    });
    let chol = c.clone().cholesky().ok_or_else(|| {
        Error::Numerical("the Allan points' covariance is not positive definite".into())
    })?;
    let b = chol
        .l()
        .solve_lower_triangular(&a)
        .ok_or_else(|| Error::Numerical("the Allan points' covariance is singular".into()))?;
    let info = b.transpose() * &b;
    let v = info.try_inverse().ok_or_else(|| {
        Error::Numerical("the model's terms cannot be told apart on this grid".into())
    })?;
    let mut out = [None; 5];
    for (j, t) in active.iter().enumerate() {
        out[t.index()] = Some(v[(j, j)].max(0.0).sqrt() / 2.0);
    }
    Ok(out)
}

fn tau_range(model: &NoiseModel, term: Term, tau0_s: f64, n: usize) -> Option<(f64, f64)> {
    let taus: Vec<f64> = factors(n).iter().map(|&m| m as f64 * tau0_s).collect();
    let share = |tau_s: f64| {
        let h = tau_s / S_PER_H;
        let total: f64 = Term::ALL
            .iter()
            .map(|t| t.avar(model.coefficient(*t), h))
            .sum();
        term.avar(model.coefficient(term), h) / total
    };
    let inside: Vec<f64> = taus
        .iter()
        .copied()
        .filter(|&t| share(t) >= TAU_RANGE_SHARE)
        .collect();
    match (inside.first(), inside.last()) {
        (Some(&a), Some(&b)) => Some((a, b)),
        _ => taus
            .iter()
            .copied()
            .max_by(|a, b| share(*a).total_cmp(&share(*b)))
            .map(|t| (t, t)),
    }
}

/// The record lengths that resolve each term of the request's model.
///
/// # Errors
/// [`Error::InvalidParameter`] for a non-positive tau0, a relative error or confidence
/// outside (0, 1), a negative coefficient or a model without terms; as
/// [`relative_errors`] otherwise.
///
/// # Examples
/// ```
/// use gyronoise::model::{NoiseModel, Term};
/// use gyronoise::plan::{plan, PlanRequest};
/// // White rate noise alone: N to 10 % at 95 % needs at least (1.96 / 0.1)^2 / 2 = 192
/// // samples (the bound; the Allan points reach it within a few tens of per cent).
/// let model = NoiseModel::from_ieee([0.0, 0.01, 0.0, 0.0, 0.0]);
/// let p = plan(&PlanRequest { model, tau0_s: 1.0, rel_error: 0.1, confidence: 0.95 }).unwrap();
/// let n = p.terms[0].n_samples.unwrap();
/// assert!(n >= 192 && n < 400, "{n}");
/// ```
pub fn plan(r: &PlanRequest) -> Result<Plan> {
    check(r)?;
    let z = Normal::standard().inverse_cdf(0.5 + r.confidence / 2.0);
    let mut terms = Vec::new();
    for term in Term::ALL {
        if r.model.coefficient(term) <= 0.0 {
            continue;
        }
        let n = samples_for(
            &r.model,
            r.tau0_s,
            term,
            (z, r.rel_error),
            (MIN_PLAN_SAMPLES, MAX_PLAN_SAMPLES),
        )?;
        terms.push(TermPlan {
            term,
            value: r.model.ieee(term),
            record_length_s: n.map(|n| n as f64 * r.tau0_s),
            n_samples: n,
            tau_range_s: n.and_then(|n| tau_range(&r.model, term, r.tau0_s, n)),
        });
    }
    let record_length_s = terms
        .iter()
        .map(|t| t.record_length_s)
        .try_fold(0.0f64, |acc, l| l.map(|l| acc.max(l)));
    Ok(Plan {
        tau0_s: r.tau0_s,
        rel_error: r.rel_error,
        confidence: r.confidence,
        z,
        terms,
        record_length_s,
    })
}

/// The fewest samples (within 1 %) at which the fit of `model` at `tau0_s` gives
/// `term` a relative error `z e <= rel_error`, searched from `from` samples up, `None`
/// beyond `max`: doubling, then bisection in `N`.
fn samples_for(
    model: &NoiseModel,
    tau0_s: f64,
    term: Term,
    (z, rel_error): (f64, f64),
    (from, max): (usize, usize),
) -> Result<Option<usize>> {
    let meets = |n: usize| -> Result<bool> {
        Ok(match relative_errors(model, tau0_s, n) {
            Ok(e) => e[term.index()].is_some_and(|e| z * e <= rel_error),
            Err(Error::TooFewSamples { .. }) => false,
            Err(e) => return Err(e),
        })
    };
    let mut lo = from / 2;
    let mut hi = from;
    while !meets(hi)? {
        lo = hi;
        hi *= 2;
        if hi > max {
            return Ok(None);
        }
    }
    while (hi - lo) as f64 > BISECT_REL * hi as f64 && hi - lo > 1 {
        let mid = lo + (hi - lo) / 2;
        if meets(mid)? {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    Ok(Some(hi))
}

/// The record length, s, at which a fit of `model` (at `tau0_s`) would resolve `term`:
/// its coefficient's 95 % interval excludes zero, `1.96 se(a) < a`, which is an IEEE
/// term's relative error `1.96 e <= 1/2` (the term is a square root of the
/// coefficient). `None` for a term the model does not hold or beyond
/// [`RESOLVING_REACH`] times `n_samples`, the record at hand, from which the search
/// starts. The planner fits only the model's non-zero terms, so where the fit also
/// carries terms at zero the length is a lower bound (issue 22, item 5).
///
/// # Errors
/// As [`plan`].
pub fn resolving_record_s(
    model: &NoiseModel,
    tau0_s: f64,
    n_samples: usize,
    term: Term,
) -> Result<Option<f64>> {
    if model.coefficient(term) <= 0.0 {
        return Ok(None);
    }
    let z = crate::model::RESOLVED_Z;
    let from = n_samples.max(MIN_PLAN_SAMPLES);
    let max = from.saturating_mul(RESOLVING_REACH).min(MAX_PLAN_SAMPLES);
    Ok(samples_for(model, tau0_s, term, (z, 0.5), (from, max))?.map(|n| n as f64 * tau0_s))
}

/// How many times longer than the record at hand [`resolving_record_s`] looks: a term
/// a thousand records would not resolve is not worth a number (and the search's cost
/// is bounded on every fit).
pub const RESOLVING_REACH: usize = 1024;

/// One record length of the error curve: its samples and each term's relative error
/// `z se / term` in [`Term::ALL`] order (`None`: the term is not in the model).
pub type ErrorRow = (usize, [Option<f64>; 5]);

/// Relative error (`z se / term`) of each term at each record length, for the figure of
/// relative error against record length: `(n_samples, [Option<f64>; 5])` rows at
/// `per_octave` lengths per octave from [`MIN_PLAN_SAMPLES`] to `max_samples`.
///
/// # Errors
/// As [`plan`].
pub fn error_curve(r: &PlanRequest, max_samples: usize, per_octave: u32) -> Result<Vec<ErrorRow>> {
    check(r)?;
    let z = Normal::standard().inverse_cdf(0.5 + r.confidence / 2.0);
    let steps = per_octave.max(1) as f64;
    let lengths: Vec<usize> = (0..)
        .map(|k| (MIN_PLAN_SAMPLES as f64 * 2f64.powf(k as f64 / steps)).round() as usize)
        .take_while(|&n| n <= max_samples.min(MAX_PLAN_SAMPLES))
        .collect();
    // Each length on its own (the covariance at one length does not help the next).
    use rayon::prelude::*;
    let rows: Vec<Result<Option<ErrorRow>>> = lengths
        .par_iter()
        .map(|&n| match relative_errors(&r.model, r.tau0_s, n) {
            Ok(e) => Ok(Some((n, e.map(|e| e.map(|e| z * e))))),
            Err(Error::TooFewSamples { .. }) => Ok(None),
            Err(e) => Err(e),
        })
        .collect();
    rows.into_iter().filter_map(Result::transpose).collect()
}

/// Lengths per octave of the plan's figure.
pub const FIGURE_PER_OCTAVE: u32 = 3;

/// The error curve the plan's figure draws ([`error_curve`] at
/// [`FIGURE_PER_OCTAVE`]): from [`MIN_PLAN_SAMPLES`] to four times the longest planned
/// record (every crossing of the requested line and a little beyond it), or to 2^30
/// samples when some term is not reached.
///
/// # Errors
/// As [`plan`].
pub fn figure_curve(r: &PlanRequest, p: &Plan) -> Result<Vec<ErrorRow>> {
    let longest = p
        .terms
        .iter()
        .map(|t| t.n_samples)
        .collect::<Option<Vec<_>>>();
    let max = match longest.and_then(|n| n.into_iter().max()) {
        Some(n) => n.saturating_mul(4).max(MIN_PLAN_SAMPLES * 64),
        None => 1 << 30,
    };
    error_curve(r, max, FIGURE_PER_OCTAVE)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// White rate noise alone: the covariance of the octave OAVAR points at the bound
    /// `var(a1) >= 2 a1^2 / N` (the ML bound of a white variance); the points' GLS reaches
    /// it within a few per cent on long records.
    #[test]
    fn white_noise_bound() {
        let model = NoiseModel::from_ieee([0.0, 0.01, 0.0, 0.0, 0.0]);
        for n in [1usize << 12, 1 << 16] {
            let e = relative_errors(&model, 1.0, n).unwrap()[1].unwrap();
            let bound = (2.0 / n as f64).sqrt() / 2.0;
            assert!(e >= bound * 0.999, "{e} below the bound {bound}");
            assert!(e < bound * 1.5, "{e} far above the bound {bound}");
        }
    }

    /// The figure's error curve meets the request from each planned length on and misses
    /// it at half of it; a term not in the model has no curve.
    #[test]
    fn figure_curve_crosses_the_request_at_the_planned_lengths() {
        let r = PlanRequest {
            model: NoiseModel::from_ieee([0.005, 0.01, 0.0, 0.001, 0.0]),
            tau0_s: 1.0,
            rel_error: 0.2,
            confidence: 0.95,
        };
        let p = plan(&r).unwrap();
        let rows = figure_curve(&r, &p).unwrap();
        assert!(rows.windows(2).all(|w| w[0].0 < w[1].0));
        let longest = p.terms.iter().filter_map(|t| t.n_samples).max().unwrap();
        assert!(rows.last().unwrap().0 >= 2 * longest);
        for t in &p.terms {
            let n = t.n_samples.unwrap();
            for (m, e) in &rows {
                let e = e[t.term.index()].unwrap();
                if *m >= n {
                    assert!(e <= 0.2 * (1.0 + 1e-9), "{:?} at {m}: {e}", t.term);
                } else if *m <= n / 2 {
                    assert!(e > 0.2, "{:?} at {m}: {e}", t.term);
                }
            }
        }
        assert!(rows
            .iter()
            .all(|(_, e)| e[Term::Quantization.index()].is_none()));
    }

    /// The plan's length meets the request and half of it does not.
    #[test]
    fn plan_meets_the_request_and_no_less() {
        let model = NoiseModel::from_ieee([0.005, 0.01, 0.0, 0.001, 0.0]);
        let r = PlanRequest {
            model: model.clone(),
            tau0_s: 1.0,
            rel_error: 0.2,
            confidence: 0.95,
        };
        let p = plan(&r).unwrap();
        assert_eq!(p.terms.len(), 3);
        for t in &p.terms {
            let n = t.n_samples.unwrap();
            let e = relative_errors(&model, 1.0, n).unwrap()[t.term.index()].unwrap();
            assert!(p.z * e <= 0.2, "{:?}", t);
            let e = relative_errors(&model, 1.0, n / 2).map(|e| e[t.term.index()].unwrap());
            if let Ok(e) = e {
                assert!(p.z * e > 0.2, "{:?}", t);
            }
            let (a, b) = t.tau_range_s.unwrap();
            assert!(a <= b);
        }
        // ARW is the easiest, bias instability and RRW need much longer.
        let len = |term: Term| {
            p.terms
                .iter()
                .find(|t| t.term == term)
                .unwrap()
                .n_samples
                .unwrap()
        };
        assert!(len(Term::AngleRandomWalk) * 10 < len(Term::BiasInstability));
        assert_eq!(
            p.record_length_s,
            Some(
                p.terms
                    .iter()
                    .map(|t| t.record_length_s.unwrap())
                    .fold(0.0, f64::max)
            )
        );
    }

    #[test]
    fn bad_requests_are_named() {
        let model = NoiseModel::from_ieee([0.0, 0.01, 0.0, 0.0, 0.0]);
        let r = |rel_error: f64, confidence: f64| PlanRequest {
            model: model.clone(),
            tau0_s: 1.0,
            rel_error,
            confidence,
        };
        assert!(plan(&r(0.0, 0.95))
            .unwrap_err()
            .to_string()
            .contains("rel_error"));
        assert!(plan(&r(0.1, 1.0))
            .unwrap_err()
            .to_string()
            .contains("confidence"));
        let zero = PlanRequest {
            model: NoiseModel::from_ieee([0.0; 5]),
            ..r(0.1, 0.95)
        };
        assert!(plan(&zero).is_err());
    }
}
