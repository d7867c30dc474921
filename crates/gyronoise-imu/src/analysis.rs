//! The analysis of every axis: the series on the sampling clock of the timestamps, the
//! overlapping Allan deviation with confidence intervals, the noise-model fit, and the
//! terms in SI units as navigation filters take them.
//!
//! Units: a gyro axis is analysed as a deg/h series (the core's convention, so every
//! gyro output of gyronoise agrees), an accelerometer axis as a unitless series holding
//! m/s^2. The fit's coefficients are then in that unit (tau in hours, see
//! [`gyronoise::model`]) and [`SiTerms`] converts them:
//!
//! - noise density N = sqrt(a1 * 3600 s/h), rad/s/sqrt(Hz) or m/s^2/sqrt(Hz): the white
//!   noise level of sigma^2(tau) = N^2 / tau (IEEE Std 952-1997 Annex C);
//! - random walk K = sqrt(3 a3 / 3600 s/h), rad/s^2/sqrt(Hz) or m/s^3/sqrt(Hz):
//!   sigma^2(tau) = K^2 tau / 3;
//! - bias instability B = sqrt(a0 pi / (2 ln 2)), rad/s or m/s^2.

use gyronoise::analysis::AnalysisRequest;
use gyronoise::model::{FitOptions, ModelFit, NoiseTerm};
use gyronoise::outliers::OutlierPolicy;
use gyronoise::timebase::TimeBase;
use gyronoise::units::{Sensor, DEG_PER_RAD, S_PER_H};
use gyronoise::{Curve, Estimator, InputKind, RateUnit, SeriesUnit, TauGrid};
use serde::Serialize;

use crate::error::Result;
use crate::msg::ImuLog;

/// The navigation-filter terms of one axis, SI units.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SiTerms {
    /// White-noise density N: rad/s/sqrt(Hz) (gyro, = rad/sqrt(s)), m/s^2/sqrt(Hz)
    /// (accel, = m/s/sqrt(s)); Kalibr's `*_noise_density`.
    pub noise_density: NoiseTerm,
    /// Whether a1 was resolved.
    pub noise_density_resolved: bool,
    /// Random walk K: rad/s^2/sqrt(Hz) (gyro), m/s^3/sqrt(Hz) (accel); Kalibr's
    /// `*_random_walk`.
    pub random_walk: NoiseTerm,
    /// Whether a3 was resolved.
    pub random_walk_resolved: bool,
    /// Bias instability B: rad/s (gyro), m/s^2 (accel).
    pub bias_instability: NoiseTerm,
    /// Whether a0 was resolved.
    pub bias_instability_resolved: bool,
}

/// One axis, analysed.
#[derive(Debug, Clone, Serialize)]
pub struct AxisAnalysis {
    /// Gyro or accelerometer.
    pub sensor: Sensor,
    /// The axis name ("x", or the CSV column).
    pub name: String,
    /// The Allan deviation (gyro: deg/h; accel: m/s^2).
    pub curve: Curve,
    /// The fit of the noise model.
    pub fit: ModelFit,
    /// The terms in SI units.
    pub si: SiTerms,
}

/// Factor from the series unit of `sensor` to SI (deg/h -> rad/s; m/s^2 -> m/s^2).
pub fn series_to_si(sensor: Sensor) -> f64 {
    match sensor {
        Sensor::Gyro => 1.0 / (DEG_PER_RAD * S_PER_H),
        Sensor::Accel => 1.0,
    }
}

/// The unit of the series of `sensor`, as the fit's warnings write it.
pub fn series_unit_label(sensor: Sensor) -> &'static str {
    match sensor {
        Sensor::Gyro => "deg/h",
        Sensor::Accel => gyronoise::units::AccelUnit::MPerS2.label(),
    }
}

fn scaled(t: NoiseTerm, f: f64) -> NoiseTerm {
    NoiseTerm {
        value: t.value.map(|v| v * f),
        stderr: t.stderr.map(|v| v * f),
    }
}

/// The SI terms of a fit of a series of `sensor`.
pub fn si_terms(sensor: Sensor, f: &ModelFit) -> SiTerms {
    let c = series_to_si(sensor);
    let sqrt_s_per_h = S_PER_H.sqrt();
    SiTerms {
        noise_density: scaled(f.terms.arw_deg_per_sqrt_h, c * sqrt_s_per_h),
        noise_density_resolved: f.arw_resolved(),
        random_walk: scaled(
            f.terms.rate_random_walk_deg_per_h_per_sqrt_h,
            c / sqrt_s_per_h,
        ),
        random_walk_resolved: f.coefficients[3].resolved,
        bias_instability: scaled(f.terms.bias_instability_deg_per_h, c),
        bias_instability_resolved: f.coefficients[0].resolved,
    }
}

/// The value of an axis that holds the same value in every sample (a gyro-only IMU
/// publishes an all-zero accelerometer), `None` otherwise. Such an axis has no noise to
/// analyse: its Allan deviation is zero at every tau and no fit exists, so the front
/// ends skip it with a warning instead of refusing the whole log.
pub fn constant_value(values: &[f64]) -> Option<f64> {
    let first = *values.first()?;
    values.iter().all(|&v| v == first).then_some(first)
}

/// Analyses one axis: `values_si` (rad/s or m/s^2, one per time of `tb`).
///
/// # Errors
/// The core's errors (too few samples, a singular fit).
pub fn analyze_axis(
    tb: &TimeBase,
    values_si: &[f64],
    sensor: Sensor,
    name: &str,
    opts: &FitOptions,
) -> Result<AxisAnalysis> {
    let (scale, unit) = match sensor {
        Sensor::Gyro => (1.0 / series_to_si(sensor), SeriesUnit::DegPerHour),
        Sensor::Accel => (1.0, SeriesUnit::None),
    };
    let series = tb.series(values_si, scale, unit)?;
    // The analysis of `gyronoise fit` (gyronoise::analysis::run): the OAVAR on the
    // octave grid, intervals, outliers flagged, the fit. An IMU's samples are rates
    // (no counting readout), whatever their unit.
    let req = AnalysisRequest::fitted(
        Estimator::Oavar,
        TauGrid::Octave,
        opts.clone(),
        OutlierPolicy::Flag,
    );
    let a = gyronoise::analysis::run(series, InputKind::Rate(RateUnit::DegPerHour), &req)?;
    let (curve, f) = match a.fit {
        Some(f) => (a.curve, f),
        None => {
            return Err(gyronoise::Error::Numerical(
                "the analysis of a fit request returned no fit".into(),
            )
            .into())
        }
    };
    Ok(AxisAnalysis {
        sensor,
        name: name.to_string(),
        si: si_terms(sensor, &f),
        curve,
        fit: f,
    })
}

/// Analyses the six axes of a bag's log on its clock `tb`.
///
/// # Errors
/// As [`analyze_axis`].
pub fn analyze_log(log: &ImuLog, tb: &TimeBase, opts: &FitOptions) -> Result<Vec<AxisAnalysis>> {
    let mut out = Vec::with_capacity(6);
    for (sensor, arrays) in [(Sensor::Gyro, &log.gyro), (Sensor::Accel, &log.accel)] {
        for (axis, v) in ["x", "y", "z"].iter().zip(arrays.iter()) {
            out.push(analyze_axis(tb, v, sensor, axis, opts)?);
        }
    }
    Ok(out)
}
