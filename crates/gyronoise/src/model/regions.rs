//! Each term judged on the taus where it carries the curve (issue 22, item 1).
//!
//! A rejection of eq. 1 that sits in one tau region (a periodic disturbance's plateau,
//! a correlated bump, a sensor filter's band) says the model does not describe the
//! data *there*; it says nothing against the terms the other taus determine. So, when
//! the adequacy test rejects the fit over its whole range and no added term
//! (`extra::choose`) or shorter start (`range::choose`) makes it
//! adequate, the runs of neighbouring Allan points the model fails are left out, one
//! at a time, by backward elimination (a disturbance lifts an octave or more of the
//! curve together, so the unit left out is a run of points, not one):
//!
//! 1. fit the points left (least-squares errors, the term set of the rejected fit) and
//!    test it; if the chi-squared test accepts (p >= [`super::ADEQUACY_LEVEL`]), stop;
//! 2. else, of every run of up to [`MAX_RUN`] neighbouring points left, leave out the
//!    one without which the rest fit best (the chi-squared statistic compared across
//!    degrees of freedom by its Wilson-Hilferty normal equivalent), and go on while
//!    [`MIN_DOF`] degrees of freedom remain.
//!
//! The fit over the remaining points (with the calibrated errors and its own adequacy
//! test) must then be adequate, else the rejection stands and nothing is resolved.
//!
//! **The discrepancy in the error.** Leaving the region out changes each coefficient
//! from its value under the rejected fit, `a_full`, to `a_kept`. That shift is what the
//! region's disturbance does to the coefficient when it is not modelled, an effect whose
//! size is known but which the kept fit does not correct for: following the GUM's
//! treatment of a known effect left uncorrected (JCGM 100:2008, F.2.4.5), it is
//! counted in the uncertainty, `se' = sqrt(se_kept^2 + (a_kept - a_full)^2)`. A term the
//! region did not touch keeps its error; a term the region determines (B where the
//! plateau is the floor) moves by about its own size and is no longer resolved: verdict
//! `rejected` ([`super::warnings::Unresolved::RegionRejected`]), with its upper bound
//! from the inflated error. What was left out and the rejected test over the whole
//! range are reported ([`FitWarning::RegionsLeftOut`], `fit --json`'s `excluded_regions`).

use super::adequacy::{Adequacy, Verdict};
use super::warnings::{FitWarning, Unresolved};
use super::{
    fit_least_squares, fit_points, FitOptions, ModelFit, RangeChoice, Term, UncertaintyMethod,
    RESOLVED_Z,
};
use crate::error::Result;
use crate::variance::{Curve, CurvePoint};
use serde::{Deserialize, Serialize};

/// The longest run of neighbouring points left out in one step (two octaves and a
/// point: a periodic disturbance's plateau spans about that; longer runs are left out
/// in several steps).
pub const MAX_RUN: usize = 3;

/// The degrees of freedom the points left must keep for the adequacy test: fewer
/// points leave a test that cannot reject. Terms the points left do not determine take
/// errors that say so (and are not resolved).
pub const MIN_DOF: usize = 3;

/// One tau region left out of the fit.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TauRegion {
    /// Its first tau, s.
    pub tau_from_s: f64,
    /// Its last tau, s.
    pub tau_to_s: f64,
    /// Its points.
    pub n_points: usize,
    /// Whether the data lie above the model there (else below).
    pub data_above: bool,
}

/// How far leaving the regions out moved one coefficient.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RegionShift {
    /// The term.
    pub term: Term,
    /// Its value in the rejected fit over the whole range (coefficient unit).
    pub value_full: f64,
    /// Its value in the fit without the regions.
    pub value_kept: f64,
    /// The standard error of the fit without the regions, before the shift was added.
    pub stderr_kept: f64,
}

/// The regions a rejected fit left out (issue 22, item 1; see the module).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RegionExclusion {
    /// The regions, in tau order.
    pub regions: Vec<TauRegion>,
    /// The adequacy test over the whole range, which rejected the model.
    pub full: Adequacy,
    /// The coefficients' shifts, whose size is in their errors.
    pub shifts: Vec<RegionShift>,
}

/// The fit of `curve` without the tau regions where the model is rejected, or `None`
/// where that does not apply (an adequate fit, a fixed range, or no region whose
/// removal makes the model adequate). `full` is the calibrated fit over the whole range
/// and `fit_calibrated` the fit with calibrated errors that made it.
pub(crate) fn leave_out_rejected(
    curve: &Curve,
    opts: &FitOptions,
    full: &ModelFit,
    fit_calibrated: &dyn Fn(&Curve, &FitOptions) -> Result<ModelFit>,
) -> Option<ModelFit> {
    let full_test = full.adequacy.filter(|a| a.verdict == Verdict::Rejected)?;
    if opts.range != RangeChoice::Auto {
        return None;
    }
    // The term set of the rejected fit, fixed: the regions are judged against the model
    // that was fitted, not a new choice of terms on each subset.
    let mut o = opts.clone();
    o.terms.markov = full.markov.is_some();
    o.terms.sinusoid = full.sinusoid.is_some();
    o.terms.auto = false;
    o.range = RangeChoice::Full;
    let quick = FitOptions {
        uncertainty: UncertaintyMethod::Independent,
        ..o.clone()
    };
    let pts0 = fit_points(curve, opts, opts.tau_min_s);
    let n0 = pts0.len();
    let min_kept = o.terms.n_parameters() + MIN_DOF;
    // Which of the points `pts0` are kept.
    let mut keep = vec![true; n0];
    let subset = |keep: &[bool]| Curve {
        points: pts0
            .iter()
            .zip(keep)
            .filter(|(_, k)| **k)
            .map(|(p, _)| (*p).clone())
            .collect(),
        ..curve.clone()
    };
    let fit_kept = |keep: &[bool]| -> Option<(ModelFit, Adequacy)> {
        let f = fit_least_squares(&subset(keep), &quick).ok()?;
        let a = f.adequacy?;
        Some((f, a))
    };
    // The quick fit of the points left once it is adequate.
    let adequate = loop {
        let (f, a) = fit_kept(&keep)?;
        if a.verdict == Verdict::Adequate {
            break f;
        }
        let n_kept = keep.iter().filter(|k| **k).count();
        // Backward elimination: of every run of up to MAX_RUN neighbouring kept points,
        // leave out the one whose removal makes the rest fit best (chi-squared compared
        // across degrees of freedom by its normal equivalent).
        let mut best: Option<(f64, Vec<bool>)> = None;
        let idx: Vec<usize> = (0..n0).filter(|&i| keep[i]).collect();
        for len in 1..=MAX_RUN {
            if n_kept < min_kept + len {
                break;
            }
            for w in idx.windows(len) {
                let mut k = keep.clone();
                for &i in w {
                    k[i] = false;
                }
                let Some((_, t)) = fit_kept(&k) else { continue };
                let z = chi2_normal_equivalent(t.statistic, t.dof);
                if best.as_ref().is_none_or(|(b, _)| z < *b) {
                    best = Some((z, k));
                }
            }
        }
        keep = best?.1;
    };
    let regions = runs_left_out(&pts0, &keep, &adequate);
    if regions.is_empty() {
        return None;
    }
    let mut g = fit_calibrated(&subset(&keep), &o).ok()?;
    if g.adequacy.is_none_or(|a| a.verdict != Verdict::Adequate) {
        return None;
    }
    let mut shifts = Vec::new();
    for term in Term::ALL {
        let j = term.index();
        let (c, c_full) = (g.coefficients[j], full.coefficients[j]);
        let (Some(v), Some(v_full), Some(se)) = (c.value, c_full.value, c.stderr) else {
            continue;
        };
        if c.fixed {
            continue;
        }
        let shift = v - v_full;
        let se_new = se.hypot(shift);
        shifts.push(RegionShift {
            term,
            value_full: v_full,
            value_kept: v,
            stderr_kept: se,
        });
        if se > 0.0 && se_new > se {
            // Scale the row and column, so that the correlations stay.
            let k = se_new / se;
            for i in 0..5 {
                g.covariance[i][j] *= k;
                g.covariance[j][i] *= k;
            }
        }
        let cj = &mut g.coefficients[j];
        cj.stderr = Some(se_new);
        if cj.resolved && v <= RESOLVED_Z * se_new {
            cj.resolved = false;
            g.warnings
                .retain(|w| !matches!(w, FitWarning::Unresolved { term: t, .. } if *t == term));
            g.warnings.push(FitWarning::Unresolved {
                term,
                why: Unresolved::RegionRejected,
            });
        }
    }
    g.terms = super::terms::noise_terms(&g.coefficients);
    if g.markov.is_some() || g.sinusoid.is_some() {
        super::extra::judge_extras(&mut g);
    }
    let exclusion = RegionExclusion {
        regions,
        full: full_test,
        shifts,
    };
    g.warnings
        .insert(0, FitWarning::RegionsLeftOut { exclusion });
    super::verdict::settle_verdicts(&mut g);
    Some(g)
}

/// The normal equivalent of a chi-squared statistic `x` on `k` degrees of freedom
/// (Wilson & Hilferty 1931): monotone in the p-value for one `k`, and comparable across
/// `k` where the p-values themselves underflow to zero.
fn chi2_normal_equivalent(x: f64, k: usize) -> f64 {
    let k = k.max(1) as f64;
    let v = 2.0 / (9.0 * k);
    ((x / k).cbrt() - (1.0 - v)) / v.sqrt()
}

/// The runs of points of `pts` that `keep` leaves out, as tau regions, with the side of
/// the model `f` (fitted to the kept points) the data lie on.
fn runs_left_out(pts: &[&CurvePoint], keep: &[bool], f: &ModelFit) -> Vec<TauRegion> {
    let mut out: Vec<TauRegion> = Vec::new();
    let mut i = 0;
    while i < pts.len() {
        if keep[i] {
            i += 1;
            continue;
        }
        let lo = i;
        while i < pts.len() && !keep[i] {
            i += 1;
        }
        let run = &pts[lo..i];
        let above = run
            .iter()
            .filter(|p| p.variance > f.predict(p.tau_s))
            .count();
        out.push(TauRegion {
            tau_from_s: run[0].tau_s,
            tau_to_s: run[run.len() - 1].tau_s,
            n_points: run.len(),
            data_above: 2 * above >= run.len(),
        });
    }
    out
}
