//! Theory calculators (docs/conventions.md §7): the quantum-limited ARW of a ring laser gyro
//! (eqs. 4–9) and the lock-in ARW of a mechanically dithered gyro (eq. 3, 3').
//!
//! All formulas give sqrt(a1) in rad/sqrt(s); [`Arw`] converts to deg/sqrt(h) with the
//! factor 10800/pi (eq. 9) and to a1 in the paper's unit 1e-8 deg^2/h.

use crate::error::{Error, Param, Result};
use crate::units::{A1_PAPER_UNIT_DEG2_PER_H, DEG_PER_RAD, SPEED_OF_LIGHT_M_PER_S};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

pub mod loss;

/// deg/sqrt(h) per rad/sqrt(s): (180/pi) * sqrt(3600) = 10800/pi (eq. 9).
pub const DEG_SQRT_H_PER_RAD_SQRT_S: f64 = 10800.0 / PI;

/// An angle random walk coefficient.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Arw {
    /// sqrt(a1) in rad/sqrt(s).
    pub arw_rad_per_sqrt_s: f64,
    /// sqrt(a1) in deg/sqrt(h).
    pub arw_deg_per_sqrt_h: f64,
    /// a1 in 1e-8 deg^2/h.
    pub a1_1e8_deg2_per_h: f64,
}

impl Arw {
    /// From sqrt(a1) in rad/sqrt(s).
    pub fn from_rad_per_sqrt_s(v: f64) -> Self {
        let d = v * DEG_SQRT_H_PER_RAD_SQRT_S;
        Arw {
            arw_rad_per_sqrt_s: v,
            arw_deg_per_sqrt_h: d,
            a1_1e8_deg2_per_h: d * d / A1_PAPER_UNIT_DEG2_PER_H,
        }
    }
}

/// How the cavity's losses are given.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Losses {
    /// Round-trip loss Gamma (fraction).
    Loss(f64),
    /// Cavity quality factor Q.
    QFactor(f64),
}

/// Cavity parameters for the quantum limit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cavity {
    /// Number of modes: 2 (eq. 6) or 4 (eq. 8).
    pub modes: u32,
    /// Scale factor K, pulses per radian.
    pub scale_factor_per_rad: f64,
    /// Round-trip optical path L, m.
    pub path_length_m: f64,
    /// Losses.
    pub losses: Losses,
    /// Power per mode P0, W.
    pub power_w: f64,
    /// Laser frequency nu, Hz.
    pub frequency_hz: f64,
}

/// Frequency from a vacuum wavelength in nm.
pub fn frequency_from_wavelength_nm(nm: f64) -> f64 {
    SPEED_OF_LIGHT_M_PER_S / (nm * 1e-9)
}

fn positive(name: Param, v: f64, what: &str) -> Result<()> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(Error::invalid(name, v, &format!("{what} must be positive")))
    }
}

/// The quantum-limited ARW.
///
/// Two-mode gyro, eq. 6: `sqrt(a1q) = 1/(2 pi K) * (2 pi nu h nu c / (Q P0 L))^(1/2)`;
/// four-mode gyro, eq. 8: `sqrt(a1q) = sqrt(2) c / (2 pi K L) * (h nu Gamma / P0)^(1/2)`
/// (two mode pairs mixed, a1q doubles). Gamma and Q convert through
/// `2 pi nu / Q = Gamma c / L`.
///
/// # Errors
/// [`Error::InvalidParameter`] naming the parameter for a non-positive parameter, a loss not
/// in (0, 1), or modes other than 2 or 4.
///
/// # Examples
/// ```
/// use gyronoise::theory::{quantum_arw, Cavity, Losses};
/// let c = Cavity { modes: 4, scale_factor_per_rad: 1.38e5, path_length_m: 0.26,
///                  losses: Losses::Loss(0.001), power_w: 0.2, frequency_hz: 4.74e14 };
/// let arw = quantum_arw(&c).unwrap();
/// assert!((arw.arw_deg_per_sqrt_h - 2.56e-4).abs() < 0.005e-4);
/// ```
pub fn quantum_arw(c: &Cavity) -> Result<Arw> {
    positive(
        Param::ScaleFactor,
        c.scale_factor_per_rad,
        "the scale factor",
    )?;
    positive(Param::PathLength, c.path_length_m, "the path length")?;
    positive(Param::Power, c.power_w, "the power per mode")?;
    positive(Param::Frequency, c.frequency_hz, "the laser frequency")?;
    let gamma = match c.losses {
        Losses::Loss(g) => {
            loss::check_loss(g)?;
            g
        }
        Losses::QFactor(q) => {
            positive(Param::QFactor, q, "the quality factor")?;
            2.0 * PI * c.frequency_hz * c.path_length_m / (q * SPEED_OF_LIGHT_M_PER_S)
        }
    };
    // One formula for both mode counts and for the loss read back from b1.
    let cavity = loss::LossCavity {
        modes: c.modes,
        scale_factor_per_rad: c.scale_factor_per_rad,
        path_length_m: c.path_length_m,
        frequency_hz: c.frequency_hz,
    };
    loss::quantum_arw_of_loss(&cavity, gamma, c.power_w)
}

/// How the dither is described for the lock-in ARW.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Dither {
    /// Eq. 3: dither frequency (Hz) and angular acceleration through the lock-in zone
    /// (deg/s^2).
    Crossing {
        /// Dither frequency f, Hz (omega = 2 pi f).
        frequency_hz: f64,
        /// |w|, deg/s^2.
        crossing_acceleration_deg_per_s2: f64,
    },
    /// Eq. 3': sinusoidal dither of rate amplitude Omega_D (deg/s).
    Sinusoidal {
        /// Omega_D, deg/s.
        amplitude_deg_per_s: f64,
    },
}

/// The lock-in (dither) ARW: eq. 3, `sqrt(a1d) = Omega_L sqrt(omega) / sqrt(2 pi K |w|)`,
/// or eq. 3', `sqrt(a1d) = Omega_L / sqrt(2 pi K Omega_D)`; angles in radians inside.
///
/// # Errors
/// [`Error::InvalidParameter`] naming the parameter for a non-positive parameter.
///
/// # Examples
/// ```
/// use gyronoise::theory::{lock_in_arw, Dither};
/// let a = lock_in_arw(0.1, 1.38e5, Dither::Sinusoidal { amplitude_deg_per_s: 100.0 }).unwrap();
/// let b = lock_in_arw(0.1, 1.38e5, Dither::Crossing { frequency_hz: 400.0,
///     crossing_acceleration_deg_per_s2: 2.0 * std::f64::consts::PI * 400.0 * 100.0 }).unwrap();
/// assert!((a.arw_deg_per_sqrt_h - b.arw_deg_per_sqrt_h).abs() < 1e-12);
/// ```
pub fn lock_in_arw(
    lock_in_threshold_deg_per_s: f64,
    scale_factor_per_rad: f64,
    dither: Dither,
) -> Result<Arw> {
    positive(
        Param::LockInThreshold,
        lock_in_threshold_deg_per_s,
        "the lock-in threshold",
    )?;
    positive(Param::ScaleFactor, scale_factor_per_rad, "the scale factor")?;
    let omega_l = lock_in_threshold_deg_per_s / DEG_PER_RAD;
    let k = scale_factor_per_rad;
    let v = match dither {
        Dither::Crossing {
            frequency_hz,
            crossing_acceleration_deg_per_s2,
        } => {
            positive(Param::DitherFrequency, frequency_hz, "the dither frequency")?;
            positive(
                Param::CrossingAcceleration,
                crossing_acceleration_deg_per_s2,
                "the crossing acceleration",
            )?;
            let omega = 2.0 * PI * frequency_hz;
            let w = crossing_acceleration_deg_per_s2 / DEG_PER_RAD;
            omega_l * omega.sqrt() / (2.0 * PI * k * w).sqrt()
        }
        Dither::Sinusoidal {
            amplitude_deg_per_s,
        } => {
            positive(
                Param::DitherAmplitude,
                amplitude_deg_per_s,
                "the dither amplitude",
            )?;
            omega_l / (2.0 * PI * k * amplitude_deg_per_s / DEG_PER_RAD).sqrt()
        }
    };
    Ok(Arw::from_rad_per_sqrt_s(v))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::units::PLANCK_J_S;

    fn paper() -> Cavity {
        Cavity {
            modes: 4,
            scale_factor_per_rad: 1.38e5,
            path_length_m: 0.26,
            losses: Losses::Loss(0.001),
            power_w: 0.2,
            frequency_hz: 4.74e14,
        }
    }

    #[test]
    fn spec_worked_example() {
        let a = quantum_arw(&paper()).unwrap();
        // docs/conventions.md §7: 2.56e-4 deg/sqrt(h), a1q = 6.56e-8 deg^2/h (to the printed digits).
        assert_eq!(format!("{:.2e}", a.arw_deg_per_sqrt_h), "2.56e-4");
        assert_eq!(format!("{:.2}", a.a1_1e8_deg2_per_h), "6.56");
    }

    /// Eqs. 6 and 8 written out as printed, against the one formula.
    #[test]
    fn equations_as_printed() {
        let c = paper();
        let (nu, l, k, p0, g) = (4.74e14, 0.26, 1.38e5, 0.2, 0.001);
        let cc = SPEED_OF_LIGHT_M_PER_S;
        let q = 2.0 * PI * nu * l / (g * cc);
        let eq6 = (2.0 * PI * nu * PLANCK_J_S * nu * cc / (q * p0 * l)).sqrt() / (2.0 * PI * k);
        let eq8 = 2f64.sqrt() * cc / (2.0 * PI * k * l) * (PLANCK_J_S * nu * g / p0).sqrt();
        let four = quantum_arw(&c).unwrap().arw_rad_per_sqrt_s;
        let two = quantum_arw(&Cavity { modes: 2, ..c })
            .unwrap()
            .arw_rad_per_sqrt_s;
        assert!((four / eq8 - 1.0).abs() < 1e-12);
        assert!((two / eq6 - 1.0).abs() < 1e-12);
    }

    #[test]
    fn q_factor_and_two_modes_are_consistent() {
        let c = paper();
        let q = 2.0 * PI * c.frequency_hz * c.path_length_m / (0.001 * SPEED_OF_LIGHT_M_PER_S);
        let a = quantum_arw(&Cavity {
            losses: Losses::QFactor(q),
            ..c
        })
        .unwrap();
        let b = quantum_arw(&c).unwrap();
        assert!(
            (a.arw_rad_per_sqrt_s / b.arw_rad_per_sqrt_s - 1.0).abs() < crate::prec::EXACT_F64_REL
        );
        // Four modes: a1q doubles relative to two modes (eq. 6 vs eq. 8).
        let two = quantum_arw(&Cavity { modes: 2, ..c }).unwrap();
        assert!(
            (b.a1_1e8_deg2_per_h / two.a1_1e8_deg2_per_h - 2.0).abs() < crate::prec::EXACT_F64_REL
        );
        // Wavelength 632.8 nm is the He-Ne line.
        assert!((frequency_from_wavelength_nm(632.8) - 4.7376e14).abs() < 1e10);
    }

    #[test]
    fn bad_parameters_name_the_flag() {
        let e = quantum_arw(&Cavity {
            losses: Losses::Loss(1.5),
            ..paper()
        })
        .unwrap_err()
        .to_string();
        assert!(e.contains("invalid loss"), "{e}");
        let e = quantum_arw(&Cavity {
            modes: 3,
            ..paper()
        })
        .unwrap_err()
        .to_string();
        assert!(e.contains("invalid modes"), "{e}");
        let e = lock_in_arw(
            0.0,
            1.0,
            Dither::Sinusoidal {
                amplitude_deg_per_s: 1.0,
            },
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("invalid lock_in_threshold_deg_per_s"), "{e}");
    }
}
