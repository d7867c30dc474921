//! Units and physical constants.
//!
//! Internally every gyro series is held as a rate in **deg/h** (or, in the unitless mode
//! used for clock data, in the input's own unit per second). Averaging times are in
//! seconds (`tau_s`) everywhere except in the model fit of docs/conventions.md §5, whose coefficients
//! follow the paper's convention of tau in hours.

use crate::error::{Error, Param, Result};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;
use std::str::FromStr;

/// Seconds per hour.
pub const S_PER_H: f64 = 3600.0;
/// Degrees per radian.
pub const DEG_PER_RAD: f64 = 180.0 / PI;
/// Arcseconds per degree.
pub const ARCSEC_PER_DEG: f64 = 3600.0;
/// Speed of light in vacuum, m/s (exact, SI).
pub const SPEED_OF_LIGHT_M_PER_S: f64 = 299_792_458.0;
/// Planck constant, J s (exact, SI 2019).
pub const PLANCK_J_S: f64 = 6.626_070_15e-34;
/// The paper's unit for a1 and b0: 1e-8 deg^2/h.
pub const A1_PAPER_UNIT_DEG2_PER_H: f64 = 1e-8;

/// The unit of a rate sample (`--input rate --unit …`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum RateUnit {
    /// Degrees per hour.
    #[serde(rename = "deg/h")]
    DegPerHour,
    /// Degrees per second.
    #[serde(rename = "deg/s")]
    DegPerSecond,
    /// Radians per second.
    #[serde(rename = "rad/s")]
    RadPerSecond,
    /// Arcseconds per second.
    #[serde(rename = "arcsec/s")]
    ArcsecPerSecond,
    /// Milliradians per second.
    #[serde(rename = "mrad/s")]
    MilliradPerSecond,
    /// Revolutions per minute.
    #[serde(rename = "rpm")]
    Rpm,
    /// Unitless: results are in the input's own unit (clock data, Stable32 tables).
    #[serde(rename = "none")]
    None,
}

impl RateUnit {
    /// Factor that converts a rate in this unit to deg/h (1 for [`RateUnit::None`]).
    pub fn to_deg_per_h(self) -> f64 {
        match self {
            RateUnit::DegPerHour => 1.0,
            RateUnit::DegPerSecond => S_PER_H,
            RateUnit::RadPerSecond => DEG_PER_RAD * S_PER_H,
            RateUnit::ArcsecPerSecond => S_PER_H / ARCSEC_PER_DEG,
            RateUnit::MilliradPerSecond => 1e-3 * DEG_PER_RAD * S_PER_H,
            RateUnit::Rpm => 360.0 * 60.0,
            RateUnit::None => 1.0,
        }
    }
}

impl FromStr for RateUnit {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        Ok(match s {
            "deg/h" | "deg/hr" | "deg/hour" | "dph" | "°/h" => RateUnit::DegPerHour,
            "deg/s" | "deg/sec" | "dps" | "°/s" => RateUnit::DegPerSecond,
            "rad/s" | "rad/sec" => RateUnit::RadPerSecond,
            "mrad/s" | "mrad/sec" => RateUnit::MilliradPerSecond,
            "arcsec/s" => RateUnit::ArcsecPerSecond,
            "rpm" | "rev/min" => RateUnit::Rpm,
            "none" => RateUnit::None,
            _ => {
                return Err(Error::invalid(
                    Param::Unit,
                    s,
                    "rate units are deg/h (deg/hr, dph), deg/s (dps, deg/sec), rad/s, mrad/s, \
                     arcsec/s, rpm or none",
                ))
            }
        })
    }
}

/// The unit of an accumulated-angle sample (`--input angle --unit …`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum AngleUnit {
    /// Degrees.
    #[serde(rename = "deg")]
    Deg,
    /// Radians.
    #[serde(rename = "rad")]
    Rad,
    /// Arcseconds.
    #[serde(rename = "arcsec")]
    Arcsec,
    /// Unitless phase (for example seconds of clock phase).
    #[serde(rename = "none")]
    None,
}

impl AngleUnit {
    /// Factor that converts an angle in this unit to degrees (1 for [`AngleUnit::None`]).
    pub fn to_deg(self) -> f64 {
        match self {
            AngleUnit::Deg => 1.0,
            AngleUnit::Rad => DEG_PER_RAD,
            AngleUnit::Arcsec => 1.0 / ARCSEC_PER_DEG,
            AngleUnit::None => 1.0,
        }
    }
}

impl FromStr for AngleUnit {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        Ok(match s {
            "deg" => AngleUnit::Deg,
            "rad" => AngleUnit::Rad,
            "arcsec" => AngleUnit::Arcsec,
            "none" => AngleUnit::None,
            _ => {
                return Err(Error::invalid(
                    Param::Unit,
                    s,
                    "angle units are deg, rad, arcsec or none",
                ))
            }
        })
    }
}

/// The unit a [`crate::Series`] holds its rate in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum SeriesUnit {
    /// Rate in deg/h, angle in deg/h·s (the gyro convention).
    #[serde(rename = "deg/h")]
    DegPerHour,
    /// Unitless: rate in the input's unit per second, phase in the input's unit.
    #[serde(rename = "none")]
    None,
}

impl SeriesUnit {
    /// The rate unit's label for output.
    pub fn rate_label(self) -> &'static str {
        match self {
            SeriesUnit::DegPerHour => "deg/h",
            SeriesUnit::None => "1",
        }
    }
}

/// Standard gravity g_n, m/s^2 (exact, CGPM 1901): the `g` of accelerometer data sheets.
pub const STANDARD_GRAVITY_M_PER_S2: f64 = 9.806_65;

/// Which kind of inertial sensor a column holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Sensor {
    /// A gyroscope (angular rate).
    Gyro,
    /// An accelerometer (specific force).
    Accel,
}

impl Sensor {
    /// The name on the command line and in JSON.
    pub fn name(self) -> &'static str {
        match self {
            Sensor::Gyro => "gyro",
            Sensor::Accel => "accel",
        }
    }
}

impl FromStr for Sensor {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "gyro" | "gyroscope" => Ok(Sensor::Gyro),
            "accel" | "accelerometer" => Ok(Sensor::Accel),
            _ => Err(Error::invalid(
                Param::Sensor,
                s,
                "sensors are gyro and accel",
            )),
        }
    }
}

/// The unit of an accelerometer sample (`--accel-unit`, `--unit` with `--sensor accel`).
///
/// An accelerometer series is held in m/s^2 (SI); these are the units users log in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum AccelUnit {
    /// Metres per second squared.
    #[serde(rename = "m/s^2")]
    MPerS2,
    /// Standard gravity, [`STANDARD_GRAVITY_M_PER_S2`].
    #[serde(rename = "g")]
    G,
    /// Milli-g.
    #[serde(rename = "mg")]
    MilliG,
    /// Micro-g.
    #[serde(rename = "ug")]
    MicroG,
}

impl AccelUnit {
    /// Factor that converts a value in this unit to m/s^2.
    pub fn to_m_per_s2(self) -> f64 {
        match self {
            AccelUnit::MPerS2 => 1.0,
            AccelUnit::G => STANDARD_GRAVITY_M_PER_S2,
            AccelUnit::MilliG => 1e-3 * STANDARD_GRAVITY_M_PER_S2,
            AccelUnit::MicroG => 1e-6 * STANDARD_GRAVITY_M_PER_S2,
        }
    }

    /// The unit's label for output.
    pub fn label(self) -> &'static str {
        match self {
            AccelUnit::MPerS2 => "m/s^2",
            AccelUnit::G => "g",
            AccelUnit::MilliG => "mg",
            AccelUnit::MicroG => "ug",
        }
    }
}

impl FromStr for AccelUnit {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        Ok(match s {
            "m/s^2" | "m/s2" | "m/s/s" | "m/s²" | "mps2" => AccelUnit::MPerS2,
            "g" | "gee" => AccelUnit::G,
            "mg" | "milli-g" => AccelUnit::MilliG,
            "ug" | "µg" | "μg" | "micro-g" => AccelUnit::MicroG,
            _ => {
                return Err(Error::invalid(
                    Param::AccelUnit,
                    s,
                    "accelerometer units are m/s^2, g, mg or ug",
                ))
            }
        })
    }
}

/// A unit of either sensor, as given on the command line: the sensor is inferred from
/// the unit (`g` can only be an accelerometer, `deg/s` only a gyro).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum SensorUnit {
    /// A gyro rate unit.
    Gyro(RateUnit),
    /// An accelerometer unit.
    Accel(AccelUnit),
}

impl SensorUnit {
    /// The sensor the unit belongs to.
    pub fn sensor(self) -> Sensor {
        match self {
            SensorUnit::Gyro(_) => Sensor::Gyro,
            SensorUnit::Accel(_) => Sensor::Accel,
        }
    }
}

impl FromStr for SensorUnit {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        if let Ok(u) = s.parse::<RateUnit>() {
            return Ok(SensorUnit::Gyro(u));
        }
        if let Ok(u) = s.parse::<AccelUnit>() {
            return Ok(SensorUnit::Accel(u));
        }
        Err(Error::invalid(
            Param::OutputUnit,
            s,
            "units are deg/h, deg/s, rad/s, mrad/s, rpm (gyro) or m/s^2, g, mg, ug (accel)",
        ))
    }
}

#[cfg(test)]
mod sensor_tests {
    use super::*;

    #[test]
    fn gyro_aliases_and_accel_units_parse_to_their_factors() {
        for (s, f) in [
            ("dps", 3600.0),
            ("deg/sec", 3600.0),
            ("rpm", 21600.0),
            ("mrad/s", 0.18 / PI * 3600.0),
            ("rad/s", 180.0 / PI * 3600.0),
        ] {
            let u: RateUnit = s.parse().unwrap();
            assert!(
                (u.to_deg_per_h() / f - 1.0).abs() < crate::prec::UNIT_FACTOR_REL,
                "{s}"
            );
        }
        assert_eq!("mg".parse::<AccelUnit>().unwrap().to_m_per_s2(), 9.80665e-3);
        assert_eq!("ug".parse::<AccelUnit>().unwrap(), AccelUnit::MicroG);
        assert_eq!("g".parse::<SensorUnit>().unwrap().sensor(), Sensor::Accel);
        assert_eq!("dps".parse::<SensorUnit>().unwrap().sensor(), Sensor::Gyro);
        assert!("furlong".parse::<SensorUnit>().is_err());
    }
}
