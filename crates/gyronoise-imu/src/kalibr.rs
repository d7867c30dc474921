//! Kalibr's IMU noise parameters (<https://github.com/ethz-asl/kalibr/wiki/IMU-Noise-Model>)
//! and its `imu.yaml`.
//!
//! Kalibr's continuous-time white-noise density sigma_g (rad/s/sqrt(Hz)) is the Allan
//! angle random walk N in rad/sqrt(s), read where sigma(tau) = N / sqrt(tau) at tau = 1 s;
//! its bias random walk sigma_bg (rad/s^2/sqrt(Hz)) is the rate random walk K, read where
//! sigma(tau) = K sqrt(tau / 3) at tau = 3 s; the accelerometer pair likewise in m/s^2
//! and m/s^3. Kalibr takes one value per sensor, applied to all three axes.
//!
//! Which value: the largest over the three axes. An isotropic filter noise that is lower
//! than one axis's true noise makes the filter over-confident on that axis (the failure
//! users answer with a 10x inflation), while one that is higher only widens its
//! covariance. Each axis's value and standard error are written as comments, with the
//! mean. A term the data do not resolve (its 95 % interval reaches zero) contributes its
//! 95 % upper bound, value + 1.96 standard errors, and the file says so.

use gyronoise::units::Sensor;
use serde::Serialize;

use crate::analysis::AxisAnalysis;

/// One of Kalibr's values.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct KalibrValue {
    /// The value written.
    pub value: f64,
    /// Its standard error.
    pub stderr: Option<f64>,
    /// The axis it comes from.
    pub axis: String,
    /// True when the axis's term was unresolved and the value is its 95 % upper bound.
    pub upper_bound: bool,
    /// Per axis: (name, value, stderr, resolved).
    pub per_axis: Vec<(String, f64, Option<f64>, bool)>,
    /// Mean over the axes.
    pub mean: f64,
}

/// The four values, the topic and the rate.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Kalibr {
    /// gyroscope_noise_density, rad/s/sqrt(Hz).
    pub gyroscope_noise_density: Option<KalibrValue>,
    /// gyroscope_random_walk, rad/s^2/sqrt(Hz).
    pub gyroscope_random_walk: Option<KalibrValue>,
    /// accelerometer_noise_density, m/s^2/sqrt(Hz).
    pub accelerometer_noise_density: Option<KalibrValue>,
    /// accelerometer_random_walk, m/s^3/sqrt(Hz).
    pub accelerometer_random_walk: Option<KalibrValue>,
    /// The IMU topic.
    pub rostopic: String,
    /// Sampling rate, Hz.
    pub update_rate: f64,
}

/// z of the two-sided 95 % normal interval.
const Z95: f64 = 1.959_963_984_540_054;

fn pick(axes: &[AxisAnalysis], sensor: Sensor, density: bool) -> Option<KalibrValue> {
    let mut per_axis = Vec::new();
    for a in axes.iter().filter(|a| a.sensor == sensor) {
        let (t, resolved) = if density {
            (a.si.noise_density, a.si.noise_density_resolved)
        } else {
            (a.si.random_walk, a.si.random_walk_resolved)
        };
        if let Some(v) = t.value {
            per_axis.push((a.name.clone(), v, t.stderr, resolved));
        }
    }
    if per_axis.is_empty() {
        return None;
    }
    let candidate = |&(_, v, se, resolved): &(String, f64, Option<f64>, bool)| {
        if resolved {
            v
        } else {
            v + Z95 * se.unwrap_or(0.0)
        }
    };
    let best = per_axis
        .iter()
        .max_by(|a, b| candidate(a).total_cmp(&candidate(b)))
        .expect("non-empty");
    Some(KalibrValue {
        value: candidate(best),
        stderr: best.2,
        axis: best.0.clone(),
        upper_bound: !best.3,
        mean: per_axis.iter().map(|p| p.1).sum::<f64>() / per_axis.len() as f64,
        per_axis: per_axis.clone(),
    })
}

/// Kalibr's values from the analysed axes.
pub fn kalibr(axes: &[AxisAnalysis], rostopic: &str, update_rate_hz: f64) -> Kalibr {
    Kalibr {
        gyroscope_noise_density: pick(axes, Sensor::Gyro, true),
        gyroscope_random_walk: pick(axes, Sensor::Gyro, false),
        accelerometer_noise_density: pick(axes, Sensor::Accel, true),
        accelerometer_random_walk: pick(axes, Sensor::Accel, false),
        rostopic: rostopic.to_string(),
        update_rate: update_rate_hz,
    }
}

fn sci(v: f64) -> String {
    format!("{v:.4e}")
}

fn entry(out: &mut String, key: &str, unit: &str, what: &str, v: &Option<KalibrValue>) {
    match v {
        None => out.push_str(&format!(
            "# {key}: not measured (no {what} data in the log)\n"
        )),
        Some(v) => {
            let se = v
                .stderr
                .map(|s| format!(" +- {}", sci(s)))
                .unwrap_or_default();
            let how = if v.upper_bound {
                format!("95 % upper bound of axis {} (unresolved)", v.axis)
            } else {
                format!("largest axis: {}{se}", v.axis)
            };
            out.push_str(&format!("{key}: {}   # {unit}, {how}\n", sci(v.value)));
            for (name, x, se, resolved) in &v.per_axis {
                let se = se.map(|s| format!(" +- {}", sci(s))).unwrap_or_default();
                let r = if *resolved { "" } else { " (unresolved)" };
                out.push_str(&format!("#   {name}: {}{se}{r}\n", sci(*x)));
            }
            out.push_str(&format!("#   mean over axes: {}\n", sci(v.mean)));
        }
    }
}

/// Kalibr's `imu.yaml`: the four values (one per sensor, see the module docs), the
/// topic and the rate; the per-axis values with standard errors as comments.
pub fn yaml(k: &Kalibr, source: &str) -> String {
    let mut out = format!(
        "# IMU noise parameters for Kalibr, from {source} by gyronoise {}\n\
         # Values: the largest axis (standard error = that axis's, from the fit of the\n\
         # Allan variance); per-axis values below each. Use them as they are: the\n\
         # intervals say how well they are known, no 10x inflation is needed.\n\n",
        env!("CARGO_PKG_VERSION")
    );
    out.push_str("#Accelerometers\n");
    entry(
        &mut out,
        "accelerometer_noise_density",
        "m/s^2/sqrt(Hz)",
        "accelerometer",
        &k.accelerometer_noise_density,
    );
    entry(
        &mut out,
        "accelerometer_random_walk",
        "m/s^3/sqrt(Hz)",
        "accelerometer",
        &k.accelerometer_random_walk,
    );
    out.push_str("\n#Gyroscopes\n");
    entry(
        &mut out,
        "gyroscope_noise_density",
        "rad/s/sqrt(Hz)",
        "gyro",
        &k.gyroscope_noise_density,
    );
    entry(
        &mut out,
        "gyroscope_random_walk",
        "rad/s^2/sqrt(Hz)",
        "gyro",
        &k.gyroscope_random_walk,
    );
    out.push_str(&format!(
        "\nrostopic: {}   # the IMU topic\nupdate_rate: {:.3}   # Hz (for discretization of the values above)\n",
        k.rostopic, k.update_rate
    ));
    out
}
