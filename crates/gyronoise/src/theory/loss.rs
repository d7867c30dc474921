//! Eq. 9 turned around (docs/theory-loss.md): the cavity's round-trip loss Gamma from the
//! sweep's quantum coefficient b1, and, the other way, the intensity or loss that would
//! bring the quantum ARW to a target (the paper's "if the non-quantum part were
//! removed" argument, made a number).
//!
//! Eqs. 8/9 say `a1q = C^2 h nu Gamma / P0` with, for a four-mode gyro,
//! `C = sqrt(2) c / (2 pi K4 L)` (rad/sqrt(s) per sqrt(W/W)), so the quantum part of the
//! sweep `a1 = b0 + b1/P` with P in watts has `b1 = a1q P0 = C^2 h nu Gamma`, and
//!
//! `Gamma = b1 / (C^2 h nu)`.
//!
//! Gamma is linear in b1, so b1's interval maps to Gamma's point for point. The one
//! formula is [`quantum_a1_times_power`], which [`super::quantum_arw`] also uses.

use super::{positive, Arw, DEG_SQRT_H_PER_RAD_SQRT_S};
use crate::error::{Error, Param, Result};
use crate::units::{A1_PAPER_UNIT_DEG2_PER_H, PLANCK_J_S, SPEED_OF_LIGHT_M_PER_S};
use serde::{Deserialize, Serialize};
use statrs::distribution::{ContinuousCDF, Normal};
use std::f64::consts::PI;

/// The cavity as the loss needs it: everything of [`super::Cavity`] but the loss and the
/// power.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LossCavity {
    /// Number of modes: 2 (eq. 6) or 4 (eq. 8).
    pub modes: u32,
    /// Scale factor K (K4 for four modes), pulses per radian.
    pub scale_factor_per_rad: f64,
    /// Round-trip optical path L, m.
    pub path_length_m: f64,
    /// Laser frequency nu, Hz.
    pub frequency_hz: f64,
}

/// `a1q * P0 / Gamma` in deg^2/h * W: the quantum ARW's a1 times the power per mode,
/// per unit round-trip loss. Four modes (eq. 8): `(sqrt(2) c / (2 pi K L))^2 h nu`,
/// times `(10800/pi)^2` for deg^2/h (eq. 9). Two modes (eq. 6 with
/// `2 pi nu / Q = Gamma c / L`): half of it.
///
/// # Errors
/// [`Error::InvalidParameter`] for a non-positive parameter or modes other than 2 or 4.
pub fn quantum_a1_times_power(c: &LossCavity) -> Result<f64> {
    positive(
        Param::ScaleFactor,
        c.scale_factor_per_rad,
        "the scale factor",
    )?;
    positive(Param::PathLength, c.path_length_m, "the path length")?;
    positive(Param::Frequency, c.frequency_hz, "the laser frequency")?;
    let pairs = match c.modes {
        2 => 1.0,
        4 => 2.0,
        m => {
            return Err(Error::invalid(
                Param::Modes,
                m,
                "the formulas are for two-mode (2) and four-mode (4) gyros",
            ))
        }
    };
    let k = SPEED_OF_LIGHT_M_PER_S / (2.0 * PI * c.scale_factor_per_rad * c.path_length_m);
    let rad2_per_s = pairs * k * k * PLANCK_J_S * c.frequency_hz;
    Ok(rad2_per_s * DEG_SQRT_H_PER_RAD_SQRT_S * DEG_SQRT_H_PER_RAD_SQRT_S)
}

/// The round-trip loss read from b1, with its interval.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LossEstimate {
    /// Round-trip loss Gamma (fraction).
    pub gamma: f64,
    /// Lower end of the interval (from b1's), or `None` without b1's standard error.
    /// Clipped at 0 (a loss is not negative).
    pub low: Option<f64>,
    /// Upper end of the interval.
    pub high: Option<f64>,
    /// Two-sided confidence level of the interval.
    pub confidence: f64,
    /// The cavity quality factor `Q = 2 pi nu L / (Gamma c)`.
    pub q_factor: f64,
}

fn check_confidence(confidence: f64) -> Result<()> {
    if confidence.is_finite() && confidence > 0.0 && confidence < 1.0 {
        Ok(())
    } else {
        Err(Error::invalid(
            Param::Confidence,
            confidence,
            "the confidence level must be between 0 and 1",
        ))
    }
}

/// The round-trip loss from b1 (1e-8 deg^2/h * W; b1 of a sweep whose intensity is in
/// watts per mode), with the normal interval `b1 +- z se` at `confidence` mapped through
/// the linear relation when `b1_stderr` is given.
///
/// # Errors
/// [`Error::InvalidParameter`] for a non-positive b1, a negative or non-finite standard
/// error, a confidence outside (0, 1), or a bad cavity (see [`quantum_a1_times_power`]).
///
/// # Examples
/// ```
/// use gyronoise::theory::loss::{loss_from_b1, LossCavity};
/// let c = LossCavity { modes: 4, scale_factor_per_rad: 1.38e5, path_length_m: 0.26,
///                      frequency_hz: 4.74e14 };
/// let g = loss_from_b1(&c, 1.313, None, 0.95).unwrap();
/// assert!((g.gamma - 0.001).abs() < 1e-6);
/// ```
pub fn loss_from_b1(
    c: &LossCavity,
    b1_1e8_deg2_per_h_w: f64,
    b1_stderr: Option<f64>,
    confidence: f64,
) -> Result<LossEstimate> {
    positive(Param::B1, b1_1e8_deg2_per_h_w, "b1")?;
    check_confidence(confidence)?;
    let per_loss = quantum_a1_times_power(c)? / A1_PAPER_UNIT_DEG2_PER_H;
    let gamma = b1_1e8_deg2_per_h_w / per_loss;
    let (low, high) = match b1_stderr {
        None => (None, None),
        Some(se) => {
            if !(se.is_finite() && se >= 0.0) {
                return Err(Error::invalid(
                    Param::Named("b1_stderr"),
                    se,
                    "the standard error must be finite and >= 0",
                ));
            }
            let z = Normal::standard().inverse_cdf(0.5 + confidence / 2.0);
            (
                Some(((b1_1e8_deg2_per_h_w - z * se) / per_loss).max(0.0)),
                Some((b1_1e8_deg2_per_h_w + z * se) / per_loss),
            )
        }
    };
    Ok(LossEstimate {
        gamma,
        low,
        high,
        confidence,
        q_factor: 2.0 * PI * c.frequency_hz * c.path_length_m / (gamma * SPEED_OF_LIGHT_M_PER_S),
    })
}

/// The quantum ARW of a cavity of loss `gamma` at power per mode `power_w`: eq. 8/9
/// through [`quantum_a1_times_power`].
///
/// # Errors
/// [`Error::InvalidParameter`] for a loss outside (0, 1), a non-positive power or a bad
/// cavity.
pub fn quantum_arw_of_loss(c: &LossCavity, gamma: f64, power_w: f64) -> Result<Arw> {
    check_loss(gamma)?;
    positive(Param::Power, power_w, "the power per mode")?;
    let a1_deg2_per_h = quantum_a1_times_power(c)? * gamma / power_w;
    Ok(Arw::from_rad_per_sqrt_s(
        a1_deg2_per_h.sqrt() / DEG_SQRT_H_PER_RAD_SQRT_S,
    ))
}

pub(super) fn check_loss(g: f64) -> Result<()> {
    if g.is_finite() && g > 0.0 && g < 1.0 {
        Ok(())
    } else {
        Err(Error::invalid(
            Param::Loss,
            g,
            "the round-trip loss is a fraction between 0 and 1",
        ))
    }
}

/// What it takes to bring the ARW to a target `N` (deg/sqrt(h)).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TargetReach {
    /// The target ARW, deg/sqrt(h).
    pub target_arw_deg_per_sqrt_h: f64,
    /// The loss Gamma at which the quantum part alone equals the target at the given
    /// power per mode (`Gamma = N^2 P0 / (a1q P0 / Gamma)`); `None` without a power, or
    /// when it would be 1 or more.
    pub loss_for_target: Option<f64>,
    /// The intensity (b1's unit of P) at which the quantum part alone equals the target:
    /// `P = b1 / N^2` (the non-quantum part removed); `None` without b1.
    pub intensity_quantum_only: Option<f64>,
    /// The intensity at which `b0 + b1/P` equals the target: `P = b1 / (N^2 - b0)`;
    /// `None` without b0 and b1, or when b0 alone is at or above the target (no
    /// intensity reaches it).
    pub intensity_with_b0: Option<f64>,
}

/// The reverse of [`loss_from_b1`]: from a target ARW, the loss (at `power_w`) or the
/// intensity (from `b1`, with `b0` when given) that reaches it.
///
/// # Errors
/// [`Error::InvalidParameter`] for a non-positive target, power or b1, a negative b0, or
/// a bad cavity.
///
/// # Examples
/// ```
/// use gyronoise::theory::loss::{reach_target, LossCavity};
/// let c = LossCavity { modes: 4, scale_factor_per_rad: 1.38e5, path_length_m: 0.26,
///                      frequency_hz: 4.74e14 };
/// let r = reach_target(&c, 2.5624e-4, Some(0.2), None, None).unwrap();
/// assert!((r.loss_for_target.unwrap() - 0.001).abs() < 1e-6);
/// ```
pub fn reach_target(
    c: &LossCavity,
    target_arw_deg_per_sqrt_h: f64,
    power_w: Option<f64>,
    b1_1e8_deg2_per_h_per_p: Option<f64>,
    b0_1e8_deg2_per_h: Option<f64>,
) -> Result<TargetReach> {
    positive(Param::Arw, target_arw_deg_per_sqrt_h, "the target ARW")?;
    let n2 = target_arw_deg_per_sqrt_h.powi(2) / A1_PAPER_UNIT_DEG2_PER_H;
    let per_loss = quantum_a1_times_power(c)? / A1_PAPER_UNIT_DEG2_PER_H;
    let loss_for_target = match power_w {
        None => None,
        Some(p) => {
            positive(Param::Power, p, "the power per mode")?;
            Some(n2 * p / per_loss).filter(|g| *g < 1.0)
        }
    };
    if let Some(b1) = b1_1e8_deg2_per_h_per_p {
        positive(Param::B1, b1, "b1")?;
    }
    if let Some(b0) = b0_1e8_deg2_per_h {
        if !(b0.is_finite() && b0 >= 0.0) {
            return Err(Error::invalid(Param::B0, b0, "b0 must be finite and >= 0"));
        }
    }
    let intensity_quantum_only = b1_1e8_deg2_per_h_per_p.map(|b1| b1 / n2);
    let intensity_with_b0 = match (b1_1e8_deg2_per_h_per_p, b0_1e8_deg2_per_h) {
        (Some(b1), Some(b0)) if b0 < n2 => Some(b1 / (n2 - b0)),
        _ => None,
    };
    Ok(TargetReach {
        target_arw_deg_per_sqrt_h,
        loss_for_target,
        intensity_quantum_only,
        intensity_with_b0,
    })
}

/// One `theory loss` question, as every front end asks it: the cavity, and b1 (for the
/// loss) and/or a target ARW (for what reaches it).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LossRequest {
    /// The cavity.
    pub cavity: LossCavity,
    /// The laser's vacuum wavelength, nm (the cavity's frequency is `c / wavelength`).
    pub wavelength_nm: f64,
    /// The sweep's b1, 1e-8 deg^2/h W (P in watts per mode).
    pub b1_1e8_deg2_per_h_w: Option<f64>,
    /// Its standard error (same unit): gives Gamma's interval.
    pub b1_stderr: Option<f64>,
    /// Two-sided confidence of Gamma's interval.
    pub confidence: f64,
    /// A target ARW N, deg/sqrt(h).
    pub target_arw_deg_per_sqrt_h: Option<f64>,
    /// Power per mode P0, W (with the target: the loss that reaches it).
    pub power_w: Option<f64>,
    /// The sweep's b0, 1e-8 deg^2/h (with the target and b1).
    pub b0_1e8_deg2_per_h: Option<f64>,
}

/// The answer to a [`LossRequest`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LossAnswer {
    /// The question.
    pub request: LossRequest,
    /// The loss from b1, when b1 was given.
    pub loss: Option<LossEstimate>,
    /// What reaches the target, when one was given.
    pub target: Option<TargetReach>,
}

/// The cavity of four or two modes at a wavelength.
pub fn cavity(
    modes: u32,
    scale_factor_per_rad: f64,
    path_length_m: f64,
    wavelength_nm: f64,
) -> LossCavity {
    LossCavity {
        modes,
        scale_factor_per_rad,
        path_length_m,
        frequency_hz: super::frequency_from_wavelength_nm(wavelength_nm),
    }
}

/// Answers `r`: [`loss_from_b1`] when b1 is given, [`reach_target`] when a target is.
///
/// # Errors
/// Those of [`loss_from_b1`] and [`reach_target`]; [`Error::InvalidParameter`] when
/// neither b1 nor a target is given, or a target has neither a power nor b1.
pub fn answer(r: &LossRequest) -> Result<LossAnswer> {
    let (b1, target) = (r.b1_1e8_deg2_per_h_w, r.target_arw_deg_per_sqrt_h);
    if b1.is_none() && target.is_none() {
        return Err(Error::invalid(
            Param::B1,
            "(none)",
            "give b1 (the loss from it) or a target ARW (what reaches it)",
        ));
    }
    if let (Some(n), None, None) = (target, r.power_w, b1) {
        return Err(Error::invalid(
            Param::Arw,
            n,
            "a target needs the power per mode (the loss that reaches it) or b1 (the intensity)",
        ));
    }
    let loss = match b1 {
        Some(b1) => Some(loss_from_b1(&r.cavity, b1, r.b1_stderr, r.confidence)?),
        None => None,
    };
    let target = match target {
        Some(n) => Some(reach_target(
            &r.cavity,
            n,
            r.power_w,
            b1,
            r.b0_1e8_deg2_per_h,
        )?),
        None => None,
    };
    Ok(LossAnswer {
        request: *r,
        loss,
        target,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::theory::{quantum_arw, Cavity, Losses};

    fn gyro1() -> LossCavity {
        LossCavity {
            modes: 4,
            scale_factor_per_rad: 1.38e5,
            path_length_m: 0.26,
            frequency_hz: 4.74e14,
        }
    }

    /// The paper's gyro 1 (eq. 9 and the text after it): Gamma = 0.001, P0 = 0.2 W give
    /// sqrt(a1q) = 2.56e-4 deg/sqrt(h) (printed 2.5e-4), i.e. b1 = 1.313e-8 deg^2/h W.
    #[test]
    fn gyro1_both_ways() {
        let fwd = quantum_arw_of_loss(&gyro1(), 0.001, 0.2).unwrap();
        assert_eq!(format!("{:.2e}", fwd.arw_deg_per_sqrt_h), "2.56e-4");
        let b1 = fwd.a1_1e8_deg2_per_h * 0.2;
        assert_eq!(format!("{b1:.3}"), "1.313");
        let back = loss_from_b1(&gyro1(), b1, None, 0.95).unwrap();
        assert!((back.gamma / 0.001 - 1.0).abs() < crate::prec::EXACT_F64_REL);
        let r = reach_target(&gyro1(), fwd.arw_deg_per_sqrt_h, Some(0.2), Some(b1), None).unwrap();
        assert!((r.loss_for_target.unwrap() / 0.001 - 1.0).abs() < 1e-12);
        assert!((r.intensity_quantum_only.unwrap() / 0.2 - 1.0).abs() < 1e-12);
    }

    /// The same numbers as the forward calculator, which has its own test against eq. 6/8.
    #[test]
    fn agrees_with_quantum_arw() {
        for modes in [2, 4] {
            let c = Cavity {
                modes,
                scale_factor_per_rad: 1.38e5,
                path_length_m: 0.26,
                losses: Losses::Loss(0.0023),
                power_w: 0.7,
                frequency_hz: 4.74e14,
            };
            let a = quantum_arw(&c).unwrap();
            let b = quantum_arw_of_loss(&LossCavity { modes, ..gyro1() }, 0.0023, 0.7).unwrap();
            assert!((a.arw_deg_per_sqrt_h / b.arw_deg_per_sqrt_h - 1.0).abs() < 1e-12);
        }
    }

    /// Hand-computed: C^2 h nu with C = sqrt(2) c / (2 pi K4 L) in rad, times (10800/pi)^2.
    #[test]
    fn hand_computed_constant_and_interval() {
        let c = 299_792_458.0_f64;
        let k = 2f64.sqrt() * c / (2.0 * PI * 1.38e5 * 0.26);
        let want = k * k * 6.626_070_15e-34 * 4.74e14 * (10800.0 / PI).powi(2);
        let got = quantum_a1_times_power(&gyro1()).unwrap();
        assert!((got / want - 1.0).abs() < 1e-14);
        let e = loss_from_b1(&gyro1(), 2.0, Some(0.5), 0.95).unwrap();
        let z = 1.959_963_984_540_054;
        let per = want / 1e-8;
        assert!((e.low.unwrap() - (2.0 - z * 0.5) / per).abs() < 1e-15);
        assert!((e.high.unwrap() - (2.0 + z * 0.5) / per).abs() < 1e-15);
        // An interval reaching below zero is clipped.
        let e = loss_from_b1(&gyro1(), 1.0, Some(1.0), 0.95).unwrap();
        assert_eq!(e.low, Some(0.0));
    }

    #[test]
    fn target_with_b0() {
        // a1 = 14 + 5/P (1e-8 deg^2/h); target a1 = 20 => P = 5/6.
        let n = (20e-8f64).sqrt();
        let r = reach_target(&gyro1(), n, None, Some(5.0), Some(14.0)).unwrap();
        assert!((r.intensity_with_b0.unwrap() - 5.0 / 6.0).abs() < 1e-12);
        assert!((r.intensity_quantum_only.unwrap() - 0.25).abs() < 1e-12);
        assert_eq!(r.loss_for_target, None);
        // b0 alone above the target: no intensity reaches it.
        let r = reach_target(&gyro1(), n, None, Some(5.0), Some(25.0)).unwrap();
        assert_eq!(r.intensity_with_b0, None);
    }

    #[test]
    fn bad_values_are_named() {
        let e = loss_from_b1(&gyro1(), -1.0, None, 0.95)
            .unwrap_err()
            .to_string();
        assert!(e.contains("b1"), "{e}");
        let e = loss_from_b1(&gyro1(), 1.0, Some(f64::NAN), 0.95)
            .unwrap_err()
            .to_string();
        assert!(e.contains("b1_stderr"), "{e}");
        let e = loss_from_b1(&gyro1(), 1.0, None, 1.5)
            .unwrap_err()
            .to_string();
        assert!(e.contains("confidence"), "{e}");
    }
}
