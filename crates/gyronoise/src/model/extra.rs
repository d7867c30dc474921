//! The exponentially correlated (first-order Gauss–Markov) and sinusoidal terms of the
//! fit (IEEE Std 952-1997 Annex C.6 and C.7; closed forms in [`super::terms`]), at most
//! one of each.
//!
//! **Profile.** At a given correlation time `T_c` (frequency `f_0`) the term's Allan
//! variance is linear in its squared amplitude (`q_c^2`, `Omega_0^2`), so the fit at
//! fixed `T_c` is the same non-negative linear (GLS) fit as eq. 1 with one more column.
//! `profile` minimises its chi-squared over `T_c`: a log grid of [`MARKOV_GRID`]
//! points over `tau_min / 3 .. 3 tau_max` of the fitted points, then a golden-section
//! search in `ln T_c` between the grid neighbours of the best point. The sinusoid's
//! Allan variance oscillates in `f_0 tau`, so its grid is dense ([`SINE_PER_OCTAVE`]
//! points per octave over `1 / (2 tau_max) .. 1 / tau_min`). With both terms, `T_c` and
//! `f_0` are found in turn (Markov, sinusoid, Markov again). The search is done twice:
//! first with the points weighted by their measured values (diagonal, only to find
//! where the minimum is), then with the working covariance of the model found
//! (the GLS covariance of `gls`), around the first minimum; the final fit is
//! the full reweighted / GLS fit at the optimum.
//!
//! **Errors.** The model is linearised at the optimum: the Jacobian wrt `ln T_c`
//! (`ln f_0`) is the numeric derivative of the term's column times its amplitude, and
//! the covariance of all parameters (a0..a4, the squared amplitudes, `ln T_c`, `ln f_0`)
//! is `(J^T C^-1 J)^-1` of the least-squares fit, or the sandwich of
//! [`crate::uncertainty::analytic`] with the exact covariance of the Allan points
//! (which knows both terms, [`crate::covariance`]). Their effect on the power-law
//! coefficients' errors is included. `se(q_c) = se(q_c^2) / (2 q_c)`,
//! `se(T_c) = T_c se(ln T_c)`.
//!
//! **Resolved.** An extra term is resolved when its squared amplitude is off the bound
//! and its 95 % interval excludes zero, its time (frequency) has a standard error and
//! is not at the end of its search range (there a Markov term is white rate noise or a
//! rate random walk over the fitted points, and `T_c` is not determined), and the model
//! is adequate.
//!
//! **Automatic choice** (`choose`): see its docs.

use super::warnings::FitWarning;
use super::weighted::{
    checked_points, design, fit_at, requested_columns, Nonlinear, MARKOV_COL, SINE_COL,
};
use super::{
    lsq::{solve_constrained, System},
    point_edf, points_covariance, FitOptions, Markov, ModelFit, OtherEdf, Sinusoid, Verdict,
    Weighting, MAX_GLS_POINTS, RESOLVED_Z,
};
use crate::error::Result;
use crate::variance::{Curve, CurvePoint, Estimator};
use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

/// Seconds per hour.
const S_PER_H: f64 = crate::units::S_PER_H;

/// Points of the log grid of `T_c`.
pub const MARKOV_GRID: usize = 40;
/// The `T_c` grid spans `tau_min / MARKOV_SPAN .. tau_max * MARKOV_SPAN`.
pub const MARKOV_SPAN: f64 = 3.0;
/// Points per octave of the `f_0` grid (the sinusoid's Allan variance at the longest
/// fitted tau changes by a quarter period of `sin^2` over about this step).
pub const SINE_PER_OCTAVE: usize = 24;
/// Iterations of the golden-section search (the bracket shrinks to 1e-5 of a step).
const GOLDEN_ITERATIONS: usize = 24;
/// A time or frequency within this relative distance of the end of its search range is
/// at the limit.
const AT_LIMIT: f64 = 0.02;

/// The extra (non-power-law) terms.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ExtraTerm {
    /// Exponentially correlated (first-order Gauss–Markov) rate noise.
    Markov,
    /// Sinusoidal rate noise.
    Sinusoid,
}

impl ExtraTerm {
    /// The name in a term list (`markov`, `sine`).
    pub fn name(self) -> &'static str {
        match self {
            ExtraTerm::Markov => "markov",
            ExtraTerm::Sinusoid => "sine",
        }
    }

    /// What it is.
    pub fn meaning(self) -> &'static str {
        match self {
            ExtraTerm::Markov => "exponentially correlated (Gauss-Markov) noise",
            ExtraTerm::Sinusoid => "sinusoidal noise",
        }
    }
}

/// The fitted exponentially correlated term.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MarkovFit {
    /// Amplitude q_c, deg/h/sqrt(h) (zero when held at the bound).
    pub q_c_deg_per_h_per_sqrt_h: f64,
    /// Its standard error.
    pub q_c_stderr: Option<f64>,
    /// Correlation time T_c, s.
    pub t_c_s: f64,
    /// Its standard error (`None` when the amplitude is zero or the linearised
    /// covariance is singular).
    pub t_c_s_stderr: Option<f64>,
    /// The white rate level it adds at `tau >> T_c`, `(q_c T_c)^2`, deg^2/h (a1's unit).
    pub white_level_deg2_per_h: f64,
    /// Resolved (see the module docs).
    pub resolved: bool,
    /// The amplitude is held at the non-negativity bound.
    pub at_bound: bool,
    /// T_c is at the end of its search range.
    pub at_search_limit: bool,
    /// Added by the automatic model choice (`choose`).
    pub added: bool,
    /// A sensor-filter nuisance ([`FILTER_T_C_OVER_TAU_MIN`]): N reports the white level
    /// at `tau >> T_c`, `sqrt(a1 + (q_c T_c)^2)`.
    #[serde(default)]
    pub filter: bool,
    /// The variance of that white level `a1 + (q_c T_c)^2` from the fit's covariance of
    /// a1, `q_c^2` and `ln T_c` (their correlation is strong: the two white levels trade
    /// off); `None` when the fit had no such covariance.
    #[serde(skip)]
    pub white_total_variance: Option<f64>,
}

impl MarkovFit {
    /// From the fitted squared amplitude `q2` (`None`: at the bound), its standard
    /// error, and the variance of the derivative column's coefficient `q_c^2 d ln T_c`.
    pub(crate) fn from_fit(
        t_c_s: f64,
        q2: Option<f64>,
        q2_se: Option<f64>,
        var_dln: Option<f64>,
    ) -> MarkovFit {
        let (q, q_se, t_se) = amplitude_and_errors(q2, q2_se, var_dln);
        MarkovFit {
            q_c_deg_per_h_per_sqrt_h: q,
            q_c_stderr: q_se,
            t_c_s,
            t_c_s_stderr: t_se.map(|s| s * t_c_s),
            white_level_deg2_per_h: (q * t_c_s / S_PER_H).powi(2),
            resolved: false,
            at_bound: q2.is_none(),
            at_search_limit: false,
            added: false,
            filter: false,
            white_total_variance: None,
        }
    }

    /// The term of the noise model.
    pub fn term(&self) -> Markov {
        Markov {
            q_c_deg_per_h_per_sqrt_h: self.q_c_deg_per_h_per_sqrt_h,
            t_c_s: self.t_c_s,
        }
    }

    fn q2_interval_excludes_zero(&self) -> bool {
        let q = self.q_c_deg_per_h_per_sqrt_h;
        self.q_c_stderr
            .is_some_and(|s| q * q > RESOLVED_Z * 2.0 * q * s)
    }
}

/// The fitted sinusoidal term.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SinusoidFit {
    /// Amplitude Omega_0 (peak), deg/h (zero when held at the bound).
    pub amplitude_deg_per_h: f64,
    /// Its standard error.
    pub amplitude_stderr: Option<f64>,
    /// Frequency f_0, Hz.
    pub f_hz: f64,
    /// Its standard error.
    pub f_hz_stderr: Option<f64>,
    /// Resolved (see the module docs).
    pub resolved: bool,
    /// The amplitude is held at the non-negativity bound.
    pub at_bound: bool,
    /// f_0 is at the end of its search range.
    pub at_search_limit: bool,
    /// Added by the automatic model choice (`choose`).
    pub added: bool,
}

impl SinusoidFit {
    /// As [`MarkovFit::from_fit`].
    pub(crate) fn from_fit(
        f_hz: f64,
        s2: Option<f64>,
        s2_se: Option<f64>,
        var_dln: Option<f64>,
    ) -> SinusoidFit {
        let (a, a_se, f_se) = amplitude_and_errors(s2, s2_se, var_dln);
        SinusoidFit {
            amplitude_deg_per_h: a,
            amplitude_stderr: a_se,
            f_hz,
            f_hz_stderr: f_se.map(|s| s * f_hz),
            resolved: false,
            at_bound: s2.is_none(),
            at_search_limit: false,
            added: false,
        }
    }

    /// The term of the noise model.
    pub fn term(&self) -> Sinusoid {
        Sinusoid {
            amplitude_deg_per_h: self.amplitude_deg_per_h,
            f_hz: self.f_hz,
        }
    }

    fn s2_interval_excludes_zero(&self) -> bool {
        let a = self.amplitude_deg_per_h;
        self.amplitude_stderr
            .is_some_and(|s| a * a > RESOLVED_Z * 2.0 * a * s)
    }
}

/// `(sqrt(c), se(sqrt(c)), se(ln x))` from a squared amplitude `c`, its standard
/// error and the variance of `c d ln x` (delta method).
fn amplitude_and_errors(
    c: Option<f64>,
    c_se: Option<f64>,
    var_dln: Option<f64>,
) -> (f64, Option<f64>, Option<f64>) {
    let v = c.unwrap_or(0.0).max(0.0);
    let a = v.sqrt();
    let a_se = c_se.map(|s| if a > 0.0 { s / (2.0 * a) } else { s.sqrt() });
    let ln_se = match (c, var_dln) {
        (Some(c), Some(var)) if c > 0.0 && var.is_finite() => Some(var.max(0.0).sqrt() / c),
        _ => None,
    };
    (a, a_se, ln_se)
}

/// The extra terms of one fit.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Extras {
    pub(crate) markov: Option<MarkovFit>,
    pub(crate) sinusoid: Option<SinusoidFit>,
}

/// A Markov term with `T_c` at most this many times the shortest fitted tau stands for a
/// sensor's filter: its Allan peak (near `1.9 T_c`) lies in the first three octaves of
/// the fit, where a readout filter shapes the curve, and the fitted points never see its
/// rising (random-walk) side as a bump. Low-pass filtered white rate noise is exactly
/// such a term (IEEE Std 952-1997 Annex C.6; issue 11), and the ARW a datasheet or a
/// navigation filter means is the white level at `tau >> T_c`, `a1 + (q_c T_c)^2`: N
/// reports that, while `coefficients.a1` stays the fitted a1.
pub const FILTER_T_C_OVER_TAU_MIN: f64 = 4.0;

/// The variance of `a1 + (q_c T_c)^2` (deg^4/h^2) from `cov(i, j)`, the covariance of the
/// design columns' coefficients (`None` for a column not fitted, taken as exactly known):
/// with `T = T_c` in hours and `theta = q_c^2 d ln T_c` (the derivative column's
/// coefficient), `d(a1 + q_c^2 T^2) = d a1 + T^2 (d q_c^2 + 2 d theta)`. `None` when the
/// Markov amplitude has no variance.
pub(crate) fn white_total_variance(
    cov: &dyn Fn(usize, usize) -> Option<f64>,
    t_c_s: f64,
) -> Option<f64> {
    use super::weighted::MARKOV_DLN_COL;
    cov(MARKOV_COL, MARKOV_COL)?;
    let t2 = (t_c_s / S_PER_H).powi(2);
    let g = [(1, 1.0), (MARKOV_COL, t2), (MARKOV_DLN_COL, 2.0 * t2)];
    let mut v = 0.0;
    for (a, ga) in g {
        for (b, gb) in g {
            v += ga * gb * cov(a, b).unwrap_or(0.0);
        }
    }
    Some(v.max(0.0))
}

/// N of a fit whose Markov term is a filter nuisance: `sqrt(a1 + w)`, `w = (q_c T_c)^2`,
/// with the variance of `a1 + w` from the fit's covariance
/// ([`MarkovFit::white_total_variance`]); without it, `se(w)^2 = (T_c^2 se(q_c^2))^2 +
/// (2 w se(ln T_c))^2` added to `var(a1)` (the correlations left out: on the safe side).
fn fold_filter_into_n(f: &mut ModelFit) {
    let Some(k) = f.markov.as_mut() else {
        return;
    };
    k.filter = !k.at_bound && k.t_c_s <= FILTER_T_C_OVER_TAU_MIN * f.tau_range_s.0;
    if !k.filter {
        return;
    }
    let c = f.coefficients[1];
    let Some(a1) = c.value else {
        return;
    };
    let t_h = k.t_c_s / S_PER_H;
    let q = k.q_c_deg_per_h_per_sqrt_h;
    let w = k.white_level_deg2_per_h;
    let se_q2 = k.q_c_stderr.map(|s| 2.0 * q * s);
    let se_ln = k.t_c_s_stderr.map(|s| s / k.t_c_s);
    let var_w = se_q2.map_or(0.0, |s| (t_h * t_h * s).powi(2))
        + se_ln.map_or(0.0, |s| (2.0 * w * s).powi(2));
    let total = a1.max(0.0) + w;
    let var = k
        .white_total_variance
        .or_else(|| c.stderr.map(|s| s * s + var_w));
    let n = total.sqrt();
    f.terms.arw_deg_per_sqrt_h = super::NoiseTerm {
        value: Some(n),
        stderr: var.map(|v| {
            if n > 0.0 {
                v.sqrt() / (2.0 * n)
            } else {
                v.sqrt().sqrt()
            }
        }),
    };
}

/// Judges the extra terms of `f` (see the module docs; the adequacy verdict is applied
/// later by [`super::apply_verdict`]) and says which are not resolved.
pub(crate) fn judge_extras(f: &mut ModelFit) {
    fold_filter_into_n(f);
    f.warnings
        .retain(|w| !matches!(w, FitWarning::ExtraUnresolved { .. }));
    if let Some(k) = f.markov.as_mut() {
        k.resolved = !k.at_bound
            && !k.at_search_limit
            && k.t_c_s_stderr.is_some_and(f64::is_finite)
            && k.q2_interval_excludes_zero();
        if !k.resolved {
            f.warnings.push(FitWarning::ExtraUnresolved {
                term: ExtraTerm::Markov,
                at_bound: k.at_bound,
                at_search_limit: k.at_search_limit,
            });
        }
    }
    if let Some(s) = f.sinusoid.as_mut() {
        s.resolved = !s.at_bound
            && !s.at_search_limit
            && s.f_hz_stderr.is_some_and(f64::is_finite)
            && s.s2_interval_excludes_zero();
        if !s.resolved {
            f.warnings.push(FitWarning::ExtraUnresolved {
                term: ExtraTerm::Sinusoid,
                at_bound: s.at_bound,
                at_search_limit: s.at_search_limit,
            });
        }
    }
}

/// A log-spaced grid of `n` points from `lo` to `hi`.
fn log_grid(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    let (a, b) = (lo.ln(), hi.ln());
    (0..n)
        .map(|k| (a + (b - a) * k as f64 / (n - 1).max(1) as f64).exp())
        .collect()
}

/// The search of one nonlinear parameter: its grid and a setter.
struct Search {
    grid: Vec<f64>,
    set: fn(&mut Nonlinear, f64),
}

/// The profile's data: points, the data less a held a2, the requested columns.
struct Profile<'a> {
    pts: Vec<&'a CurvePoint>,
    y: Vec<f64>,
    requested: Vec<usize>,
    nonneg: bool,
}

impl Profile<'_> {
    /// The (generalized) residual sum of squares of the non-negative fit at `nl` with
    /// the points' covariance `c`; infinite when it cannot be solved.
    fn ssr(&self, c: &DMatrix<f64>, nl: Nonlinear) -> f64 {
        let cols: Vec<usize> = self
            .requested
            .iter()
            .copied()
            .filter(|&j| {
                (j != MARKOV_COL || nl.t_c_s.is_some()) && (j != SINE_COL || nl.f_hz.is_some())
            })
            .collect();
        let d = design(&self.pts, nl);
        let Some(sys) = System::generalized(&d, &self.y, c) else {
            return f64::INFINITY;
        };
        match solve_constrained(&cols, self.nonneg, &sys) {
            Ok(sol) => sys.residual_ss(&sol),
            Err(_) => f64::INFINITY,
        }
    }

    /// The best value of `s` with the other parameters of `nl`, over the grid points
    /// within `window` (a range of values) and a golden-section search beside it.
    fn search(&self, c: &DMatrix<f64>, nl: Nonlinear, s: &Search, window: (f64, f64)) -> f64 {
        let at = |x: f64| {
            let mut n = nl;
            (s.set)(&mut n, x);
            self.ssr(c, n)
        };
        let idx: Vec<usize> = (0..s.grid.len())
            .filter(|&k| {
                s.grid[k] >= window.0 * (1.0 - crate::prec::TAU_MATCH_REL)
                    && s.grid[k] <= window.1 * (1.0 + crate::prec::TAU_MATCH_REL)
            })
            .collect();
        let idx = if idx.is_empty() {
            (0..s.grid.len()).collect()
        } else {
            idx
        };
        // The grid points are independent fits (the sinusoid's grid is dense: about 360
        // points for 15 octaves), evaluated in parallel; the values, and so the result,
        // do not depend on the order.
        let vals: Vec<f64> = {
            use rayon::prelude::*;
            idx.par_iter().map(|&k| at(s.grid[k])).collect()
        };
        let best = (0..idx.len())
            .min_by(|&a, &b| vals[a].total_cmp(&vals[b]))
            .unwrap_or(0);
        let k = idx[best];
        let lo = s.grid[k.saturating_sub(1)].ln();
        let hi = s.grid[(k + 1).min(s.grid.len() - 1)].ln();
        let (mut a, mut b) = (lo, hi);
        let g = (5f64.sqrt() - 1.0) / 2.0;
        let (mut x1, mut x2) = (b - g * (b - a), a + g * (b - a));
        let (mut f1, mut f2) = (at(x1.exp()), at(x2.exp()));
        for _ in 0..GOLDEN_ITERATIONS {
            if f1 <= f2 {
                b = x2;
                x2 = x1;
                f2 = f1;
                x1 = b - g * (b - a);
                f1 = at(x1.exp());
            } else {
                a = x1;
                x1 = x2;
                f1 = f2;
                x2 = a + g * (b - a);
                f2 = at(x2.exp());
            }
        }
        let (xg, fg) = if f1 <= f2 { (x1, f1) } else { (x2, f2) };
        if fg <= vals[best] {
            xg.exp()
        } else {
            s.grid[k]
        }
    }
}

/// The fit with the Markov and/or sinusoidal term of `opts.terms`, profiled over `T_c`
/// and `f_0` (see the module docs), a2 held at `fixed_a2` when given.
pub(crate) fn profile(
    curve: &Curve,
    opts: &FitOptions,
    fixed_a2: Option<f64>,
    tau_min: Option<f64>,
) -> Result<ModelFit> {
    let pts = checked_points(curve, opts, fixed_a2, tau_min)?;
    let (lo, hi) = (pts[0].tau_s, pts[pts.len() - 1].tau_s);
    let y: Vec<f64> = pts
        .iter()
        .map(|p| p.variance - fixed_a2.map_or(0.0, |a| a / (p.tau_s / S_PER_H).powi(2)))
        .collect();
    let edf: Vec<f64> = pts.iter().map(|p| point_edf(curve, p)).collect();
    let n = pts.len();
    let markov = Search {
        grid: log_grid(lo / MARKOV_SPAN, hi * MARKOV_SPAN, MARKOV_GRID),
        set: |n, x| n.t_c_s = Some(x),
    };
    let (f_lo, f_hi) = (1.0 / (2.0 * hi), 1.0 / lo);
    let sine_points = ((f_hi / f_lo).log2() * SINE_PER_OCTAVE as f64).ceil() as usize + 1;
    let sine = Search {
        grid: log_grid(f_lo, f_hi, sine_points.max(2)),
        set: |n, x| n.f_hz = Some(x),
    };
    let prof = Profile {
        pts: pts.clone(),
        y: y.clone(),
        requested: requested_columns(opts, fixed_a2),
        nonneg: opts.nonneg,
    };
    let diagonal = |v: &dyn Fn(usize) -> f64| {
        DMatrix::from_fn(n, n, |i, k| {
            if i == k {
                let m = v(i);
                let m = if m > 0.0 { m } else { pts[i].variance };
                2.0 * m * m / edf[i]
            } else {
                0.0
            }
        })
    };
    let everywhere = (0.0, f64::INFINITY);
    let locate =
        |c: &DMatrix<f64>, start: Nonlinear, window: &dyn Fn(Option<f64>) -> (f64, f64)| {
            let mut nl = start;
            if opts.terms.markov {
                nl.t_c_s = Some(prof.search(
                    c,
                    Nonlinear { t_c_s: None, ..nl },
                    &markov,
                    window(start.t_c_s),
                ));
            }
            if opts.terms.sinusoid {
                nl.f_hz = Some(prof.search(c, nl, &sine, window(start.f_hz)));
                if opts.terms.markov {
                    nl.t_c_s = Some(prof.search(c, nl, &markov, window(nl.t_c_s)));
                }
            }
            nl
        };
    // Round 1: the measured values' diagonal weights, over the whole grids.
    let c1 = diagonal(&|i| pts[i].variance);
    let nl1 = locate(&c1, Nonlinear::default(), &|_| everywhere);
    let f1 = fit_at(curve, opts, fixed_a2, tau_min, nl1)?;
    // Round 2: the working covariance of the model found, within a factor of two.
    let model = f1.model();
    let gls = opts.weighting == Weighting::Gls
        && curve.estimator == Estimator::Oavar
        && n <= MAX_GLS_POINTS;
    let c2 = if gls {
        points_covariance(&model, curve, &pts, &OtherEdf::new(curve, &pts))
    } else if opts.weighting == Weighting::None {
        DMatrix::identity(n, n)
    } else {
        diagonal(&|i| model.avar(pts[i].tau_s))
    };
    let near = |x: Option<f64>| x.map_or(everywhere, |x| (x / 2.0, x * 2.0));
    let nl2 = locate(&c2, nl1, &near);
    let mut f = fit_at(curve, opts, fixed_a2, tau_min, nl2).unwrap_or(f1);
    let at_limit = |x: f64, g: &[f64]| {
        let (a, b) = (g[0], g[g.len() - 1]);
        (x / a).ln().abs() < AT_LIMIT || (b / x).ln().abs() < AT_LIMIT
    };
    if let Some(k) = f.markov.as_mut() {
        k.at_search_limit = at_limit(k.t_c_s, &markov.grid);
    }
    if let Some(s) = f.sinusoid.as_mut() {
        s.at_search_limit = at_limit(s.f_hz, &sine.grid);
    }
    judge_extras(&mut f);
    Ok(f)
}

/// Whether the fit's Markov term has its `T_c` at the end of its search range. Such a
/// term is not a correlated process the points determine: at the short end it is white
/// rate noise over every fitted tau (its Allan variance is `(q_c T_c)^2 / tau` there),
/// at the long end a rate random walk, so it is a copy of a1 (a3) that splits that
/// term's level between two columns and leaves both unresolved (issue 22: an added
/// Markov term with `T_c` = 0.027 s, `q_c` = 1.9e5 ± 1.1e7, had taken a1 to 4.5 ± 154
/// deg^2/h on 5 of 18 real axes). The automatic choice never keeps one: the fit without
/// it is the answer.
fn markov_at_search_limit(f: &ModelFit) -> bool {
    f.markov.is_some_and(|k| k.at_search_limit)
}

/// The candidates of the automatic choice, in order: Markov, sinusoid, both.
const CANDIDATES: [(bool, bool); 3] = [(true, false), (false, true), (true, true)];

/// The automatic model choice (default term set, [`super::TermSet::auto`]): when the
/// fit of eq. 1 (`fit_terms`, with its automatic range) is rejected by the adequacy
/// test, the fit is repeated with a Markov term, then a sinusoid, then both, and the
/// first candidate is kept that
///
/// 1. the adequacy test does not reject, with every added term off the bound and an
///    added Markov term's `T_c` inside its search range (`markov_at_search_limit`), and
/// 2. improves the information criterion: on the same fitted points, Akaike's
///    `AIC = T + 2 p` with `T` the GLS chi-squared of the adequacy test and `p` the
///    parameters fitted (amplitudes and `T_c` / `f_0` counted); when the automatic
///    range has chosen different points for the two fits their chi-squared values are
///    sums over different points and cannot be compared, and the adequacy p-value
///    (calibrated on each fit's own points) must improve instead.
///
/// Why the adequacy test first: a rejected model resolves nothing, so the point of the
/// added term is a model that describes the data; the test is the one the whole fit
/// is judged by. Why the order: one term before two (parsimony), and the Markov term
/// first because a correlated bump or a sensor filter is the commoner misfit of real
/// gyros (issue 11). The added terms are marked ([`MarkovFit::added`]) and named in a
/// [`FitWarning::TermsAdded`]. When no candidate passes, the rejected fit of eq. 1 is
/// returned.
pub(crate) fn choose(
    curve: &Curve,
    opts: &FitOptions,
    fit_terms: &dyn Fn(&Curve, &FitOptions) -> Result<ModelFit>,
) -> Result<ModelFit> {
    let base = fit_terms(curve, opts)?;
    let Some(base_test) = base.adequacy else {
        return Ok(base);
    };
    if !opts.terms.auto || opts.terms.has_extra() {
        return Ok(base);
    }
    if base_test.verdict != Verdict::Rejected {
        return Ok(widened_by_filter(curve, opts, fit_terms, base));
    }
    for (markov, sinusoid) in CANDIDATES {
        let mut o = opts.clone();
        o.terms.markov = markov;
        o.terms.sinusoid = sinusoid;
        o.terms.auto = false;
        let Ok(mut f) = fit_terms(curve, &o) else {
            continue;
        };
        let Some(t) = f.adequacy else {
            continue;
        };
        let off_bound =
            f.markov.is_none_or(|k| !k.at_bound) && f.sinusoid.is_none_or(|s| !s.at_bound);
        if t.verdict != Verdict::Adequate || !off_bound || markov_at_search_limit(&f) {
            continue;
        }
        let same_points = f.n_points == base.n_points && f.tau_range_s == base.tau_range_s;
        let improves = if same_points {
            let aic = |s: f64, n: usize, dof: usize| s + 2.0 * (n - dof) as f64;
            aic(t.statistic, f.n_points, t.dof)
                < aic(base_test.statistic, base.n_points, base_test.dof)
        } else {
            t.p_value > base_test.p_value
        };
        if !improves {
            continue;
        }
        let mut added = Vec::new();
        if let Some(k) = f.markov.as_mut() {
            k.added = true;
            added.push(ExtraTerm::Markov);
        }
        if let Some(s) = f.sinusoid.as_mut() {
            s.added = true;
            added.push(ExtraTerm::Sinusoid);
        }
        f.warnings.insert(
            0,
            FitWarning::TermsAdded {
                terms: added,
                p_value_without: base_test.p_value,
                widened: false,
            },
        );
        return Ok(f);
    }
    Ok(base)
}

/// The second case of the automatic choice: eq. 1 is adequate only because the
/// automatic range left out the short-tau points (a [`FitWarning::RangeChosen`]). A
/// first-order low-pass of the sensor makes its white noise a Gauss-Markov process
/// (IEEE Std 952-1997 Annex C.6), whose Allan variance falls short of `a1 / tau` by
/// about `3 T_c / (2 tau)` of it: at the start the test first accepts, that deficit is
/// still about two standard errors of a1 (and B trades against it), so a1 read from the
/// cut range is biased low. The Markov term describes the deficit at every tau, so the
/// fit with it is tried with its own automatic range; it is kept when it is adequate,
/// its amplitude is off the bound, its `T_c` is filter-like
/// ([`FILTER_T_C_OVER_TAU_MIN`]) and inside its search range (`markov_at_search_limit`),
/// and its range starts earlier (the widest adequate
/// range, as for eq. 1 alone). N is then the white level at `tau >> T_c`.
///
/// Not for a counts readout: there the short-tau shape is the counting error, which the
/// counting model describes and the automatic range leaves to it, and a Markov term
/// would split the white level a1 that the sweep reads.
fn widened_by_filter(
    curve: &Curve,
    opts: &FitOptions,
    fit_terms: &dyn Fn(&Curve, &FitOptions) -> Result<ModelFit>,
    base: ModelFit,
) -> ModelFit {
    if opts.counting.is_some() {
        return base;
    }
    let Some(p_full) = base.warnings.iter().find_map(|w| match w {
        FitWarning::RangeChosen { p_value_full, .. } => Some(*p_value_full),
        _ => None,
    }) else {
        return base;
    };
    let mut o = opts.clone();
    o.terms.markov = true;
    o.terms.auto = false;
    let Ok(mut f) = fit_terms(curve, &o) else {
        return base;
    };
    let adequate = f.adequacy.is_some_and(|a| a.verdict == Verdict::Adequate);
    let filter = f.markov.is_some_and(|k| !k.at_bound && k.filter);
    if !adequate || !filter || markov_at_search_limit(&f) || f.tau_range_s.0 >= base.tau_range_s.0 {
        return base;
    }
    if let Some(k) = f.markov.as_mut() {
        k.added = true;
    }
    f.warnings.insert(
        0,
        FitWarning::TermsAdded {
            terms: vec![ExtraTerm::Markov],
            p_value_without: p_full,
            widened: true,
        },
    );
    f
}
