//! The fit of eq. 1 over one tau range: iteratively reweighted least squares, then the
//! generalized least squares with the model's covariance of the Allan points.

use super::adequacy;
use super::gls::{points_covariance, OtherEdf};
use super::lsq::{covariance, judge, solve_constrained, Solution, System};
use super::warnings::FitWarning;
use super::{
    fit_points, noise_terms, point_edf, Coefficient, FitOptions, ModelFit, NoiseModel, Term,
    UncertaintyInfo, UncertaintyMethod, Weighting, DEFAULT_MAX_M_FRACTION, GLS_ITERATIONS,
    MAX_GLS_POINTS, REWEIGHT_ITERATIONS,
};
use crate::error::{Error, Result};
use crate::variance::{Curve, Estimator};
use nalgebra::DMatrix;

/// Seconds per hour, for tau in the model.
const S_PER_H: f64 = crate::units::S_PER_H;

/// The model of a solution, with a2 at `fixed_a2` when given.
fn solution_model(sol: &Solution, fixed_a2: Option<f64>) -> NoiseModel {
    let mut c = [0.0; 5];
    for &(j, v) in &sol.coef {
        c[j] = v;
    }
    if let Some(a) = fixed_a2 {
        c[Term::Quantization.index()] = a;
    }
    NoiseModel::from_coefficients(c)
}

/// The fit over `[tau_min, ..]`, with a2 held at `fixed_a2` when given.
pub(crate) fn fit_on(
    curve: &Curve,
    opts: &FitOptions,
    fixed_a2: Option<f64>,
    tau_min: Option<f64>,
) -> Result<ModelFit> {
    let requested: Vec<usize> = (0..5)
        .filter(|&i| opts.terms.0[i] && !(i == 2 && fixed_a2.is_some()))
        .collect();
    if requested.is_empty() {
        return Err(Error::invalid(
            "--terms",
            "a2",
            "a2 alone is held at the counting value; fit another term too or use --quantization fit",
        ));
    }
    let explicit_max = opts.tau_max_s.is_some();
    let pts = fit_points(curve, opts, tau_min);
    if pts.len() < requested.len() {
        return Err(Error::TooFewSamples {
            what: format!(
                "a fit of {} term(s) over tau {}{} ({} usable point(s))",
                requested.len(),
                tau_min.map_or("from the start".into(), |t| format!("from {t} s")),
                if explicit_max {
                    format!(" to {} s", opts.tau_max_s.unwrap_or_default())
                } else {
                    format!(" to m = N/{DEFAULT_MAX_M_FRACTION}")
                },
                pts.len()
            ),
            needed: (requested.len() * DEFAULT_MAX_M_FRACTION) as u64,
            have: curve.n_samples as u64,
        });
    }
    let tau_h: Vec<f64> = pts.iter().map(|p| p.tau_s / S_PER_H).collect();
    let y_all: Vec<f64> = pts.iter().map(|p| p.variance).collect();
    let edf: Vec<f64> = pts.iter().map(|p| point_edf(curve, p)).collect();
    let n = y_all.len();
    let design = DMatrix::from_fn(n, 5, |i, j| tau_h[i].powi(Term::from_index(j).power()));
    // A fixed a2 is taken off the data; the weights and the covariance see the whole model.
    let offset: Vec<f64> = (0..n)
        .map(|i| fixed_a2.map_or(0.0, |a| a * design[(i, 2)]))
        .collect();
    let y: Vec<f64> = (0..n).map(|i| y_all[i] - offset[i]).collect();
    let model_at = |sol: &Solution, i: usize| -> f64 {
        offset[i]
            + sol
                .coef
                .iter()
                .map(|&(j, c)| c * design[(i, j)])
                .sum::<f64>()
    };

    // Weights: 1 for OLS; edf / (2 model^2) for the uncertainty weighting (and as the
    // start of GLS).
    let mut w = match opts.weighting {
        Weighting::None => vec![1.0; n],
        _ => (0..n)
            .map(|i| edf[i] / (2.0 * y_all[i] * y_all[i]))
            .collect(),
    };
    let iterations = match opts.weighting {
        Weighting::None => 1,
        _ => REWEIGHT_ITERATIONS,
    };
    let mut sys = System::diagonal(&design, &y, &w);
    let mut best: Option<Solution> = None;
    for _ in 0..iterations {
        let sol = solve_constrained(&requested, opts.nonneg, &sys)?;
        if opts.weighting != Weighting::None {
            for i in 0..n {
                let model = model_at(&sol, i);
                let v = if model > 0.0 { model } else { y_all[i] };
                w[i] = edf[i] / (2.0 * v * v);
            }
            sys = System::diagonal(&design, &y, &w);
        }
        best = Some(sol);
    }
    let sol = best.expect("at least one iteration");
    // Final solution and statistics at the final weights.
    let mut sol = solve_constrained(&requested, opts.nonneg, &sys).unwrap_or(sol);
    let mut weighting = match opts.weighting {
        Weighting::Gls => Weighting::Uncertainty,
        other => other,
    };
    let mut warnings = Vec::new();
    if opts.weighting == Weighting::Gls && curve.estimator == Estimator::Oavar {
        if n > MAX_GLS_POINTS {
            warnings.push(FitWarning::GlsTooManyPoints {
                n,
                limit: MAX_GLS_POINTS,
            });
        } else {
            let oc = OtherEdf::new(curve, &pts);
            for _ in 0..GLS_ITERATIONS {
                let c = points_covariance(&solution_model(&sol, fixed_a2), curve, &pts, &oc);
                let Some(g) = System::generalized(&design, &y, &c) else {
                    warnings.push(FitWarning::GlsNotPositiveDefinite);
                    break;
                };
                let Ok(next) = solve_constrained(&requested, opts.nonneg, &g) else {
                    break;
                };
                sys = g;
                sol = next;
                weighting = Weighting::Gls;
            }
            if weighting != Weighting::Gls {
                sys = System::diagonal(&design, &y, &w);
                sol = solve_constrained(&requested, opts.nonneg, &sys)?;
            }
        }
    }
    let active: Vec<usize> = sol.coef.iter().map(|&(j, _)| j).collect();
    let dof = n.saturating_sub(active.len()).max(1) as f64;
    let wssr = sys.residual_ss(&sol);
    let reduced = wssr / dof;
    let scale = match weighting {
        Weighting::None => reduced,
        _ => reduced.max(1.0),
    };
    let cov_active = covariance(&active, &sys)?;
    let cov_full = covariance(&requested, &sys).ok();
    let mut covariance = [[0.0; 5]; 5];
    for (a, &ja) in active.iter().enumerate() {
        for (b, &jb) in active.iter().enumerate() {
            covariance[ja][jb] = cov_active[(a, b)] * scale;
        }
    }
    let values: Vec<(usize, Option<f64>)> = requested
        .iter()
        .map(|&j| (j, sol.coef.iter().find(|&&(k, _)| k == j).map(|&(_, c)| c)))
        .collect();
    let stderr: Vec<Option<f64>> = values
        .iter()
        .map(|&(j, v)| match v {
            Some(_) => Some(covariance[j][j].max(0.0).sqrt()),
            None => cov_full.as_ref().and_then(|c| {
                let k = requested.iter().position(|&r| r == j)?;
                Some((c[(k, k)] * scale).max(0.0).sqrt())
            }),
        })
        .collect();
    let (mut coefficients, judged) = judge(&values, &stderr);
    warnings.extend(judged);
    if let Some(a) = fixed_a2 {
        coefficients[2] = Coefficient {
            value: Some(a),
            stderr: Some(0.0),
            resolved: false,
            at_bound: false,
            fixed: true,
        };
    }
    if weighting != Weighting::None && reduced > 4.0 {
        warnings.push(FitWarning::PoorFit {
            reduced_chi2: reduced,
        });
    }
    let terms = noise_terms(&coefficients);
    let adequacy = (curve.estimator == Estimator::Oavar)
        .then(|| adequacy::test(&solution_model(&sol, fixed_a2), curve, &pts, active.len()))
        .flatten();
    Ok(ModelFit {
        coefficients,
        terms,
        tau_range_s: (pts[0].tau_s, pts[pts.len() - 1].tau_s),
        n_points: n,
        weighting,
        nonneg: opts.nonneg,
        reduced_chi2: reduced,
        covariance,
        uncertainty: UncertaintyInfo {
            method: UncertaintyMethod::Independent,
            replicates: 0,
            failed_replicates: 0,
            seed: opts.bootstrap.seed,
            counting_simulated: false,
            replicate_mean: [None; 5],
            chi2_inflation: 1.0,
        },
        counting: None,
        adequacy,
        warnings,
    })
}
