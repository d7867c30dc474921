//! Noise-dependent bias factors of the total family and Thêo1 (NIST SP 1065 §5.2.11–5.2.15).
//!
//! The estimators in this crate return the uncorrected statistic, as Stable32 prints it by
//! default. [`bias_factor`] gives `B = E[statistic] / E[reference variance]` for a power-law
//! noise `S_y(f) ~ f^alpha` (alpha = 2 white PM, 1 flicker PM, 0 white FM, -1 flicker FM,
//! -2 random-walk FM, -3 flicker-walk FM, -4 random-run FM); the bias-corrected value is
//! `statistic / B`. The reference variance is AVAR for TOTVAR and Thêo1, MVAR for MTOTVAR,
//! TVAR for TTOTVAR and HVAR for HTOTVAR. Estimators without a known bias return 1.

use super::{Curve, CurvePoint, Estimator};

/// Bias factor `B` (see the module docs) of `estimator` at averaging factor `m` on a record
/// of `n` rate samples, for noise exponent `alpha`:
///
/// - TOTVAR (SP 1065 §5.2.11): `B = 1 - a (tau / T)` with `T = n tau0` the record length,
///   `a` = 0 (white FM), `1 / (3 ln 2)` = 0.481 (flicker FM), 0.750 (random-walk FM); 0 for
///   the PM noises, for which SP 1065 gives no correction.
/// - MTOTVAR and TTOTVAR (SP 1065 §5.2.12–13): `B = a` = 0.94 (white PM), 0.83 (flicker PM),
///   0.73 (white FM), 0.70 (flicker FM), 0.69 (random-walk FM).
/// - HTOTVAR (SP 1065 §5.2.14): `B = 1 + a`, `a` = -0.005 (white FM), -0.149 (flicker FM),
///   -0.229 (random-walk FM), -0.283 (flicker-walk FM), -0.321 (random-run FM); no
///   correction for PM noises and none at m = 1 (where HTOTVAR is the overlapping HVAR).
/// - Thêo1 (SP 1065 §5.2.15): `AVAR / Theo1 = a + b / tau^c` with `tau = 0.75 m` (in units
///   of tau0) and (a, b, c) = (0.09, 0.74, 0.40) white PM, (0.14, 0.82, 0.30) flicker PM,
///   (1, 0, 0) white FM, (1.87, -1.035, 0.02) flicker FM, (2.70, -1.53, 0.85) random-walk
///   FM; `B = 1 / (a + b / tau^c)`.
///
/// Noise types outside an estimator's table (for example alpha = -3 for MTOTVAR) return
/// the factor of the nearest tabulated type.
///
/// Checked against Stable32: MTOTDEV/TTOTDEV with white FM (0.73) and HTOTDEV with white FM
/// (0.995) reproduce Stable32's bias-corrected PHASE.DAT tables; Thêo1 with white PM
/// matches the analytic white-PM ratio to 3 % for m <= 400 (3.3 % at
/// m = 1000; the fit is empirical). Stable32's bias-corrected Thêo1 for
/// alpha = 1 instead applies a tau-independent AVAR/Theo1 = 0.6028 (its `phase_dat_theo1.txt`),
/// which the SP 1065 fit above does not reproduce.
///
/// # Examples
/// ```
/// use gyronoise::variance::bias_factor;
/// use gyronoise::Estimator;
/// assert_eq!(bias_factor(Estimator::Mtotdev, 0, 10, 1000), 0.73);
/// assert_eq!(bias_factor(Estimator::Oavar, 0, 10, 1000), 1.0);
/// ```
pub fn bias_factor(estimator: Estimator, alpha: i32, m: usize, n: usize) -> f64 {
    match estimator {
        Estimator::Totdev => {
            let a = match alpha {
                a if a >= 0 => 0.0,
                -1 => 1.0 / (3.0 * std::f64::consts::LN_2),
                _ => 0.75,
            };
            1.0 - a * m as f64 / n.max(1) as f64
        }
        Estimator::Mtotdev | Estimator::Ttotdev => match alpha {
            a if a >= 2 => 0.94,
            1 => 0.83,
            0 => 0.73,
            -1 => 0.70,
            _ => 0.69,
        },
        Estimator::Htotdev => {
            if m <= 1 {
                return 1.0;
            }
            1.0 + match alpha {
                a if a >= 1 => 0.0,
                0 => -0.005,
                -1 => -0.149,
                -2 => -0.229,
                -3 => -0.283,
                _ => -0.321,
            }
        }
        Estimator::Theo1 => {
            let (a, b, c) = match alpha {
                a if a >= 2 => (0.09, 0.74, 0.40),
                1 => (0.14, 0.82, 0.30),
                0 => (1.0, 0.0, 0.0),
                -1 => (1.87, -1.035, 0.02),
                _ => (2.70, -1.53, 0.85),
            };
            let tau = 0.75 * m as f64;
            1.0 / (a + b / tau.powf(c))
        }
        _ => 1.0,
    }
}

/// Applies [`bias_factor`] to every point of a curve whose noise exponent is known
/// (filled by [`crate::confidence::annotate`]): the variance is divided by the factor,
/// and the deviation and its confidence bounds by its square root. Points without an
/// alpha are left as they are. Returns the number of points corrected.
pub fn apply_bias_correction(curve: &mut Curve) -> usize {
    correct_points(curve.estimator, curve.n_samples, &mut curve.points)
}

/// [`apply_bias_correction`] on some points of a curve of `estimator` on `n` samples.
pub(crate) fn correct_points(estimator: Estimator, n: usize, points: &mut [CurvePoint]) -> usize {
    let mut corrected = 0;
    for p in points {
        let Some(alpha) = p.alpha else { continue };
        let f = bias_factor(estimator, alpha, p.m, n);
        if !(f.is_finite() && f > 0.0) || f == 1.0 {
            continue;
        }
        let s = f.sqrt();
        p.variance /= f;
        p.deviation /= s;
        p.ci_low = p.ci_low.map(|v| v / s);
        p.ci_high = p.ci_high.map(|v| v / s);
        corrected += 1;
    }
    corrected
}

#[cfg(test)]
mod tests {
    use super::*;

    /// For white PM (unit variance, independent x), E[Theo1] and AVAR(0.75 m tau0) are
    /// known exactly: each Thêo1 term with span j = m/2 - d has variance 4 (6 for j = m/2),
    /// and AVAR(tau) = 3 / tau^2. Their ratio must agree with SP 1065's fit.
    #[test]
    fn theo1_white_pm_matches_analytic_ratio() {
        // The fit drifts away slowly at long tau (3.3 % at m = 1000), so m <= 400 here.
        for m in [10usize, 20, 50, 100, 400] {
            let h = m / 2;
            let mut s = 6.0 / h as f64;
            for j in 1..h {
                s += 4.0 / j as f64;
            }
            let theo = s / (0.75 * (m * m) as f64);
            let tau = 0.75 * m as f64;
            let avar = 3.0 / (tau * tau);
            let b = bias_factor(Estimator::Theo1, 2, m, 100_000);
            assert!(
                ((theo / avar) / b - 1.0).abs() < crate::prec::BIAS_FIT_REL,
                "m={m}: {} vs {b}",
                theo / avar
            );
        }
    }

    #[test]
    fn totvar_factor_and_identity() {
        assert_eq!(bias_factor(Estimator::Totdev, 0, 100, 1000), 1.0);
        let b = bias_factor(Estimator::Totdev, -2, 100, 1000);
        assert!((b - 0.925).abs() < crate::prec::EXACT_F64_REL);
        assert_eq!(bias_factor(Estimator::Htotdev, 0, 1, 1000), 1.0);
        assert_eq!(bias_factor(Estimator::Htotdev, 0, 2, 1000), 0.995);
        assert_eq!(bias_factor(Estimator::Mdev, -1, 3, 1000), 1.0);
    }
}
