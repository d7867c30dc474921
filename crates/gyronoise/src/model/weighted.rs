//! The fit of eq. 1 over one tau range: iteratively reweighted least squares, then the
//! generalized least squares with the model's covariance of the Allan points. With a
//! Markov or sinusoidal term, the fit at given `T_c` / `f_0` ([`Nonlinear`]), linear in
//! their squared amplitudes (columns [`MARKOV_COL`], [`SINE_COL`]); [`super::extra`]
//! profiles over `T_c` / `f_0`.

use super::adequacy;
use super::gls::{points_covariance, OtherEdf};
use super::lsq::{covariance, judge, solve_constrained, Solution, System};
use super::warnings::FitWarning;
use super::{
    fit_points, noise_terms, point_edf, Coefficient, FitOptions, Markov, MarkovFit, ModelFit,
    NoiseModel, Sinusoid, SinusoidFit, Term, UncertaintyInfo, UncertaintyMethod, Weighting,
    DEFAULT_MAX_M_FRACTION, GLS_ITERATIONS, MAX_GLS_POINTS, REWEIGHT_ITERATIONS,
};
use crate::error::{Error, Result};
use crate::variance::{Curve, CurvePoint, Estimator};
use nalgebra::DMatrix;

/// Seconds per hour, for tau in the model.
const S_PER_H: f64 = crate::units::S_PER_H;

/// Column of the Markov term's squared amplitude `q_c^2` ((deg/h)^2/h) in the design.
pub(crate) const MARKOV_COL: usize = 5;
/// Column of the sinusoid's squared amplitude `Omega_0^2` ((deg/h)^2).
pub(crate) const SINE_COL: usize = 6;
/// Column of the Markov term's derivative wrt `ln T_c` per unit `q_c^2` (for the
/// covariance only, never solved for).
pub(crate) const MARKOV_DLN_COL: usize = 7;
/// Column of the sinusoid's derivative wrt `ln f_0` per unit `Omega_0^2`.
pub(crate) const SINE_DLN_COL: usize = 8;
/// Columns of the design: a0..a4, the two amplitudes, the two derivatives.
pub(crate) const N_COLUMNS: usize = 9;

/// Relative step of the central difference in `ln T_c`, `ln f_0`.
const LN_STEP: f64 = 1e-4;

/// The nonlinear parameters of the extra terms at which the linear fit is done.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct Nonlinear {
    /// Correlation time of the Markov term, s.
    pub(crate) t_c_s: Option<f64>,
    /// Frequency of the sinusoid, Hz.
    pub(crate) f_hz: Option<f64>,
}

fn markov_unit(t_c_s: f64, tau_s: f64) -> f64 {
    Markov {
        q_c_deg_per_h_per_sqrt_h: 1.0,
        t_c_s,
    }
    .avar(tau_s)
}

fn sine_unit(f_hz: f64, tau_s: f64) -> f64 {
    Sinusoid {
        amplitude_deg_per_h: 1.0,
        f_hz,
    }
    .avar(tau_s)
}

/// One row of the design at `tau_s` (see the column constants).
pub(crate) fn design_row(tau_s: f64, nl: Nonlinear) -> [f64; N_COLUMNS] {
    let tau_h = tau_s / S_PER_H;
    let mut r = [0.0; N_COLUMNS];
    for t in Term::ALL {
        r[t.index()] = tau_h.powi(t.power());
    }
    let d = |g: &dyn Fn(f64) -> f64, x: f64| {
        (g(x * LN_STEP.exp()) - g(x * (-LN_STEP).exp())) / (2.0 * LN_STEP)
    };
    if let Some(t) = nl.t_c_s {
        r[MARKOV_COL] = markov_unit(t, tau_s);
        r[MARKOV_DLN_COL] = d(&|x| markov_unit(x, tau_s), t);
    }
    if let Some(f) = nl.f_hz {
        r[SINE_COL] = sine_unit(f, tau_s);
        r[SINE_DLN_COL] = d(&|x| sine_unit(x, tau_s), f);
    }
    r
}

/// The design at the points `pts`.
pub(crate) fn design(pts: &[&CurvePoint], nl: Nonlinear) -> DMatrix<f64> {
    let rows: Vec<[f64; N_COLUMNS]> = pts.iter().map(|p| design_row(p.tau_s, nl)).collect();
    DMatrix::from_fn(pts.len(), N_COLUMNS, |i, j| rows[i][j])
}

/// The noise model of the coefficients `coef` (design columns) at `nl`.
pub(crate) fn columns_model(coef: &[(usize, f64)], nl: Nonlinear) -> NoiseModel {
    let mut m = NoiseModel::default();
    for &(j, v) in coef {
        match j {
            MARKOV_COL => {
                if let Some(t) = nl.t_c_s {
                    m.markov.push(Markov {
                        q_c_deg_per_h_per_sqrt_h: v.max(0.0).sqrt(),
                        t_c_s: t,
                    });
                }
            }
            SINE_COL => {
                if let Some(f) = nl.f_hz {
                    m.sinusoids.push(Sinusoid {
                        amplitude_deg_per_h: v.max(0.0).sqrt(),
                        f_hz: f,
                    });
                }
            }
            j if j < 5 => m.coefficients[j] = v,
            _ => {}
        }
    }
    m
}

/// The model of a solution, with a2 at `fixed_a2` when given.
fn solution_model(sol: &Solution, fixed_a2: Option<f64>, nl: Nonlinear) -> NoiseModel {
    let mut m = columns_model(&sol.coef, nl);
    if let Some(a) = fixed_a2 {
        m.coefficients[Term::Quantization.index()] = a;
    }
    m
}

/// The design columns requested by `opts` (a2 left out when held at `fixed_a2`).
pub(crate) fn requested_columns(opts: &FitOptions, fixed_a2: Option<f64>) -> Vec<usize> {
    let mut v: Vec<usize> = (0..5)
        .filter(|&i| opts.terms.power[i] && !(i == 2 && fixed_a2.is_some()))
        .collect();
    if opts.terms.markov {
        v.push(MARKOV_COL);
    }
    if opts.terms.sinusoid {
        v.push(SINE_COL);
    }
    v
}

/// The fit over `[tau_min, ..]`, with a2 held at `fixed_a2` when given; with a Markov
/// or sinusoidal term, profiled over its time or frequency ([`super::extra::profile`]).
pub(crate) fn fit_on(
    curve: &Curve,
    opts: &FitOptions,
    fixed_a2: Option<f64>,
    tau_min: Option<f64>,
) -> Result<ModelFit> {
    if opts.terms.has_extra() {
        super::extra::profile(curve, opts, fixed_a2, tau_min)
    } else {
        fit_at(curve, opts, fixed_a2, tau_min, Nonlinear::default())
    }
}

/// The points of the fit over `[tau_min, ..]`, or the error that there are too few.
pub(crate) fn checked_points<'a>(
    curve: &'a Curve,
    opts: &FitOptions,
    fixed_a2: Option<f64>,
    tau_min: Option<f64>,
) -> Result<Vec<&'a CurvePoint>> {
    let requested = requested_columns(opts, fixed_a2);
    if requested.is_empty() {
        return Err(Error::invalid(
            crate::error::Param::Terms,
            "a2",
            "a2 alone is held at the counting value; fit another term too or fit the quantization",
        ));
    }
    let n_params =
        requested.len() + usize::from(opts.terms.markov) + usize::from(opts.terms.sinusoid);
    let explicit_max = opts.tau_max_s.is_some();
    let pts = fit_points(curve, opts, tau_min);
    if pts.len() < n_params {
        return Err(Error::TooFewSamples {
            what: format!(
                "a fit of {} parameter(s) over tau {}{} ({} usable point(s))",
                n_params,
                tau_min.map_or("from the start".into(), |t| format!("from {t} s")),
                if explicit_max {
                    format!(" to {} s", opts.tau_max_s.unwrap_or_default())
                } else {
                    format!(" to m = N/{DEFAULT_MAX_M_FRACTION}")
                },
                pts.len()
            ),
            needed: (n_params * DEFAULT_MAX_M_FRACTION) as u64,
            have: curve.n_samples as u64,
        });
    }
    Ok(pts)
}

/// The fit over `[tau_min, ..]` at the nonlinear parameters `nl`.
pub(crate) fn fit_at(
    curve: &Curve,
    opts: &FitOptions,
    fixed_a2: Option<f64>,
    tau_min: Option<f64>,
    nl: Nonlinear,
) -> Result<ModelFit> {
    let pts = checked_points(curve, opts, fixed_a2, tau_min)?;
    let requested = requested_columns(opts, fixed_a2);
    let y_all: Vec<f64> = pts.iter().map(|p| p.variance).collect();
    let edf: Vec<f64> = pts.iter().map(|p| point_edf(curve, p)).collect();
    let n = y_all.len();
    let design = design(&pts, nl);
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
                let c = points_covariance(&solution_model(&sol, fixed_a2, nl), curve, &pts, &oc);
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
    // The covariance of the active amplitudes and, for an active Markov or sinusoidal
    // term, of its ln T_c / ln f_0 too: the derivative column is the Jacobian of the
    // model wrt that parameter per unit squared amplitude (see [`super::extra`]).
    let mut cov_cols = active.clone();
    for (amp, dln) in [(MARKOV_COL, MARKOV_DLN_COL), (SINE_COL, SINE_DLN_COL)] {
        if active.contains(&amp) {
            cov_cols.push(dln);
        }
    }
    let n_nonlinear = cov_cols.len() - active.len();
    let dof = n.saturating_sub(cov_cols.len()).max(1) as f64;
    let wssr = sys.residual_ss(&sol);
    let reduced = wssr / dof;
    let scale = match weighting {
        Weighting::None => reduced,
        _ => reduced.max(1.0),
    };
    // With the derivative columns the normal matrix may be singular (a T_c far outside
    // the points makes the Markov column a power of tau); the amplitudes' covariance is
    // then taken without them and the nonlinear parameter has no error.
    let (cov_cols, cov_active) = match covariance(&cov_cols, &sys) {
        Ok(c) => (cov_cols, c),
        Err(_) => (active.clone(), covariance(&active, &sys)?),
    };
    let cov_full = covariance(&requested, &sys).ok();
    let mut covariance = [[0.0; 5]; 5];
    let mut extra_cov = ExtraCovariance::default();
    for (a, &ja) in cov_cols.iter().enumerate() {
        for (b, &jb) in cov_cols.iter().enumerate() {
            let v = cov_active[(a, b)] * scale;
            if ja < 5 && jb < 5 {
                covariance[ja][jb] = v;
            } else if ja == jb {
                extra_cov.set(ja, v);
            }
        }
    }
    let values: Vec<(usize, Option<f64>)> = requested
        .iter()
        .map(|&j| (j, sol.coef.iter().find(|&&(k, _)| k == j).map(|&(_, c)| c)))
        .collect();
    let stderr: Vec<Option<f64>> = values
        .iter()
        .map(|&(j, v)| match v {
            Some(_) if j < 5 => Some(covariance[j][j].max(0.0).sqrt()),
            Some(_) => extra_cov.get(j).map(|v| v.max(0.0).sqrt()),
            None => cov_full.as_ref().and_then(|c| {
                let k = requested.iter().position(|&r| r == j)?;
                Some((c[(k, k)] * scale).max(0.0).sqrt())
            }),
        })
        .collect();
    let power: Vec<usize> = (0..values.len()).filter(|&k| values[k].0 < 5).collect();
    let (mut coefficients, judged) = judge(
        &power.iter().map(|&k| values[k]).collect::<Vec<_>>(),
        &power.iter().map(|&k| stderr[k]).collect::<Vec<_>>(),
    );
    warnings.extend(judged);
    let amplitude = |col: usize| -> (Option<f64>, Option<f64>) {
        match requested.iter().position(|&r| r == col) {
            Some(k) => (values[k].1, stderr[k]),
            None => (None, None),
        }
    };
    let mut extras = super::extra::Extras::default();
    if let Some(t_c_s) = nl.t_c_s.filter(|_| opts.terms.markov) {
        let (v, se) = amplitude(MARKOV_COL);
        let mut k = MarkovFit::from_fit(t_c_s, v, se, extra_cov.get(MARKOV_DLN_COL));
        let at = |j: usize| cov_cols.iter().position(|&c| c == j);
        k.white_total_variance = super::extra::white_total_variance(
            &|a, b| Some(cov_active[(at(a)?, at(b)?)] * scale),
            t_c_s,
        );
        extras.markov = Some(k);
    }
    if let Some(f_hz) = nl.f_hz.filter(|_| opts.terms.sinusoid) {
        let (v, se) = amplitude(SINE_COL);
        extras.sinusoid = Some(SinusoidFit::from_fit(
            f_hz,
            v,
            se,
            extra_cov.get(SINE_DLN_COL),
        ));
    }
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
        .then(|| {
            adequacy::test(
                &solution_model(&sol, fixed_a2, nl),
                curve,
                &pts,
                active.len() + n_nonlinear,
            )
        })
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
        markov: extras.markov,
        sinusoid: extras.sinusoid,
        stationarity: None,
        warnings,
        readings: None,
        outlier_effect: Vec::new(),
        resolving_record_s: [None; 5],
    })
    .map(|mut f| {
        super::extra::judge_extras(&mut f);
        f
    })
}

/// The variances of the extra terms' parameters from a covariance over design columns.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct ExtraCovariance {
    v: [Option<f64>; 4],
}

impl ExtraCovariance {
    pub(crate) fn set(&mut self, col: usize, v: f64) {
        if (MARKOV_COL..N_COLUMNS).contains(&col) {
            self.v[col - MARKOV_COL] = Some(v);
        }
    }
    pub(crate) fn get(&self, col: usize) -> Option<f64> {
        (MARKOV_COL..N_COLUMNS)
            .contains(&col)
            .then(|| self.v[col - MARKOV_COL])
            .flatten()
    }
}
