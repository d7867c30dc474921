//! `gyronoise imu`: every axis of an IMU log (a ROS 1 or ROS 2 bag, or a CSV with a time
//! column), the Allan deviation and noise-model fit per axis, the navigation-filter
//! terms, Kalibr's imu.yaml and one figure per sensor.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use clap::Args;
use gyronoise::model::FitOptions;
use gyronoise::read::{read_table, Column};
use gyronoise::timebase::TimeBase;
use gyronoise::units::{AccelUnit, RateUnit, Sensor, SensorUnit, DEG_PER_RAD, S_PER_H};
use gyronoise_imu::analysis::{analyze_axis, AxisAnalysis};
use gyronoise_imu::kalibr::{kalibr, yaml};
use gyronoise_imu::ImuError;
use gyronoise_plot::{render_allan, AllanFigure, CurveData, PlotPoint};
use serde_json::json;

use crate::args_shared::{OutputArgs, PlotTarget};
use crate::choices::TimeUnitArg;
use crate::output::emit;
use crate::render::clean;

/// `gyronoise imu LOG`.
#[derive(Debug, Args)]
pub struct ImuArgs {
    /// A ROS 1 bag, a ROS 2 bag folder or its .mcap / .db3 file, or a CSV / text table
    /// (with --gyro and/or --accel).
    pub input: PathBuf,
    /// Bag: the sensor_msgs/Imu topic (default: the bag's only IMU topic).
    #[arg(long)]
    pub topic: Option<String>,
    /// Bag: list the topics and their types, and exit.
    #[arg(long)]
    pub list_topics: bool,
    /// CSV: gyro columns, comma-separated header names or 1-based indices (x, y, z order).
    #[arg(long, value_delimiter = ',')]
    pub gyro: Vec<String>,
    /// CSV: unit of the gyro columns (deg/s, dps, deg/sec, rad/s, mrad/s, rpm, deg/h).
    #[arg(long, default_value = "rad/s")]
    pub gyro_unit: String,
    /// CSV: accelerometer columns, comma-separated names or 1-based indices.
    #[arg(long, value_delimiter = ',')]
    pub accel: Vec<String>,
    /// CSV: unit of the accelerometer columns (m/s^2, g, mg, ug).
    #[arg(long, default_value = "m/s^2")]
    pub accel_unit: String,
    /// CSV: the time column (header name or 1-based index); its median step gives tau0.
    #[arg(long)]
    pub time_column: Option<String>,
    /// CSV: unit of the time column.
    #[arg(long, value_enum, default_value = "s")]
    pub time_unit: TimeUnitArg,
    /// CSV without a time column: the sampling rate, Hz.
    #[arg(long, conflicts_with_all = ["time_column", "tau0"])]
    pub rate_hz: Option<f64>,
    /// CSV without a time column: the sample interval, s.
    #[arg(long, conflicts_with = "time_column")]
    pub tau0: Option<f64>,
    /// Units of the results, comma-separated: one gyro unit (deg/h default, deg/s,
    /// rad/s) and/or one accelerometer unit (ug default, mg, m/s^2).
    #[arg(long, value_delimiter = ',')]
    pub output_unit: Vec<String>,
    /// Write Kalibr's imu.yaml here (atomically).
    #[arg(long)]
    pub kalibr: Option<PathBuf>,
    /// The rostopic written to the Kalibr file (default: the bag's topic, /imu0 for a CSV).
    #[arg(long)]
    pub rostopic: Option<String>,
    /// Figures: FILE.svg or FILE.png gives FILE-gyro.svg and FILE-accel.svg, every axis
    /// of the sensor in one figure.
    #[arg(long)]
    pub plot: Option<PathBuf>,
    /// Figure size WIDTHxHEIGHT in pixels.
    #[arg(long)]
    pub size: Option<String>,
    /// Print JSON (an `axes` array).
    #[arg(long)]
    pub json: bool,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

/// 2 for the errors of a log the user can fix.
pub fn exit_code(e: &anyhow::Error) -> Option<u8> {
    for cause in e.chain() {
        if let Some(i) = cause.downcast_ref::<ImuError>() {
            return Some(match i {
                ImuError::Core(gyronoise::Error::Numerical(_)) => 1,
                _ => 2,
            });
        }
    }
    None
}

struct Units {
    gyro: RateUnit,
    accel: AccelUnit,
}

fn output_units(list: &[String]) -> Result<Units> {
    let mut u = Units {
        gyro: RateUnit::DegPerHour,
        accel: AccelUnit::MicroG,
    };
    for s in list {
        match s.parse::<SensorUnit>()? {
            SensorUnit::Gyro(g) if g != RateUnit::None => u.gyro = g,
            SensorUnit::Accel(a) => u.accel = a,
            SensorUnit::Gyro(_) => {
                return Err(gyronoise::Error::invalid(
                    "--output-unit",
                    s,
                    "give a physical unit (deg/h, deg/s, rad/s; m/s^2, mg, ug)",
                )
                .into())
            }
        }
    }
    Ok(u)
}

/// Factor from the series unit of `sensor` (deg/h, m/s^2) to the output unit, and its label.
fn out_factor(sensor: Sensor, u: &Units) -> (f64, &'static str) {
    match sensor {
        Sensor::Gyro => (
            1.0 / u.gyro.to_deg_per_h(),
            match u.gyro {
                RateUnit::DegPerHour => "deg/h",
                RateUnit::DegPerSecond => "deg/s",
                RateUnit::RadPerSecond => "rad/s",
                RateUnit::MilliradPerSecond => "mrad/s",
                RateUnit::ArcsecPerSecond => "arcsec/s",
                RateUnit::Rpm => "rpm",
                RateUnit::None => "1",
            },
        ),
        Sensor::Accel => (1.0 / u.accel.to_m_per_s2(), u.accel.label()),
    }
}

/// An axis's data before analysis.
struct Log {
    source: String,
    topic: Option<String>,
    frame_id: Option<String>,
    tb: TimeBase,
    axes: Vec<(Sensor, String, Vec<f64>)>,
}

fn parse_columns(list: &[String]) -> Result<Vec<Column>> {
    list.iter()
        .map(|c| c.parse::<Column>().map_err(anyhow::Error::from))
        .collect()
}

fn read_csv(a: &ImuArgs) -> Result<Log> {
    let path = &a.input;
    let source = path.display().to_string();
    if a.gyro.is_empty() && a.accel.is_empty() {
        return Err(gyronoise::Error::invalid(
            "--gyro/--accel",
            "(none)",
            "a text log needs the columns: --gyro gx,gy,gz and/or --accel ax,ay,az",
        )
        .into());
    }
    let gyro_unit: RateUnit = a.gyro_unit.parse().map_err(|_| {
        let hint = if a.gyro_unit.parse::<AccelUnit>().is_ok() {
            "that is an accelerometer unit; gyro units are deg/s (dps), rad/s, mrad/s, rpm, deg/h"
        } else {
            "gyro units are deg/s (dps, deg/sec), rad/s, mrad/s, rpm, deg/h"
        };
        gyronoise::Error::invalid("--gyro-unit", &a.gyro_unit, hint)
    })?;
    if gyro_unit == RateUnit::None {
        return Err(
            gyronoise::Error::invalid("--gyro-unit", "none", "give the gyro's unit").into(),
        );
    }
    let accel_unit: AccelUnit = a.accel_unit.parse()?;
    let gyro = parse_columns(&a.gyro)?;
    let accel = parse_columns(&a.accel)?;
    let mut cols: Vec<Column> = Vec::new();
    if let Some(t) = &a.time_column {
        cols.push(t.parse()?);
    }
    cols.extend(gyro.iter().cloned());
    cols.extend(accel.iter().cloned());
    let table = read_table(path, &cols, false)?;
    let mut columns = table.columns.into_iter();
    let lines = table.lines;
    let tb = match (&a.time_column, a.rate_hz, a.tau0) {
        (Some(_), _, _) => {
            let t = columns.next().expect("time column read");
            TimeBase::from_time_column(t, a.time_unit.seconds(), &source, &lines)?
        }
        (None, rate, tau0) => {
            let tau0 =
                match (rate, tau0) {
                    (Some(r), _) => {
                        if !(r.is_finite() && r > 0.0) {
                            return Err(gyronoise::Error::invalid(
                                "--rate-hz",
                                r,
                                "the rate must be a positive number of Hz",
                            )
                            .into());
                        }
                        1.0 / r
                    }
                    (None, Some(t)) => {
                        gyronoise::series::check_tau0(t)?;
                        t
                    }
                    // A guessed interval would scale every term silently (N by sqrt of the
                    // error): refuse instead of assuming 1 s.
                    (None, None) => return Err(gyronoise::Error::invalid(
                        "--time-column/--rate-hz/--tau0",
                        "(none)",
                        "the log has no clock: name its time column (--time-column t), or give \
                         --rate-hz or --tau0; no interval is assumed",
                    )
                    .into()),
                };
            TimeBase {
                tau0_s: tau0,
                median_step_s: tau0,
                jitter_s: 0.0,
                n_samples: lines.len(),
                gaps: Vec::new(),
            }
        }
    };
    let mut axes = Vec::new();
    for (list, sensor, f) in [
        (
            &a.gyro,
            Sensor::Gyro,
            gyro_unit.to_deg_per_h() / (DEG_PER_RAD * S_PER_H),
        ),
        (&a.accel, Sensor::Accel, accel_unit.to_m_per_s2()),
    ] {
        for name in list {
            let mut v = columns.next().expect("column read");
            for x in v.iter_mut() {
                *x *= f;
            }
            axes.push((sensor, name.clone(), v));
        }
    }
    Ok(Log {
        source,
        topic: None,
        frame_id: None,
        tb,
        axes,
    })
}

fn read_bag(a: &ImuArgs) -> Result<Log> {
    let source = a.input.display().to_string();
    let bar = crate::progress::Bar::new(0, "reading", a.quiet);
    let log = gyronoise_imu::read_imu(&a.input, a.topic.as_deref(), &mut |d, t| bar.update(d, t));
    bar.finish();
    let log = log?;
    if a.topic.is_none() {
        eprintln!(
            "gyronoise: note: reading {}, the bag's only sensor_msgs/Imu topic",
            clean(&log.topic)
        );
    }
    let name = |k: usize| format!("message {} on {}", k + 1, log.topic);
    let tb = TimeBase::from_times(&log.t_s, &source, &name).map_err(ImuError::from)?;
    let mut axes = Vec::new();
    for (sensor, arr) in [(Sensor::Gyro, &log.gyro), (Sensor::Accel, &log.accel)] {
        for (n, v) in ["x", "y", "z"].iter().zip(arr.iter()) {
            axes.push((sensor, n.to_string(), v.clone()));
        }
    }
    Ok(Log {
        source,
        topic: Some(log.topic.clone()),
        frame_id: Some(log.frame_id.clone()),
        tb,
        axes,
    })
}

/// A bag by its content, or by its name: a file named `.bag`, `.mcap` or `.db3` that is
/// not such a bag gets the bag reader's error (random bytes named `.db3` were answered
/// with a text log's column error).
fn is_bag(p: &Path) -> bool {
    let named = p
        .extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| ["bag", "mcap", "db3"].contains(&e.to_ascii_lowercase().as_str()));
    named || p.is_dir() || gyronoise_imu::BagKind::detect(p).is_ok()
}

fn sci(v: Option<f64>) -> String {
    v.map_or_else(|| "-".into(), |x| format!("{x:.4e}"))
}

fn term(t: gyronoise::model::NoiseTerm, f: f64, resolved: bool) -> String {
    let mark = if resolved { "" } else { "*" };
    format!(
        "{} +- {}{mark}",
        sci(t.value.map(|v| v * f)),
        sci(t.stderr.map(|v| v * f))
    )
}

/// Runs the command.
pub fn run(a: &ImuArgs) -> Result<()> {
    let units = output_units(&a.output_unit)?;
    if a.list_topics {
        let topics = gyronoise_imu::list_topics(&a.input)?;
        let text = if a.json {
            let mut s = serde_json::to_string_pretty(&json!({
                "schema_version": crate::render::JSON_SCHEMA_VERSION,
                "topics": topics,
            }))?;
            s.push('\n');
            s
        } else {
            // A bag's topic and type names are the bag writer's text: control
            // characters are escaped so that a name cannot split a line or drive the terminal.
            let mut s = String::new();
            for t in topics {
                let n = t
                    .count
                    .map(|n| format!("{n}"))
                    .unwrap_or_else(|| "?".into());
                s += &format!("{}\t{}\t{n}\n", clean(&t.name), clean(&t.msg_type));
            }
            s
        };
        return emit(&OutputArgs::default(), &text);
    }
    let plot = a
        .plot
        .as_deref()
        .map(|p| PlotTarget::new(p, "--plot", a.size.as_deref()))
        .transpose()?;
    let bag = a.gyro.is_empty() && a.accel.is_empty() && is_bag(&a.input);
    let log = if bag { read_bag(a)? } else { read_csv(a)? };
    let tb = &log.tb;
    if !tb.gaps.is_empty() {
        let g = &tb.gaps[0];
        eprintln!(
            "gyronoise: note: {} gap(s), {} missing sample(s) (first: {:.6} s after {:.6} s); \
             the overlapping Allan variance skips every term that touches a gap",
            tb.gaps.len(),
            tb.n_missing(),
            g.step_s,
            g.t_before_s
        );
    }
    let opts = FitOptions::new();
    let mut axes: Vec<AxisAnalysis> = Vec::new();
    for (sensor, name, v) in &log.axes {
        if let Some(c) = gyronoise_imu::analysis::constant_value(v) {
            eprintln!(
                "gyronoise: warning: {} axis {name} holds {} in every sample: no noise to \
                 analyse, skipped (a gyro-only IMU publishes a constant accelerometer)",
                sensor.name(),
                gyronoise::fmt::short(c, 6)
            );
            continue;
        }
        let r = analyze_axis(tb, v, *sensor, name, &opts)
            .with_context(|| format!("{} axis {name}", sensor.name()))?;
        axes.push(r);
    }
    if axes.is_empty() {
        return Err(gyronoise::Error::Numerical(format!(
            "{}: every axis holds one value in every sample: nothing to analyse",
            log.source
        ))
        .into());
    }
    let rostopic = a
        .rostopic
        .clone()
        .or_else(|| log.topic.clone())
        .unwrap_or_else(|| "/imu0".into());
    let k = kalibr(&axes, &rostopic, tb.rate_hz());
    if let Some(p) = &a.kalibr {
        crate::output::write_atomic(p, yaml(&k, &log.source).as_bytes())?;
    }
    if let Some(t) = &plot {
        for sensor in [Sensor::Gyro, Sensor::Accel] {
            let mine: Vec<&AxisAnalysis> = axes.iter().filter(|x| x.sensor == sensor).collect();
            if mine.is_empty() {
                continue;
            }
            let (f, label) = out_factor(sensor, &units);
            let curves = mine
                .iter()
                .map(|x| {
                    let mut c = CurveData {
                        label: format!("{} {}", sensor.name(), x.name),
                        points: x
                            .curve
                            .points
                            .iter()
                            .map(|p| PlotPoint {
                                tau_s: p.tau_s,
                                deviation: p.deviation * f,
                                ci_low: p.ci_low.map(|v| v * f),
                                ci_high: p.ci_high.map(|v| v * f),
                            })
                            .collect(),
                    };
                    c.retain_plottable();
                    c
                })
                .collect();
            let fig = AllanFigure {
                title: Some(format!(
                    "{} {}: Allan deviation, every axis",
                    Path::new(&log.source)
                        .file_name()
                        .map_or(log.source.clone(), |n| n.to_string_lossy().into_owned()),
                    sensor.name()
                )),
                rate_unit: label.to_string(),
                curves,
                model: None,
            };
            let stem = t
                .path
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_default();
            let ext = t
                .path
                .extension()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_default();
            let path = t
                .path
                .with_file_name(format!("{stem}-{}.{ext}", sensor.name()));
            let bytes = render_allan(&fig, t.format, t.size)
                .with_context(|| format!("drawing {}", path.display()))?;
            crate::output::write_atomic(&path, &bytes)?;
        }
    }
    if a.json {
        let axes_json: Vec<serde_json::Value> = axes
            .iter()
            .map(|x| {
                let (f, label) = out_factor(x.sensor, &units);
                json!({
                    "sensor": x.sensor.name(),
                    "axis": x.name,
                    "unit": label,
                    "points": x.curve.points.iter().map(|p| json!({
                        "tau_s": p.tau_s, "deviation": p.deviation * f,
                        "ci_low": p.ci_low.map(|v| v * f), "ci_high": p.ci_high.map(|v| v * f),
                        "n_terms": p.n_terms,
                    })).collect::<Vec<_>>(),
                    "si": x.si,
                    "fit": x.fit,
                })
            })
            .collect();
        let out = json!({
            "schema_version": crate::render::JSON_SCHEMA_VERSION,
            "source": log.source,
            "topic": log.topic,
            "frame_id": log.frame_id,
            "n_samples": tb.n_samples,
            "clock": {
                "tau0_s": tb.tau0_s, "rate_hz": tb.rate_hz(), "median_step_s": tb.median_step_s,
                "jitter_s": tb.jitter_s, "gaps": tb.gaps.len(), "missing_samples": tb.n_missing(),
            },
            "axes": axes_json,
            "kalibr": k,
        });
        let mut s = serde_json::to_string_pretty(&out)?;
        s.push('\n');
        return emit(&OutputArgs::default(), &s);
    }
    emit(&OutputArgs::default(), &table(&log, &axes, &units))
}

fn table(log: &Log, axes: &[AxisAnalysis], u: &Units) -> String {
    let tb = &log.tb;
    let mut s = format!("# gyronoise imu: {}", clean(&log.source));
    if let Some(t) = &log.topic {
        s += &format!(", topic {}", clean(t));
    }
    if let Some(fr) = log.frame_id.as_ref().filter(|f| !f.is_empty()) {
        s += &format!(" (frame {})", clean(fr));
    }
    s += &format!(
        "\n# {} samples; clock {:.4} Hz (tau0 {:.6e} s, median step {:.6e} s, jitter {:.3e} s); {} gap(s), {} missing\n",
        tb.n_samples,
        tb.rate_hz(),
        tb.tau0_s,
        tb.median_step_s,
        tb.jitter_s,
        tb.gaps.len(),
        tb.n_missing()
    );
    for sensor in [Sensor::Gyro, Sensor::Accel] {
        let mine: Vec<&AxisAnalysis> = axes.iter().filter(|x| x.sensor == sensor).collect();
        if mine.is_empty() {
            continue;
        }
        let (f, label) = out_factor(sensor, u);
        // Named as users know them: gyro ARW deg/sqrt(h), bias instability, RRW
        // deg/h/sqrt(h); accelerometer VRW m/s/sqrt(h), bias instability, acceleration
        // random walk m/s^2/sqrt(h). SI values are Kalibr's.
        let si_to_user_n = match sensor {
            Sensor::Gyro => DEG_PER_RAD * S_PER_H.sqrt(),
            Sensor::Accel => S_PER_H.sqrt(),
        };
        let si_to_user_k = match sensor {
            Sensor::Gyro => DEG_PER_RAD * S_PER_H * S_PER_H.sqrt(),
            Sensor::Accel => S_PER_H.sqrt(),
        };
        let si_to_out = f / gyronoise_imu::analysis::series_to_si(sensor);
        let (n_name, k_name, nd, rw) = match sensor {
            Sensor::Gyro => (
                "ARW deg/sqrt(h)",
                "RRW deg/h/sqrt(h)",
                "noise density rad/s/sqrt(Hz)",
                "random walk rad/s^2/sqrt(Hz)",
            ),
            Sensor::Accel => (
                "VRW m/s/sqrt(h)",
                "acc. random walk m/s^2/sqrt(h)",
                "noise density m/s^2/sqrt(Hz)",
                "random walk m/s^3/sqrt(Hz)",
            ),
        };
        s += &format!(
            "\n## {}\naxis\t{n_name}\tbias instability {label}\t{k_name}\t{nd}\t{rw}\n",
            sensor.name()
        );
        for x in &mine {
            s += &format!(
                "{}\t{}\t{}\t{}\t{}\t{}\n",
                x.name,
                term(
                    x.si.noise_density,
                    si_to_user_n,
                    x.si.noise_density_resolved
                ),
                term(
                    x.si.bias_instability,
                    si_to_out,
                    x.si.bias_instability_resolved
                ),
                term(x.si.random_walk, si_to_user_k, x.si.random_walk_resolved),
                term(x.si.noise_density, 1.0, x.si.noise_density_resolved),
                term(x.si.random_walk, 1.0, x.si.random_walk_resolved),
            );
        }
        s += &format!("\n# Allan deviation, {label}\ntau_s");
        for x in &mine {
            s += &format!("\t{}", x.name);
        }
        s += "\n";
        let n = mine.iter().map(|x| x.curve.points.len()).max().unwrap_or(0);
        for i in 0..n {
            let tau = mine
                .iter()
                .find_map(|x| x.curve.points.get(i))
                .map(|p| p.tau_s)
                .unwrap_or(f64::NAN);
            s += &format!("{tau:.6e}");
            for x in &mine {
                s += &format!("\t{}", sci(x.curve.points.get(i).map(|p| p.deviation * f)));
            }
            s += "\n";
        }
    }
    s += "\n# * unresolved: the 95 % interval of the term reaches zero\n";
    for w in axes
        .iter()
        .flat_map(|x| x.fit.warnings.iter().map(move |w| (x, w)))
    {
        s += &format!(
            "# {} {}: {}\n",
            w.0.sensor.name(),
            w.0.name,
            crate::flags::respell(
                &w.1.in_unit(gyronoise_imu::analysis::series_unit_label(w.0.sensor))
                    .to_string()
            )
        );
    }
    s
}
