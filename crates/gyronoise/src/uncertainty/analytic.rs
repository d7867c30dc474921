//! Standard errors of the fitted coefficients from the **analytic covariance of the
//! Allan points at the fitted model**, with no record simulated: the fast path of
//! [`crate::fit::fit`] (`--uncertainty analytic`, and the default above the bootstrap's
//! work limit).
//!
//! The fit is a linear estimator of the points `y` for its final weight matrix `W`
//! (GLS: the inverse working covariance of [`crate::model`]; `uncertainty`: the
//! diagonal edf weights; `none`: the identity): `a_hat = (A^T W A)^-1 A^T W y` on the
//! active terms `A`. With `C` the covariance of `y` under the fitted model, its
//! covariance is the sandwich (White, Econometrica 48(4), 1980; Kariya & Kurata,
//! *Generalized Least Squares*, 2004, §2.3)
//!
//! `V = (A^T W A)^-1 A^T W C W A (A^T W A)^-1`,
//!
//! which is `(A^T C^-1 A)^-1`, the Fisher information bound of the points, when
//! `W = C^-1`. `C` is [`crate::covariance::oavar_covariance`] of every term of the fitted
//! [`crate::model::NoiseModel`]: white rate (a1), white angle (a2, which includes the
//! counting error `q^2 / 4` of a counts readout held by the counting model: the fit
//! starts where that error is white), flicker (a0), rate random walk (a3), ramp (a4),
//! and any Gauss–Markov and sinusoidal terms. The working covariance of the fit has the
//! exact white part but only an edf-based diagonal for the other terms; the sandwich
//! corrects exactly that.
//!
//! A coefficient held at the non-negativity bound gets its marginal error in the
//! sandwich with every requested term, as the least-squares errors do. When the data
//! scatter about the model more than `C` allows — `r^T C^-1 r` above the 95th
//! percentile of chi-squared with `n - p` degrees of freedom (the same rule the
//! bootstrap uses for its replicates' statistic) — the covariance is multiplied by
//! `r^T C^-1 r / (n - p)`, recorded as [`UncertaintyInfo::chi2_inflation`].
//!
//! What it does not capture, and the bootstrap does: the change of the active set from
//! record to record near the bound, the refit of the weights, and a counting error that
//! is not yet white. The test `analytic_errors_agree_with_the_bootstrap` compares both
//! on records where the bootstrap is affordable; the coverage study at 2^24 samples is
//! in `docs/calibration.md`.

use crate::covariance::{oavar_covariance, Component, PointSpec};
use crate::error::{Error, Result};
use crate::model::{
    design_matrix, fit_points, judge, judge_extras, noise_terms, point_edf, points_covariance,
    FitOptions, FitWarning, MarkovFit, ModelFit, NoiseModel, OtherEdf, SinusoidFit, Term,
    Weighting, MARKOV_COL, MARKOV_DLN_COL, SINE_COL, SINE_DLN_COL,
};
use crate::model::{UncertaintyInfo, UncertaintyMethod};
use crate::units::S_PER_H;
use crate::variance::{Curve, CurvePoint, Estimator};
use nalgebra::DMatrix;
use statrs::distribution::{ChiSquared, ContinuousCDF};

/// The analytic covariance of a fit's coefficients.
#[derive(Debug, Clone, PartialEq)]
pub struct Analytic {
    /// Covariance of a0..a4 on the active terms (zero rows for the others), including
    /// the lack-of-fit factor.
    pub covariance: [[f64; 5]; 5],
    /// Standard error of each requested coefficient (for one on the bound: its marginal
    /// error with every requested term); `None` for terms not fitted.
    pub stderr: [Option<f64>; 5],
    /// `r^T C^-1 r` of the data's residuals.
    pub chi2: f64,
    /// Its degrees of freedom, `n - p`.
    pub dof: usize,
    /// The lack-of-fit factor applied (1 when `chi2` is within the 95th percentile).
    pub chi2_inflation: f64,
    /// The variances of the extra terms' parameters (squared amplitudes, and the
    /// amplitude times `ln T_c`, `ln f_0`, see [`crate::model::extra`]), indexed from the
    /// Markov amplitude's column; `None` where not fitted.
    pub extra_variance: [Option<f64>; 4],
    /// The variance of `a1 + (q_c T_c)^2` (see [`crate::model::extra::MarkovFit`]).
    pub white_total_variance: Option<f64>,
}

/// The terms of `model` as covariance components, in the series' rate unit and seconds
/// (the coefficients of eq. 1 have tau in hours).
pub fn components(model: &NoiseModel) -> Vec<Component> {
    let c = |t: Term| model.coefficient(t).max(0.0);
    let h = S_PER_H;
    let mut v = vec![
        Component::Flicker {
            a0: c(Term::BiasInstability),
        },
        Component::White {
            a1: c(Term::AngleRandomWalk) * h,
        },
        Component::WhiteAngle {
            a2: c(Term::Quantization) * h * h,
        },
        Component::RandomWalk {
            a3: c(Term::RateRandomWalk) / h,
        },
        Component::Ramp {
            a4: c(Term::RateRamp) / (h * h),
        },
    ];
    for m in &model.markov {
        // q_c per sqrt(hour) to per sqrt(second).
        v.push(Component::Markov {
            q_c: m.q_c_deg_per_h_per_sqrt_h.abs() / h.sqrt(),
            t_c_s: m.t_c_s,
        });
    }
    for s in &model.sinusoids {
        v.push(Component::Sinusoid {
            amplitude: s.amplitude_deg_per_h,
            f_hz: s.f_hz,
        });
    }
    // A zero term adds nothing but still costs its lag sums.
    v.retain(|c| match *c {
        Component::Flicker { a0 } => a0 > 0.0,
        Component::White { a1 } => a1 > 0.0,
        Component::WhiteAngle { a2 } => a2 > 0.0,
        Component::RandomWalk { a3 } => a3 > 0.0,
        Component::Ramp { a4 } => a4 > 0.0,
        Component::Markov { q_c, .. } => q_c > 0.0,
        Component::Sinusoid { amplitude, .. } => amplitude != 0.0,
    });
    v
}

/// The points `fit` used.
fn used_points<'a>(curve: &'a Curve, opts: &FitOptions, fit: &ModelFit) -> Vec<&'a CurvePoint> {
    let hi = fit.tau_range_s.1 * (1.0 + crate::prec::TAU_MATCH_REL);
    fit_points(curve, opts, Some(fit.tau_range_s.0))
        .into_iter()
        .filter(|p| p.tau_s <= hi)
        .collect()
}

/// The fit's final weight matrix at its fitted model.
fn weights(
    curve: &Curve,
    fit: &ModelFit,
    model: &NoiseModel,
    pts: &[&CurvePoint],
) -> Result<DMatrix<f64>> {
    let n = pts.len();
    match fit.weighting {
        Weighting::None => Ok(DMatrix::identity(n, n)),
        Weighting::Uncertainty => Ok(DMatrix::from_fn(n, n, |i, k| {
            if i != k {
                return 0.0;
            }
            let m = model.avar(pts[i].tau_s);
            let v = if m > 0.0 { m } else { pts[i].variance };
            point_edf(curve, pts[i]) / (2.0 * v * v)
        })),
        Weighting::Gls => {
            let oc = OtherEdf::new(curve, pts);
            let c = points_covariance(model, curve, pts, &oc);
            c.cholesky()
                .map(|ch| ch.inverse())
                .ok_or_else(|| Error::Numerical("working covariance not positive definite".into()))
        }
    }
}

/// `(A^T W A)^-1 A^T W C W A (A^T W A)^-1` on the columns `set` of the design.
fn sandwich(
    design: &DMatrix<f64>,
    set: &[usize],
    w: &DMatrix<f64>,
    c: &DMatrix<f64>,
) -> Result<DMatrix<f64>> {
    let n = design.nrows();
    let a = DMatrix::from_fn(n, set.len(), |i, k| design[(i, set[k])]);
    let wa = w * &a;
    let h = a.transpose() * &wa;
    // Unit-diagonal scaling: the columns tau^p span many decades.
    let d: Vec<f64> = (0..set.len()).map(|k| h[(k, k)].max(0.0).sqrt()).collect();
    if d.iter().any(|&x| !(x > 0.0 && x.is_finite())) {
        return Err(Error::Numerical("a fitted term has no weight".into()));
    }
    let hs = DMatrix::from_fn(set.len(), set.len(), |i, k| h[(i, k)] / (d[i] * d[k]));
    let hinv = hs
        .cholesky()
        .ok_or_else(|| Error::Numerical("singular normal matrix".into()))?
        .inverse();
    let was = DMatrix::from_fn(n, set.len(), |i, k| wa[(i, k)] / d[k]);
    let b = was.transpose() * c * &was;
    let v = &hinv * b * &hinv;
    Ok(DMatrix::from_fn(set.len(), set.len(), |i, k| {
        v[(i, k)] / (d[i] * d[k])
    }))
}

/// The analytic covariance of the coefficients of `fit` (obtained from `curve` with
/// `opts` by [`crate::model::fit_least_squares`]); see the module docs.
///
/// # Errors
/// [`Error::InvalidParameter`] for an estimator other than the overlapping Allan
/// variance (the covariance is that estimator's), [`Error::Numerical`] when a matrix is
/// singular.
pub fn analytic_covariance(curve: &Curve, opts: &FitOptions, fit: &ModelFit) -> Result<Analytic> {
    if curve.estimator != Estimator::Oavar {
        return Err(Error::invalid(
            crate::error::Param::Uncertainty,
            "analytic",
            "the analytic covariance is that of the overlapping Allan variance",
        ));
    }
    let pts = used_points(curve, opts, fit);
    let n = pts.len();
    if n != fit.n_points || n == 0 {
        return Err(Error::Numerical(format!(
            "analytic covariance: {n} points in the fit range, the fit used {}",
            fit.n_points
        )));
    }
    let model = fit.model();
    let specs: Vec<PointSpec> = pts.iter().map(|p| PointSpec { m: p.m }).collect();
    let c = oavar_covariance(curve.n_samples, curve.tau0_s, &specs, &components(&model))?;
    let w = weights(curve, fit, &model, &pts)?;
    let design = design_matrix(&pts, fit.nonlinear());
    let free = |j: usize| fit.coefficients[j].value.is_some() && !fit.coefficients[j].fixed;
    let mut requested: Vec<usize> = (0..5).filter(|&j| free(j)).collect();
    let mut active: Vec<usize> = requested
        .iter()
        .copied()
        .filter(|&j| !fit.coefficients[j].at_bound)
        .collect();
    // The extra terms' amplitudes, and for an active one the derivative wrt its ln time
    // or frequency (the linearised nonlinear parameter).
    let mut derivatives = Vec::new();
    for (present, at_bound, amp, dln) in [
        (
            fit.markov.is_some(),
            fit.markov.is_some_and(|k| k.at_bound),
            MARKOV_COL,
            MARKOV_DLN_COL,
        ),
        (
            fit.sinusoid.is_some(),
            fit.sinusoid.is_some_and(|s| s.at_bound),
            SINE_COL,
            SINE_DLN_COL,
        ),
    ] {
        if present {
            requested.push(amp);
            if !at_bound {
                active.push(amp);
                derivatives.push(dln);
            }
        }
    }

    // Lack of fit against the model's own covariance.
    let r = DMatrix::from_fn(n, 1, |i, _| pts[i].variance - model.avar(pts[i].tau_s));
    let chi2 = match c.clone().cholesky() {
        Some(ch) => (r.transpose() * ch.solve(&r))[(0, 0)],
        None => f64::NAN,
    };
    let dof = n.saturating_sub(active.len() + derivatives.len());
    let chi2_inflation = match ChiSquared::new(dof as f64) {
        Ok(d) if chi2.is_finite() && chi2 > d.inverse_cdf(0.95) => chi2 / dof as f64,
        _ => 1.0,
    };

    let mut covariance = [[0.0; 5]; 5];
    let mut extra_variance = [None; 4];
    let mut white_total_variance = None;
    if !active.is_empty() {
        let mut set = active.clone();
        set.extend(&derivatives);
        // A singular linearisation (a time or frequency the points do not determine)
        // leaves the nonlinear parameters without an error.
        let (set, v) = match sandwich(&design, &set, &w, &c) {
            Ok(v) => (set, v),
            Err(_) => (active.clone(), sandwich(&design, &active, &w, &c)?),
        };
        for (a, &ja) in set.iter().enumerate() {
            for (b, &jb) in set.iter().enumerate() {
                let x = v[(a, b)] * chi2_inflation;
                if ja < 5 && jb < 5 {
                    covariance[ja][jb] = x;
                } else if ja == jb {
                    extra_variance[ja - MARKOV_COL] = Some(x);
                }
            }
        }
        if let Some(k) = fit.markov.filter(|k| !k.at_bound) {
            let at = |j: usize| set.iter().position(|&c| c == j);
            white_total_variance = crate::model::extra::white_total_variance(
                &|a, b| Some(v[(at(a)?, at(b)?)] * chi2_inflation),
                k.t_c_s,
            );
        }
    }
    let full = if requested.len() > active.len() {
        sandwich(&design, &requested, &w, &c).ok()
    } else {
        None
    };
    let mut stderr = [None; 5];
    for (k, &j) in requested.iter().enumerate() {
        let on_bound = !active.contains(&j);
        let marginal = || full.as_ref().map(|v| (v[(k, k)] * chi2_inflation).max(0.0));
        if j < 5 {
            stderr[j] = if on_bound {
                marginal().map(f64::sqrt)
            } else {
                Some(covariance[j][j].max(0.0).sqrt())
            };
        } else if on_bound {
            extra_variance[j - MARKOV_COL] = marginal();
        }
    }
    Ok(Analytic {
        covariance,
        stderr,
        chi2,
        dof,
        chi2_inflation,
        extra_variance,
        white_total_variance,
    })
}

/// Replaces the least-squares errors of `f` by the analytic ones and judges the
/// coefficients again.
///
/// # Errors
/// As [`analytic_covariance`]; `f` is then unchanged.
pub(crate) fn apply_analytic(curve: &Curve, opts: &FitOptions, f: &mut ModelFit) -> Result<()> {
    let an = analytic_covariance(curve, opts, f)?;
    let free: Vec<usize> = (0..5)
        .filter(|&j| f.coefficients[j].value.is_some() && !f.coefficients[j].fixed)
        .collect();
    let values: Vec<(usize, Option<f64>)> = free
        .iter()
        .map(|&j| {
            let c = f.coefficients[j];
            (j, (!c.at_bound).then_some(c.value.unwrap_or(0.0)))
        })
        .collect();
    let stderr: Vec<Option<f64>> = free.iter().map(|&j| an.stderr[j]).collect();
    let (mut coefficients, mut warnings) = judge(&values, &stderr);
    for j in 0..5 {
        if f.coefficients[j].fixed || f.coefficients[j].value.is_none() {
            coefficients[j] = f.coefficients[j];
        }
    }
    let kept: Vec<FitWarning> = f
        .warnings
        .iter()
        .filter(|w| !w.is_about_a_coefficient())
        .cloned()
        .collect();
    warnings.splice(0..0, kept);
    f.coefficients = coefficients;
    f.terms = noise_terms(&f.coefficients);
    f.covariance = an.covariance;
    let var = |col: usize| an.extra_variance[col - MARKOV_COL];
    if let Some(k) = f.markov {
        let q2 = (!k.at_bound).then_some(k.q_c_deg_per_h_per_sqrt_h.powi(2));
        f.markov = Some(MarkovFit {
            at_search_limit: k.at_search_limit,
            added: k.added,
            filter: k.filter,
            white_total_variance: an.white_total_variance,
            ..MarkovFit::from_fit(
                k.t_c_s,
                q2,
                var(MARKOV_COL).map(f64::sqrt),
                var(MARKOV_DLN_COL),
            )
        });
    }
    if let Some(s) = f.sinusoid {
        let a2 = (!s.at_bound).then_some(s.amplitude_deg_per_h.powi(2));
        f.sinusoid = Some(SinusoidFit {
            at_search_limit: s.at_search_limit,
            added: s.added,
            ..SinusoidFit::from_fit(s.f_hz, a2, var(SINE_COL).map(f64::sqrt), var(SINE_DLN_COL))
        });
    }
    f.warnings = warnings;
    f.uncertainty = UncertaintyInfo {
        method: UncertaintyMethod::Analytic,
        replicates: 0,
        failed_replicates: 0,
        seed: opts.bootstrap.seed,
        counting_simulated: false,
        replicate_mean: [None; 5],
        chi2_inflation: an.chi2_inflation,
    };
    judge_extras(f);
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fit::fit;
    use crate::sim::{GyroParams, OutputKind, Simulator, WhiteRate};
    use crate::uncertainty::Counting;
    use crate::{compute, TauGrid};

    fn curve(p: &GyroParams) -> (Curve, Counting) {
        let s = Simulator::new(p)
            .unwrap()
            .into_series(OutputKind::Counts)
            .unwrap();
        let c = compute(&s, Estimator::Oavar, &TauGrid::Octave).unwrap();
        (c, Counting::of_series(&s, p.counts_per_rad()))
    }

    fn gyro(seed: u64, bi: f64, rrw: f64) -> GyroParams {
        GyroParams {
            white: WhiteRate::Arw {
                arw_deg_per_sqrt_h: 20e-8f64.sqrt(),
            },
            bias_instability_deg_per_h: bi,
            rrw_deg_per_h_per_sqrt_h: rrw,
            bias_deg_per_h: 10.0,
            scale_factor_pulses_per_rad: 1.38e5,
            resolution: 256,
            n_samples: 1 << 14,
            seed,
            ..GyroParams::default()
        }
    }

    /// The fast path and the bootstrap (100 replicates: its se is within 7 % rms of
    /// its limit) agree on the a1 error of ARW-only and ARW + BI + RRW records.
    #[test]
    fn analytic_errors_agree_with_the_bootstrap() {
        for (seed, bi, rrw) in [(1, 0.0, 0.0), (2, 0.0, 0.0), (3, 0.003, 0.003)] {
            let (c, k) = curve(&gyro(seed, bi, rrw));
            let mut o = FitOptions::new();
            o.counting = Some(k);
            let b = fit(&c, &o).unwrap();
            assert_eq!(b.uncertainty.method, UncertaintyMethod::Bootstrap);
            o.uncertainty = UncertaintyMethod::Analytic;
            let a = fit(&c, &o).unwrap();
            assert_eq!(a.uncertainty.method, UncertaintyMethod::Analytic);
            let (sa, sb) = (
                a.coefficients[1].stderr.unwrap(),
                b.coefficients[1].stderr.unwrap(),
            );
            assert!(
                (sa / sb - 1.0).abs() < 0.3,
                "seed {seed}: analytic {sa:e} bootstrap {sb:e}"
            );
            assert_eq!(a.coefficients[1].resolved, b.coefficients[1].resolved);
        }
    }

    /// With white rate noise alone and the GLS weights exact for it, the sandwich is
    /// the GLS least-squares covariance.
    #[test]
    fn white_noise_sandwich_is_the_gls_covariance() {
        let (c, k) = curve(&gyro(4, 0.0, 0.0));
        let mut o = FitOptions::new();
        o.counting = Some(k);
        o.terms = "a1".parse().unwrap();
        o.uncertainty = UncertaintyMethod::Independent;
        let l = fit(&c, &o).unwrap();
        let an = analytic_covariance(&c, &o, &l).unwrap();
        // Both without their lack-of-fit factors.
        let sa = an.stderr[1].unwrap() / an.chi2_inflation.sqrt();
        let sl = l.coefficients[1].stderr.unwrap() / l.reduced_chi2.max(1.0).sqrt();
        assert!(
            (sa / sl - 1.0).abs() < 0.02,
            "analytic {sa:e} least squares {sl:e}"
        );
    }

    #[test]
    fn other_estimators_are_refused() {
        let (mut c, _) = curve(&gyro(5, 0.0, 0.0));
        let o = FitOptions::new();
        let mut lo = o.clone();
        lo.uncertainty = UncertaintyMethod::Independent;
        let l = fit(&c, &lo).unwrap();
        c.estimator = Estimator::Classical;
        assert!(matches!(
            analytic_covariance(&c, &o, &l),
            Err(Error::InvalidParameter { .. })
        ));
    }
}
