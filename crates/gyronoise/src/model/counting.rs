//! The counting model: a2 held at the counting error `q^2 / 4` of a counts readout and
//! the fit range started where that error is white (see the module docs of
//! [`crate::model`] and [`Quantization::Counting`]).

use super::warnings::FitWarning;
use super::weighted::fit_on;
use super::{
    fit_points, noise_terms, CountingModel, FitOptions, ModelFit, Quantization, Term,
    COUNTING_RANGE_STEPS, EXCESS_A2_Z, RANDOMIZED_COUNT_VAR, SUGGESTIVE_A2_Z,
};
use crate::error::Result;
use crate::variance::{Curve, Estimator};

/// Seconds per hour, for tau in the model.
const S_PER_H: f64 = crate::units::S_PER_H;

/// One count in deg when the counting model applies: counts input with a known
/// counts-per-radian, a curve in deg/h, an Allan-type estimator, a1 and a2 among the
/// terms and [`Quantization::Counting`].
pub(crate) fn counting_step_deg(curve: &Curve, opts: &FitOptions) -> Option<f64> {
    let k = opts.counting?;
    let applies = opts.quantization == Quantization::Counting
        && opts.terms.power[1]
        && opts.terms.power[2]
        && curve.unit == crate::units::SeriesUnit::DegPerHour
        && matches!(curve.estimator, Estimator::Oavar | Estimator::Avar)
        && k.counts_per_rad.is_finite()
        && k.counts_per_rad > 0.0;
    applies.then(|| crate::units::DEG_PER_RAD / k.counts_per_rad)
}

/// The averaging time (s) from which the counting error of step `q_deg` is white for
/// white rate noise `a1` (deg^2/h).
fn white_counting_tau_s(q_deg: f64, a1: f64) -> f64 {
    RANDOMIZED_COUNT_VAR * q_deg * q_deg / a1 * S_PER_H
}

/// The fit with a2 held at the counting error (see [`Quantization::Counting`]).
pub(crate) fn fit_counting(curve: &Curve, opts: &FitOptions, q: f64) -> Result<ModelFit> {
    let a2 = q * q / 4.0;
    // Where to start: the first point whose measured angle scatter shows the
    // randomizing noise, `tau^2 sigma^2 >= (RANDOMIZED_COUNT_VAR + 1/4) q^2` (white rate
    // noise gives `a1 tau + q^2 / 4` there once the counting error is white; a counting
    // error that is not yet white contributes at most `q^2 / 2` on average over a
    // steadily turning phase, so this start is at least half-way to the white range). Each fit's a1 then moves the start up to
    // `RANDOMIZED_COUNT_VAR q^2 / a1` until the range is consistent with its own a1.
    let all = fit_points(curve, opts, opts.tau_min_s);
    let threshold = (RANDOMIZED_COUNT_VAR + 0.25) * q * q;
    let first = all.iter().find(|p| {
        let t = p.tau_s / S_PER_H;
        t * t * p.variance >= threshold
    });
    let mut start = match (first, opts.tau_min_s) {
        (Some(p), Some(u)) => Some(p.tau_s.max(u)),
        (Some(p), None) => Some(p.tau_s),
        (None, _) => None,
    };
    let mut white_from = None;
    let mut fitted: Option<ModelFit> = None;
    let free = (0..5).filter(|&j| j != 2 && opts.terms.power[j]).count();
    for _ in 0..COUNTING_RANGE_STEPS {
        let Some(t) = start else {
            break;
        };
        let tau_min = (t > curve.tau0_s * (1.0 + crate::prec::TAU_MATCH_REL)).then_some(t);
        if fit_points(curve, opts, tau_min).len() <= free {
            fitted = None;
            break;
        }
        let f = fit_on(curve, opts, Some(a2), tau_min)?;
        let a1 = f.coefficients[1].value.unwrap_or(0.0);
        if a1.is_nan() || a1 <= 0.0 {
            white_from = None;
            fitted = None;
            break;
        }
        let tw = white_counting_tau_s(q, a1);
        white_from = Some(tw);
        fitted = Some(f);
        if tw <= t * (1.0 + crate::prec::TAU_MATCH_REL) {
            break;
        }
        start = Some(tw);
    }
    // Not consistent after the last step: the range is still too early.
    if let (Some(t), Some(tw)) = (start, white_from) {
        if tw > t * (1.0 + crate::prec::TAU_MATCH_REL) {
            fitted = None;
        }
    }
    let start = start.unwrap_or(0.0);
    let info = |a2_fixed: bool, resolvable: bool| CountingModel {
        count_deg: q,
        a2_deg2: a2,
        a2_fixed,
        white_from_tau_s: white_from,
        resolvable,
    };
    let Some(mut f) = fitted else {
        // The record does not reach past the time the counting error needs to become
        // white (or a1 is zero): fit a2 freely over the whole range for the other terms,
        // and say that a1 cannot be resolved.
        let mut f = fit_on(curve, opts, None, opts.tau_min_s)?;
        let m = info(false, false);
        force_unresolved_a1(&mut f, &m);
        f.counting = Some(m);
        return Ok(f);
    };
    // More white angle noise than counting explains (another readout error): fit a2
    // when the evidence is decisive, warn when it is only suggestive. The thresholds
    // are far out because the counting error just past the white range is not quite
    // Gaussian white noise: in the calibration study (regime b1, plain counting) the
    // free a2 exceeds the counting value by more than 5 of its standard errors in 1 %
    // of the runs, by 6.5 at most in 200.
    let tau_min = (start > curve.tau0_s * (1.0 + crate::prec::TAU_MATCH_REL)).then_some(start);
    let mut note = None;
    if let Ok(g) = fit_on(curve, opts, None, tau_min) {
        let c = g.coefficients[2];
        if let (Some(v), Some(se)) = (c.value, c.stderr) {
            let z = if c.at_bound || se <= 0.0 {
                0.0
            } else {
                (v - a2) / se
            };
            let warning = |fitted: bool| FitWarning::ExcessAngleNoise {
                a2: v,
                stderr: se,
                z,
                counting_a2: a2,
                count_deg: q,
                fitted,
            };
            if z > EXCESS_A2_Z {
                let mut g = g;
                g.warnings.push(warning(true));
                g.counting = Some(info(false, true));
                return Ok(g);
            }
            if z > SUGGESTIVE_A2_Z {
                note = Some(warning(false));
            }
        }
    }
    f.warnings.extend(note);
    f.counting = Some(info(true, true));
    if let Some(t) = tau_min {
        if opts
            .tau_min_s
            .is_none_or(|u| t > u * (1.0 + crate::prec::TAU_MATCH_REL))
        {
            f.warnings.push(FitWarning::CountingRangeStart {
                tau_s: t,
                count_deg: q,
                randomized_count_var: RANDOMIZED_COUNT_VAR,
            });
        }
    }
    Ok(f)
}

/// Marks a1 unresolved because the record is too short for the counting model.
pub(crate) fn force_unresolved_a1(f: &mut ModelFit, m: &CountingModel) {
    if f.coefficients[1].value.is_none() {
        return;
    }
    f.coefficients[1].resolved = false;
    f.terms = noise_terms(&f.coefficients);
    f.warnings.retain(|w| {
        !matches!(
            w,
            FitWarning::Unresolved {
                term: Term::AngleRandomWalk,
                ..
            } | FitWarning::CountingA1Unresolved { .. }
        )
    });
    f.warnings.push(FitWarning::CountingA1Unresolved {
        count_deg: m.count_deg,
        white_from_tau_s: m.white_from_tau_s,
    });
}
