//! Does the model describe the Allan points? A goodness-of-fit test for every fit.
//!
//! **Statistic**: the generalized chi-squared `T = r^T C^-1 r` of the residuals
//! `r = y - model` of the fitted points, with `C` the covariance of the Allan points
//! under the fitted model (`gls::points_covariance`: exact for white rate and
//! white angle noise, the Greenhall–Riley edf on the diagonal for the other terms).
//! Under the model, `T` is about chi-squared with `n - p` degrees of freedom (`n`
//! points, `p` coefficients fitted off the bound).
//!
//! **Reference distribution**: chi-squared(`n - p`) for the least-squares fit; when the
//! parametric bootstrap runs ([`crate::fit::fit`]), the distribution of the same
//! statistic over the replicates, which accounts for the skewness of Allan variance
//! estimates with few degrees of freedom, the refitted covariance and the bound (the
//! p-value is then `(1 + #{T* >= T}) / (B + 1)`, Davison & Hinkley 1997, eq. 4.11).
//!
//! **Level** [`ADEQUACY_LEVEL`] = 1 %: a rejection withdraws every "resolved" mark, so
//! a false alarm costs the user all the numbers of a good record, and the test is run
//! once per candidate range and model by the automatic choices; the misfits this test is
//! for (sensor filters, output steps, bumps) give p-values far below 1e-6 on records
//! of 1e5 samples and more (reduced chi-squared in the hundreds), so the lower level
//! loses little power where it matters. The false rejection rate on records of the
//! model itself is measured by the `adequacy` example (see docs/fit.md).

use super::gls::{points_covariance, OtherEdf};
use super::warnings::ResidualRegion;
use super::NoiseModel;
use crate::variance::{Curve, CurvePoint};
use serde::{Deserialize, Serialize};
use statrs::distribution::{ChiSquared, ContinuousCDF};

/// Level of the adequacy test: the model is rejected when `p < ADEQUACY_LEVEL`.
pub const ADEQUACY_LEVEL: f64 = 0.01;

/// The verdict of the adequacy test.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Verdict {
    /// The model describes the points (p >= [`ADEQUACY_LEVEL`]).
    Adequate,
    /// It does not: no coefficient is resolved.
    Rejected,
}

impl Verdict {
    /// The name in JSON and tables.
    pub fn name(self) -> &'static str {
        match self {
            Verdict::Adequate => "adequate",
            Verdict::Rejected => "rejected",
        }
    }
}

/// The reference distribution of the p-value.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Reference {
    /// Chi-squared with `dof` degrees of freedom.
    ChiSquared,
    /// The statistic over the bootstrap replicates.
    Bootstrap,
}

impl Reference {
    /// The name in tables and the report (`chi-squared`, `bootstrap`).
    pub fn name(self) -> &'static str {
        match self {
            Reference::ChiSquared => "chi-squared",
            Reference::Bootstrap => "bootstrap",
        }
    }
}

/// The result of the adequacy test.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Adequacy {
    /// `T = r^T C^-1 r`.
    pub statistic: f64,
    /// Degrees of freedom, points minus fitted coefficients off the bound.
    pub dof: usize,
    /// The p-value.
    pub p_value: f64,
    /// Adequate or rejected at [`ADEQUACY_LEVEL`].
    pub verdict: Verdict,
    /// Where the p-value comes from.
    pub reference: Reference,
    /// Where the standardized residuals are largest (the run of same-sign residuals
    /// around the largest one).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub region: Option<ResidualRegion>,
}

impl Adequacy {
    /// The verdict of p-value `p`.
    pub fn verdict_of(p: f64) -> Verdict {
        if p < ADEQUACY_LEVEL {
            Verdict::Rejected
        } else {
            Verdict::Adequate
        }
    }

    /// The test with the p-value from the bootstrap replicates' statistics.
    pub fn with_bootstrap(mut self, replicate_statistics: &[f64]) -> Adequacy {
        let b = replicate_statistics.len();
        if b == 0 {
            return self;
        }
        let above = replicate_statistics
            .iter()
            .filter(|&&t| t >= self.statistic)
            .count();
        self.p_value = (1 + above) as f64 / (b + 1) as f64;
        self.verdict = Adequacy::verdict_of(self.p_value);
        self.reference = Reference::Bootstrap;
        self
    }
}

/// The adequacy test of `model` on the points `pts` of `curve`, with `n_params`
/// coefficients fitted; `None` when the covariance is not positive definite or no
/// degree of freedom is left.
pub(crate) fn test(
    model: &NoiseModel,
    curve: &Curve,
    pts: &[&CurvePoint],
    n_params: usize,
) -> Option<Adequacy> {
    let n = pts.len();
    if n <= n_params {
        return None;
    }
    let dof = n - n_params;
    let oc = OtherEdf::new(curve, pts);
    let c = points_covariance(model, curve, pts, &oc);
    let r: Vec<f64> = pts
        .iter()
        .map(|p| p.variance - model.avar(p.tau_s))
        .collect();
    // Scale to the correlation matrix for conditioning, as the GLS does.
    let sd: Vec<f64> = (0..n).map(|i| c[(i, i)].sqrt()).collect();
    if sd.iter().any(|s| !(s.is_finite() && *s > 0.0)) {
        return None;
    }
    let k = nalgebra::DMatrix::from_fn(n, n, |i, j| c[(i, j)] / (sd[i] * sd[j]));
    let chol = k.cholesky()?;
    let z = nalgebra::DVector::from_iterator(n, (0..n).map(|i| r[i] / sd[i]));
    let w = chol.l().solve_lower_triangular(&z)?;
    let statistic = w.norm_squared();
    if !statistic.is_finite() {
        return None;
    }
    let p_value = ChiSquared::new(dof as f64).ok()?.sf(statistic);
    let zs: Vec<f64> = z.iter().copied().collect();
    Some(Adequacy {
        statistic,
        dof,
        p_value,
        verdict: Adequacy::verdict_of(p_value),
        reference: Reference::ChiSquared,
        region: worst_run(&zs, 1.0).map(|(lo, hi)| ResidualRegion {
            tau_from_s: pts[lo].tau_s,
            tau_to_s: pts[hi].tau_s,
            data_above: zs[lo] > 0.0,
            max_z: zs[lo..=hi].iter().fold(0.0, |m: f64, z| m.max(z.abs())),
        }),
    })
}

/// The indices `(first, last)` of the run of same-sign standardized residuals with
/// `|z| > threshold` around the largest one (the largest alone when no neighbour
/// passes).
pub(crate) fn worst_run(z: &[f64], threshold: f64) -> Option<(usize, usize)> {
    let (imax, zmax) = z
        .iter()
        .copied()
        .enumerate()
        .max_by(|a, b| a.1.abs().total_cmp(&b.1.abs()))?;
    let same = |i: usize| z[i].signum() == zmax.signum() && z[i].abs() > threshold;
    let mut lo = imax;
    while lo > 0 && same(lo - 1) {
        lo -= 1;
    }
    let mut hi = imax;
    while hi + 1 < z.len() && same(hi + 1) {
        hi += 1;
    }
    Some((lo, hi))
}
