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

use crate::prec::GLS_FLOOR;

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
    // A Markov term at tau >> T_c is white rate noise of level (q_c T_c)^2 (IEEE Std
    // 952-1997 Annex C.6), as strongly correlated between the points as a1 is. Point i
    // is given the white-equivalent level `L_i = sigma_M^2(tau_i) tau_i` of its Markov
    // Allan variance (-> (q_c T_c)^2 at tau >> T_c, -> q_c^2 tau^2 / 3 at tau << T_c),
    // and the white covariance is `D K D`, `D = diag(a1 + L_i)`, `K` the unit white-FM
    // covariance (exact at tau >> T_c, where the two are one white process; below T_c
    // an approximation with the white-noise correlation; the analytic errors use the
    // Markov term's exact covariance, crate::covariance).
    let markov_level: Vec<f64> = pts
        .iter()
        .map(|p| {
            let t = p.tau_s / S_PER_H;
            model
                .markov
                .iter()
                .map(|m| m.avar(p.tau_s) * t)
                .sum::<f64>()
        })
        .collect();
    let any_markov = markov_level.iter().any(|&g| g > 0.0);
    let unit = WhiteLevels {
        rate: 1.0 / tau0_h,
        angle: 0.0,
    };
    let a1 = coef(Term::AngleRandomWalk);
    let mut c = DMatrix::zeros(n, n);
    for i in 0..n {
        for k in 0..=i {
            let (mi, ni, mk, nk) = (pts[i].m, pts[i].n_terms, pts[k].m, pts[k].n_terms);
            let mut v = oavar_cov_white(mi, ni, mk, nk, levels);
            if any_markov {
                let kik = oavar_cov_white(mi, ni, mk, nk, unit);
                let (di, dk) = (a1 + markov_level[i], a1 + markov_level[k]);
                v += (di * dk - a1 * a1) * kik;
            }
            c[(i, k)] = v;
            c[(k, i)] = v;
        }
    }
    for i in 0..n {
        let t = pts[i].tau_s / S_PER_H;
        // The Markov term is in the white covariance above, at its own level per point.
        let white = coef(Term::AngleRandomWalk) / t
            + coef(Term::Quantization) / (t * t)
            + markov_level[i] / t;
        // A sinusoid takes the flicker edf, the smallest of the others at long tau: its
        // estimate varies with the phase and the noise it beats with, never less.
        let sine: f64 = model.sinusoids.iter().map(|s| s.avar(pts[i].tau_s)).sum();
        let flicker = coef(Term::BiasInstability) + sine;
        let walk = coef(Term::RateRandomWalk) * t + coef(Term::RateRamp) * t * t;
        let other = flicker + walk;
        let mut d = 0.0;
        if other > 0.0 {
            // o^2 / edf_o with the kinds weighted by their share of o.
            let o2_over_edf = other * (flicker / oc.flicker[i] + walk / oc.random_walk[i]);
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
