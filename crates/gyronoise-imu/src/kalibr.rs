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
                format!(
                    "95 % upper bound of axis {} (unresolved)",
                    comment_text(&v.axis)
                )
            } else {
                format!("largest axis: {}{se}", comment_text(&v.axis))
            };
            out.push_str(&format!("{key}: {}   # {unit}, {how}\n", sci(v.value)));
            for (name, x, se, resolved) in &v.per_axis {
                let se = se.map(|s| format!(" +- {}", sci(s))).unwrap_or_default();
                let r = if *resolved { "" } else { " (unresolved)" };
                out.push_str(&format!("#   {}: {}{se}{r}\n", comment_text(name), sci(*x)));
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
        env!("CARGO_PKG_VERSION"),
        source = comment_text(source),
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
        yaml_scalar(&k.rostopic),
        k.update_rate
    ));
    out
}

/// Whether YAML takes `c` for a line break (YAML 1.1, which PyYAML and so Kalibr read,
/// counts NEL, LS and PS as breaks too) or cannot hold it unescaped (YAML 1.2 §5.1:
/// C0 and C1 controls but TAB, DEL, the BOM, U+FFFE and U+FFFF).
fn yaml_unsafe(c: char) -> bool {
    c.is_control()
        || matches!(
            c,
            '\u{2028}' | '\u{2029}' | '\u{feff}' | '\u{fffe}' | '\u{ffff}'
        )
}

/// `s` as a YAML scalar that a YAML parser reads back as `s`, verbatim: plain when it is
/// an ordinary ROS graph name (a `/`, then ASCII letters, digits, `_` and `/`: never a
/// number, boolean, null or YAML syntax), otherwise double-quoted with `\` and `"` and
/// every [`yaml_unsafe`] character escaped (YAML 1.2 §7.3.1 escapes), so that a bag's
/// topic such as `"/imu\nrostopic: /evil"` stays one value of one key.
fn yaml_scalar(s: &str) -> String {
    let plain = s.len() > 1
        && s.starts_with('/')
        && s.bytes()
            .all(|b| b.is_ascii_alphanumeric() || b == b'_' || b == b'/');
    if plain {
        return s.to_string();
    }
    let mut out = String::with_capacity(s.len() + 2);
    out.push('"');
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            '\t' => out.push_str("\\t"),
            '\r' => out.push_str("\\r"),
            c if yaml_unsafe(c) => out.push_str(&format!("\\u{:04x}", u32::from(c))),
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

/// `s` for a YAML comment, which ends at the first line break: every [`yaml_unsafe`]
/// character written as `\u{..}`, so a file name or a column name cannot start a line
/// of its own (a second key) in the file.
fn comment_text(s: &str) -> std::borrow::Cow<'_, str> {
    if !s.chars().any(yaml_unsafe) {
        return std::borrow::Cow::Borrowed(s);
    }
    std::borrow::Cow::Owned(
        s.chars()
            .map(|c| {
                if yaml_unsafe(c) {
                    format!("\\u{{{:x}}}", u32::from(c))
                } else {
                    c.to_string()
                }
            })
            .collect(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn value(axis: &str) -> KalibrValue {
        KalibrValue {
            value: 1.5e-4,
            stderr: Some(2e-7),
            axis: axis.into(),
            upper_bound: false,
            per_axis: vec![(axis.into(), 1.5e-4, Some(2e-7), true)],
            mean: 1.5e-4,
        }
    }

    fn file(topic: &str, source: &str, axis: &str) -> String {
        let k = Kalibr {
            gyroscope_noise_density: Some(value(axis)),
            gyroscope_random_walk: None,
            accelerometer_noise_density: None,
            accelerometer_random_walk: Some(value(axis)),
            rostopic: topic.into(),
            update_rate: 200.0,
        };
        yaml(&k, source)
    }

    /// The file as a YAML parser reads it (serde_norway is libyaml's YAML 1.1, as
    /// Kalibr's PyYAML): a duplicate key or a broken line fails here.
    fn parse(text: &str) -> serde_norway::Mapping {
        serde_norway::from_str(text).unwrap_or_else(|e| panic!("{e}\n{text}"))
    }

    #[test]
    fn hostile_topic_is_one_value_read_back_verbatim() {
        let hostile = [
            "/imu\nrostopic: /evil # x",
            "/imu\r\nupdate_rate: 1",
            "/imu # not a comment",
            "\"/imu\"",
            "/imu\\n",
            "'single'",
            "true",
            "123",
            "~",
            "",
            "- /imu",
            "/imu: x",
            "/imu\u{85}rostopic: /nel",
            "/imu\u{2028}rostopic: /ls",
            "/imu\u{1b}[31m\u{0}\u{7f}",
            "/imu\t\u{feff}",
            "{a: 1}",
            "/ïmu/数据",
        ];
        for topic in hostile {
            let text = file(topic, "run.bag", "gx");
            let map = parse(&text);
            assert_eq!(
                map.get("rostopic").and_then(|v| v.as_str()),
                Some(topic),
                "{text}"
            );
            assert_eq!(
                map.get("update_rate").and_then(|v| v.as_f64()),
                Some(200.0),
                "{text}"
            );
            assert_eq!(map.len(), 4, "{text}");
        }
    }

    #[test]
    fn ordinary_topics_stay_plain() {
        for topic in ["/imu0", "/imu/data", "/a_b/C9"] {
            let text = file(topic, "run.bag", "gx");
            assert!(text.contains(&format!("\nrostopic: {topic}   #")), "{text}");
        }
    }

    #[test]
    fn hostile_source_and_axis_stay_in_their_comments() {
        let text = file(
            "/imu0",
            "run\nrostopic: /evil\r\u{85}gyroscope_random_walk: 1.bag",
            "gx\nrostopic: /evil2",
        );
        let map = parse(&text);
        assert_eq!(map.get("rostopic").and_then(|v| v.as_str()), Some("/imu0"));
        assert!(map.get("gyroscope_random_walk").is_none(), "{text}");
        assert_eq!(map.len(), 4, "{text}");
        for line in text.lines() {
            let data = line.split('#').next().unwrap_or_default();
            assert!(!data.contains("evil"), "{line}");
        }
    }
}
