//! Weighted and generalized linear least squares on the terms of eq. 1: the whitened
//! system, the SVD solution on unit-norm columns, the covariance `(A^T W A)^-1`, the
//! exact non-negative solution by subsets, and the judgement of each coefficient.

use super::warnings::{FitWarning, Unresolved};
use super::{Coefficient, Term, RESOLVED_Z};
use crate::error::{Error, Result};
use nalgebra::{DMatrix, DVector};

use crate::prec::{GLS_RIDGE, LSQ_RCOND};

/// The active terms of a solution.
pub(crate) struct Solution {
    /// (term index, value) of the active terms.
    pub(crate) coef: Vec<(usize, f64)>,
}

/// The whitened least-squares system `|b - A c|^2` over every column of the design: rows of the
/// design and the data multiplied by the square roots of the weights (diagonal
/// weighting), or by the inverse Cholesky factor of the covariance (GLS).
pub(crate) struct System {
    /// Whitened design, n x (the design's columns).
    pub(crate) a: DMatrix<f64>,
    /// Whitened data.
    pub(crate) b: DVector<f64>,
}

impl System {
    /// Rows scaled by the square roots of the weights `w`.
    pub(crate) fn diagonal(design: &DMatrix<f64>, y: &[f64], w: &[f64]) -> System {
        let n = y.len();
        System {
            a: DMatrix::from_fn(n, design.ncols(), |i, j| design[(i, j)] * w[i].sqrt()),
            b: DVector::from_iterator(n, (0..n).map(|i| y[i] * w[i].sqrt())),
        }
    }

    /// Whitening by the covariance `c`: `L^-1 A`, `L^-1 y` with `L` the Cholesky factor
    /// of the correlation matrix after scaling by the standard deviations (for
    /// conditioning), or `None` when `c` is not positive definite.
    pub(crate) fn generalized(
        design: &DMatrix<f64>,
        y: &[f64],
        c: &DMatrix<f64>,
    ) -> Option<System> {
        let n = y.len();
        let sd: Vec<f64> = (0..n).map(|i| c[(i, i)].sqrt()).collect();
        if sd.iter().any(|s| !(s.is_finite() && *s > 0.0)) {
            return None;
        }
        let mut k = DMatrix::from_fn(n, n, |i, j| c[(i, j)] / (sd[i] * sd[j]));
        for i in 0..n {
            k[(i, i)] += GLS_RIDGE;
        }
        let l = k.cholesky()?.l();
        let a0 = DMatrix::from_fn(n, design.ncols(), |i, j| design[(i, j)] / sd[i]);
        let b0 = DVector::from_iterator(n, (0..n).map(|i| y[i] / sd[i]));
        let a = l.solve_lower_triangular(&a0)?;
        let b = l.solve_lower_triangular(&b0)?;
        (a.iter().all(|v| v.is_finite()) && b.iter().all(|v| v.is_finite()))
            .then_some(System { a, b })
    }

    /// The whitened residual sum of squares of a solution (the weighted / generalized
    /// chi-squared).
    pub(crate) fn residual_ss(&self, sol: &Solution) -> f64 {
        let mut r = self.b.clone();
        for &(j, c) in &sol.coef {
            r.axpy(-c, &self.a.column(j), 1.0);
        }
        r.norm_squared()
    }
}

/// Least squares on the terms `cols` of the whitened system, by SVD of the
/// column-normalised design. Returns the coefficients in `cols` order and the residual
/// sum of squares.
pub(crate) fn wls(cols: &[usize], sys: &System) -> Result<(Vec<f64>, f64)> {
    let (a, norms) = scaled_design(cols, sys);
    let svd = a.clone().svd(true, true);
    let x = svd
        .solve(&sys.b, LSQ_RCOND * svd.singular_values.max())
        .map_err(|e| Error::Numerical(format!("least squares failed: {e}")))?;
    let r = &a * &x - &sys.b;
    let coef = (0..cols.len()).map(|k| x[k] / norms[k]).collect();
    Ok((coef, r.norm_squared()))
}

fn scaled_design(cols: &[usize], sys: &System) -> (DMatrix<f64>, Vec<f64>) {
    let n = sys.a.nrows();
    let mut a = DMatrix::from_fn(n, cols.len(), |i, k| sys.a[(i, cols[k])]);
    let mut norms = vec![1.0; cols.len()];
    for (k, norm) in norms.iter_mut().enumerate() {
        let nk = a.column(k).norm();
        if nk > 0.0 {
            a.column_mut(k).scale_mut(1.0 / nk);
            *norm = nk;
        }
    }
    (a, norms)
}

/// `(A^T W A)^-1` (or `(A^T C^-1 A)^-1`) for the terms `cols`.
pub(crate) fn covariance(cols: &[usize], sys: &System) -> Result<DMatrix<f64>> {
    let (a, norms) = scaled_design(cols, sys);
    let ata = a.transpose() * &a;
    let inv = ata.try_inverse().ok_or_else(|| {
        Error::Numerical("singular fit: the terms are not separable on this tau range".into())
    })?;
    Ok(DMatrix::from_fn(cols.len(), cols.len(), |i, j| {
        inv[(i, j)] / (norms[i] * norms[j])
    }))
}

/// NNLS by exhaustive search over subsets of `requested` (exact for at most five terms),
/// or plain least squares when `nonneg` is off.
pub(crate) fn solve_constrained(
    requested: &[usize],
    nonneg: bool,
    sys: &System,
) -> Result<Solution> {
    if !nonneg {
        let (c, _) = wls(requested, sys)?;
        return Ok(Solution {
            coef: requested.iter().copied().zip(c).collect(),
        });
    }
    // A feasible unconstrained optimum is the constrained one (the problem is convex);
    // only otherwise are the subsets searched.
    if let Ok((c, _)) = wls(requested, sys) {
        if c.iter().all(|&v| v >= 0.0) {
            return Ok(Solution {
                coef: requested.iter().copied().zip(c).collect(),
            });
        }
    }
    let mut best: Option<(f64, Solution)> = None;
    for mask in 1u32..(1 << requested.len()) {
        let cols: Vec<usize> = (0..requested.len())
            .filter(|k| mask & (1 << k) != 0)
            .map(|k| requested[k])
            .collect();
        let Ok((c, ssr)) = wls(&cols, sys) else {
            continue;
        };
        if c.iter().any(|&v| v < 0.0) {
            continue;
        }
        if best.as_ref().is_none_or(|(b, _)| ssr < *b) {
            best = Some((
                ssr,
                Solution {
                    coef: cols.into_iter().zip(c).collect(),
                },
            ));
        }
    }
    best.map(|(_, s)| s)
        .ok_or_else(|| Error::Numerical("no non-negative solution of the model fit".into()))
}

/// The coefficients from their values (`None`: held at the bound) and standard errors,
/// with a warning for every unresolved one.
pub(crate) fn judge(
    values: &[(usize, Option<f64>)],
    stderr: &[Option<f64>],
) -> ([Coefficient; 5], Vec<FitWarning>) {
    let mut coefficients = [Coefficient {
        value: None,
        stderr: None,
        resolved: false,
        at_bound: false,
        fixed: false,
    }; 5];
    let mut warnings = Vec::new();
    for (&(j, value), &stderr) in values.iter().zip(stderr) {
        let (value, at_bound) = match value {
            Some(v) => (v, false),
            None => (0.0, true),
        };
        let resolved = !at_bound && stderr.is_some_and(|s| value.abs() > RESOLVED_Z * s);
        if !resolved {
            let why = if at_bound {
                Unresolved::AtBound
            } else {
                Unresolved::IntervalIncludesZero {
                    value,
                    stderr: stderr.unwrap_or(f64::NAN),
                }
            };
            warnings.push(FitWarning::Unresolved {
                term: Term::from_index(j),
                why,
            });
        }
        coefficients[j] = Coefficient {
            value: Some(value),
            stderr,
            resolved,
            at_bound,
            fixed: false,
        };
    }
    (coefficients, warnings)
}
