//! The covariance of the overlapping Allan variance points under a noise model, for the
//! generalized least squares and the adequacy test. One function,
//! [`points_covariance`], of the model and the points: the exact white-FM + white-PM
//! covariance of [`crate::covariance`] plus the edf-based diagonal of the other terms.

use super::{point_edf, NoiseModel, Term};
use crate::confidence::{edf, EdfKind};
use crate::covariance::{oavar_cov_white, WhiteLevels};
use crate::variance::{Curve, CurvePoint};
use nalgebra::DMatrix;

/// Seconds per hour, for tau in the model.
const S_PER_H: f64 = crate::units::S_PER_H;

/// Floor of a point's working variance, as a fraction of its edf-based variance at the
/// measured value.
const GLS_FLOOR: f64 = 1e-6;

/// The Greenhall & Riley (2003) edf of the overlapping Allan variance at each fitted
/// point for flicker FM (the a0 term) and random walk FM (the a3 and a4 terms).
pub(crate) struct OtherEdf {
    flicker: Vec<f64>,
    random_walk: Vec<f64>,
}

impl OtherEdf {
    pub(crate) fn new(curve: &Curve, pts: &[&CurvePoint]) -> OtherEdf {
        let kind = EdfKind::Allan { overlapping: true };
        let of = |alpha: i32| -> Vec<f64> {
            pts.iter()
                .map(|p| {
                    edf(kind, alpha, p.m, curve.n_samples)
                        .unwrap_or_else(|| point_edf(curve, p))
                        .max(1.0)
                })
                .collect()
        };
        OtherEdf {
            flicker: of(-1),
            random_walk: of(-2),
        }
    }
}

/// The working covariance of the Allan variance points `pts` of `curve` under `model`
/// (negative coefficients count as zero): the exact white-FM + white-PM covariance of
/// [`crate::covariance`] plus the edf-based diagonal of the other terms, with a floor
/// of [`GLS_FLOOR`] times each point's edf-based variance at its measured value.
pub(crate) fn points_covariance(
    model: &NoiseModel,
    curve: &Curve,
    pts: &[&CurvePoint],
    oc: &OtherEdf,
) -> DMatrix<f64> {
    let n = pts.len();
    let coef = |t: Term| -> f64 { model.coefficient(t).max(0.0) };
    let tau0_h = curve.tau0_s / S_PER_H;
    let levels = WhiteLevels {
        rate: coef(Term::AngleRandomWalk) / tau0_h,
        angle: coef(Term::Quantization) / (3.0 * tau0_h * tau0_h),
    };
    let mut c = DMatrix::zeros(n, n);
    for i in 0..n {
        for k in 0..=i {
            let v = oavar_cov_white(pts[i].m, pts[i].n_terms, pts[k].m, pts[k].n_terms, levels);
            c[(i, k)] = v;
            c[(k, i)] = v;
        }
    }
    for i in 0..n {
        let t = pts[i].tau_s / S_PER_H;
        let white = coef(Term::AngleRandomWalk) / t + coef(Term::Quantization) / (t * t);
        let flicker = coef(Term::BiasInstability);
        let mut walk = coef(Term::RateRandomWalk) * t + coef(Term::RateRamp) * t * t;
        // A Markov term is a rate random walk at tau << T_c and white rate noise at
        // tau >> T_c (IEEE Std 952-1997 Annex C.6); on this diagonal it takes the
        // random-walk edf below T_c and the white-noise edf of the point above (its
        // correlation between points is left out of the working covariance; the
        // analytic errors use its exact covariance, crate::covariance). A sinusoid
        // takes the flicker edf, the smallest of the others at long tau: its estimate
        // varies with the phase and the noise it beats with, never less.
        let mut markov_white = 0.0;
        for m in &model.markov {
            let v = m.avar(pts[i].tau_s);
            if pts[i].tau_s < m.t_c_s {
                walk += v;
            } else {
                markov_white += v;
            }
        }
        let sine: f64 = model.sinusoids.iter().map(|s| s.avar(pts[i].tau_s)).sum();
        let flicker = flicker + sine;
        let other = flicker + walk + markov_white;
        let mut d = 0.0;
        if other > 0.0 {
            // o^2 / edf_o with the kinds weighted by their share of o.
            let o2_over_edf = other
                * (flicker / oc.flicker[i]
                    + walk / oc.random_walk[i]
                    + markov_white / point_edf(curve, pts[i]));
            let edf_o = other * other / o2_over_edf;
            d = 2.0 * o2_over_edf;
            if white > 0.0 && c[(i, i)] > 0.0 {
                let edf_w = 2.0 * white * white / c[(i, i)];
                d += 4.0 * white * other / (edf_w * edf_o).sqrt();
            }
        }
        // A floor from the measured value keeps the matrix positive definite where
        // the model is zero.
        let y = pts[i].variance;
        let floor = GLS_FLOOR * 2.0 * y * y / point_edf(curve, pts[i]);
        c[(i, i)] = (c[(i, i)] + d).max(floor);
    }
    c
}
