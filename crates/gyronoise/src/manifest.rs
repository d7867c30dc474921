//! The sweep manifest: a TOML file whose runs name raw data files.
//!
//! ```toml
//! [defaults]              # read options for every run; a run may override any of them
//! input = "counts"        # counts | rate | angle
//! scale_factor = 1.38e5   # pulses per radian (counts)
//! unit = "deg/h"          # rate or angle unit (rate default deg/h, angle default deg)
//! tau0_s = 1.0
//! format = "text"         # text | f64 | f32 | i32 | i64
//! column = 1              # 1-based index or header name
//!
//! [[run]]
//! campaign = "exp1"
//! current_ma = 0.35
//! intensity = 0.2189
//! file = "runs/exp1_0p35.txt"   # relative to the manifest
//!
//! [campaign.exp1]         # optional, per campaign: what the results store keeps
//! gyro = "RLG-0042"       # the gyro's serial
//! date = "2010-06-14"     # the campaign's date, YYYY-MM-DD
//! note = "after mirror cleaning"
//!
//! [cavity]                # optional: parameters for the quantum-limit comparison
//! modes = 4
//! scale_factor = 1.38e5
//! path_length_m = 0.26
//! loss = 0.001            # or q_factor
//! power_w = 0.2
//! frequency_hz = 4.74e14  # or wavelength_nm
//! ```
//!
//! Keys of `[defaults]`, `[[run]]`, `[campaign.NAME]` and `[cavity]` are checked (a misspelt key is an error);
//! other top-level tables (for example a simulator's `[truth]`) are ignored.

use crate::error::{respell, Error, Keys, Result};
use crate::model::{FitOptions, ModelFit};
use crate::read::{read_series, Column, Format, InputKind, ReadOptions};
use crate::series::Series;
use crate::sweep::SweepRun;
use crate::tau::TauGrid;
use crate::theory::{frequency_from_wavelength_nm, Cavity, Losses};
use crate::variance::{Curve, Estimator};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The manifest file as written: the one schema that [`Manifest::load`] reads and the
/// simulator's sweep writer ([`crate::sim::write_sweep`]) writes (`toml::to_string` of
/// this type). Keys of `[defaults]`, `[[run]]`, `[campaign.NAME]` and `[cavity]` are
/// checked on reading; `[truth]` is carried as written and not interpreted; any other
/// top-level table is ignored.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct ManifestFile {
    /// `[defaults]`: read options for every run.
    #[serde(default)]
    pub defaults: ReadKeys,
    /// `[[run]]`: the runs, in file order.
    #[serde(default)]
    pub run: Vec<RunKeys>,
    /// `[cavity]`: parameters for the quantum-limit comparison.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cavity: Option<CavityKeys>,
    /// `[campaign.NAME]`: what the results store keeps of each campaign.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub campaign: BTreeMap<String, CampaignKeys>,
    /// `[truth]`: a simulator's true parameters ([`crate::sim::SweepTruth`]); readers
    /// ignore it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub truth: Option<toml::Table>,
}

/// The read options of `[defaults]` (every key optional; a run may override each).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReadKeys {
    /// `counts`, `rate` or `angle` (default `counts`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub input: Option<String>,
    /// Pulses per radian, for counts.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scale_factor: Option<f64>,
    /// The rate or angle unit (refused for counts).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub unit: Option<String>,
    /// The sample interval, s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tau0_s: Option<f64>,
    /// `text`, `f64`, `f32`, `i32` or `i64` (default `text`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub format: Option<String>,
    /// The column of a text file, 1-based index or header name (default 1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub column: Option<Column>,
    /// Text cells use a decimal comma.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub decimal_comma: Option<bool>,
}

/// One `[[run]]`: the run's identity and file, and any read option of [`ReadKeys`] that
/// overrides `[defaults]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunKeys {
    /// Campaign name.
    pub campaign: String,
    /// Discharge current, mA.
    pub current_ma: f64,
    /// Detected intensity P, V.
    pub intensity: f64,
    /// The data file, relative to the manifest.
    pub file: PathBuf,
    /// As [`ReadKeys::input`].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub input: Option<String>,
    /// As [`ReadKeys::scale_factor`].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scale_factor: Option<f64>,
    /// As [`ReadKeys::unit`].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub unit: Option<String>,
    /// As [`ReadKeys::tau0_s`].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tau0_s: Option<f64>,
    /// As [`ReadKeys::format`].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub format: Option<String>,
    /// As [`ReadKeys::column`].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub column: Option<Column>,
    /// As [`ReadKeys::decimal_comma`].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub decimal_comma: Option<bool>,
}

impl RunKeys {
    /// A run with no read option of its own (all from `[defaults]`).
    pub fn new(campaign: &str, current_ma: f64, intensity: f64, file: impl Into<PathBuf>) -> Self {
        RunKeys {
            campaign: campaign.to_string(),
            current_ma,
            intensity,
            file: file.into(),
            input: None,
            scale_factor: None,
            unit: None,
            tau0_s: None,
            format: None,
            column: None,
            decimal_comma: None,
        }
    }
}

/// `[cavity]`, as written: exactly one of `loss` and `q_factor`, and of `frequency_hz`
/// and `wavelength_nm` (checked by [`Manifest::load`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CavityKeys {
    /// Number of modes.
    pub modes: u32,
    /// Scale factor, pulses per radian.
    pub scale_factor: f64,
    /// Optical path length, m.
    pub path_length_m: f64,
    /// Round-trip loss (fraction).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub loss: Option<f64>,
    /// Quality factor.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub q_factor: Option<f64>,
    /// Output power, W.
    pub power_w: f64,
    /// Optical frequency, Hz.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub frequency_hz: Option<f64>,
    /// Wavelength, nm.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wavelength_nm: Option<f64>,
}

/// `[campaign.NAME]`, as written.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CampaignKeys {
    /// The gyro's serial.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gyro: Option<String>,
    /// The campaign's date, `YYYY-MM-DD`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub date: Option<String>,
    /// A free-text note.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub note: Option<String>,
}

/// A calendar date, `YYYY-MM-DD` (proleptic Gregorian, years 1000 to 9999): the date of
/// a campaign. Ordered by time; displayed as written.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct CalendarDate {
    /// Year.
    pub year: u16,
    /// Month, 1 to 12.
    pub month: u8,
    /// Day of the month, 1 to its length.
    pub day: u8,
}

impl std::str::FromStr for CalendarDate {
    type Err = String;
    /// Parses `YYYY-MM-DD`; the error says what is wrong (the caller names the key or flag).
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        let b = s.as_bytes();
        let digits = |r: std::ops::Range<usize>| b[r].iter().all(u8::is_ascii_digit);
        if b.len() != 10
            || b[4] != b'-'
            || b[7] != b'-'
            || !digits(0..4)
            || !digits(5..7)
            || !digits(8..10)
        {
            return Err("a date is written YYYY-MM-DD, for example 2010-06-14".into());
        }
        let year: u16 = s[0..4].parse().map_err(|_| "bad year".to_string())?;
        let month: u8 = s[5..7].parse().map_err(|_| "bad month".to_string())?;
        let day: u8 = s[8..10].parse().map_err(|_| "bad day".to_string())?;
        if year < 1000 {
            return Err("the year must have four digits from 1000".into());
        }
        if !(1..=12).contains(&month) {
            return Err(format!("month {month} does not exist"));
        }
        let leap =
            (year.is_multiple_of(4) && !year.is_multiple_of(100)) || year.is_multiple_of(400);
        let len = match month {
            2 if leap => 29,
            2 => 28,
            4 | 6 | 9 | 11 => 30,
            _ => 31,
        };
        if day == 0 || day > len {
            return Err(format!("{year}-{month:02} has no day {day}"));
        }
        Ok(CalendarDate { year, month, day })
    }
}

impl std::fmt::Display for CalendarDate {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{:04}-{:02}-{:02}", self.year, self.month, self.day)
    }
}

/// What a manifest says about one campaign beyond its runs (`[campaign.NAME]`): the
/// gyro, the date and a note, each optional (the results store asks for gyro and date).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CampaignInfo {
    /// Campaign name, as in the runs.
    pub name: String,
    /// The gyro's serial.
    pub gyro: Option<String>,
    /// The campaign's date.
    pub date: Option<CalendarDate>,
    /// A free-text note (operator, conditions).
    pub note: Option<String>,
}

/// One run of a manifest, resolved.
#[derive(Debug, Clone, PartialEq)]
pub struct ManifestRun {
    /// Campaign name.
    pub campaign: String,
    /// Discharge current, mA.
    pub current_ma: f64,
    /// Intensity P, V.
    pub intensity: f64,
    /// The data file, resolved against the manifest's folder.
    pub file: PathBuf,
    /// The file as written in the manifest.
    pub file_as_written: PathBuf,
    /// How to read it.
    pub read: ReadOptions,
}

/// A loaded manifest.
#[derive(Debug, Clone, PartialEq)]
pub struct Manifest {
    /// The manifest file.
    pub path: PathBuf,
    /// The runs, in file order.
    pub runs: Vec<ManifestRun>,
    /// Cavity parameters, when given.
    pub cavity: Option<Cavity>,
    /// The `[campaign.NAME]` tables, by name (each names a campaign of the runs).
    pub campaigns: Vec<CampaignInfo>,
}

impl Manifest {
    /// The `[campaign.NAME]` table of campaign `name`, when the manifest has one.
    pub fn campaign_info(&self, name: &str) -> Option<&CampaignInfo> {
        self.campaigns.iter().find(|c| c.name == name)
    }
}

/// Line numbers (1-based) of the `[[run]]` headers of a manifest's text, in order.
fn run_lines(text: &str) -> Vec<usize> {
    text.lines()
        .enumerate()
        .filter(|(_, l)| {
            l.trim_start()
                .strip_prefix("[[")
                .and_then(|r| r.trim_start().strip_prefix("run"))
                .is_some_and(|r| r.trim_start().starts_with("]]"))
        })
        .map(|(i, _)| i + 1)
        .collect()
}

/// Refuses two runs that read the same data (the same file, also through links, the
/// same column and format), naming both runs and their lines: a run listed twice
/// counts twice in the sweep's line and halves b0's standard error, and one file under
/// several intensities fits a line through copies of one a1.
fn refuse_repeated_runs(runs: &[ManifestRun], text: &str) -> std::result::Result<(), String> {
    let lines = run_lines(text);
    let at = |k: usize| match lines.get(k) {
        Some(l) if lines.len() == runs.len() => format!("run {} (line {l})", k + 1),
        _ => format!("run {}", k + 1),
    };
    let mut seen: std::collections::HashMap<(PathBuf, String, &str), usize> =
        std::collections::HashMap::new();
    for (k, r) in runs.iter().enumerate() {
        let id = std::fs::canonicalize(&r.file).unwrap_or_else(|_| r.file.clone());
        let key = (id, r.read.column.to_string(), r.read.format.name());
        if let Some(&first) = seen.get(&key) {
            let f = &runs[first];
            return Err(format!(
                "{} reads the same data as {}: file {}, column {} (campaign {:?} at {} V, and \
                 campaign {:?} at {} V); a run listed twice counts twice in the fit and \
                 understates the standard errors: keep one",
                at(k),
                at(first),
                r.file_as_written.display(),
                r.read.column,
                f.campaign,
                crate::fmt::short(f.intensity, 6),
                r.campaign,
                crate::fmt::short(r.intensity, 6),
            ));
        }
        seen.insert(key, k);
    }
    Ok(())
}

impl Manifest {
    /// Loads and checks a manifest: every run's options are complete and valid and every
    /// named file exists.
    ///
    /// # Errors
    /// [`Error::Io`]; [`Error::Manifest`] naming the run and key (TOML syntax errors carry
    /// line and column).
    pub fn load(path: &Path) -> Result<Manifest> {
        let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
            path: path.to_path_buf(),
            source,
        })?;
        let err = |message: String| Error::Manifest {
            file: path.to_path_buf(),
            message,
        };
        let keys: ManifestFile = toml::from_str(&text).map_err(|e| err(e.to_string()))?;
        if keys.run.is_empty() {
            return Err(err("no [[run]] entries".into()));
        }
        let dir = path.parent().unwrap_or(Path::new("."));
        let d = &keys.defaults;
        let mut runs = Vec::with_capacity(keys.run.len());
        for (k, r) in keys.run.iter().enumerate() {
            let ctx = format!(
                "run {} (campaign {:?}, {} mA)",
                k + 1,
                r.campaign,
                r.current_ma
            );
            // A parameter's neutral name is its manifest key (`tau0_s`, `scale_factor`).
            let in_run = |e: Error| match e {
                Error::InvalidParameter {
                    param,
                    value,
                    reason,
                } => err(format!(
                    "{ctx}: invalid {} = {value}: {}",
                    param.name(),
                    respell(&reason, &Keys)
                )),
                e => err(format!("{ctx}: {}", respell(&e.to_string(), &Keys))),
            };
            let input = r
                .input
                .as_deref()
                .or(d.input.as_deref())
                .unwrap_or("counts");
            let kind = InputKind::from_parts(
                input,
                r.unit.as_deref().or(d.unit.as_deref()),
                r.scale_factor.or(d.scale_factor),
            )
            .map_err(in_run)?;
            let format: Format = r
                .format
                .as_deref()
                .or(d.format.as_deref())
                .unwrap_or("text")
                .parse()
                .map_err(in_run)?;
            let tau0_s = r.tau0_s.or(d.tau0_s).ok_or_else(|| {
                err(format!(
                    "{ctx}: tau0_s is missing (in [defaults] or the run)"
                ))
            })?;
            let read = ReadOptions {
                format,
                input: kind,
                tau0_s,
                column: r
                    .column
                    .clone()
                    .or_else(|| d.column.clone())
                    .unwrap_or_default(),
                allow_gaps: false,
                decimal_comma: r.decimal_comma.or(d.decimal_comma).unwrap_or(false),
            };
            read.validate().map_err(in_run)?;
            if let Column::Index(0) = read.column {
                return Err(err(format!("{ctx}: column numbers start at 1")));
            }
            crate::sweep::check_run_point(&r.campaign, r.current_ma, r.intensity)
                .map_err(in_run)?;
            let file = dir.join(&r.file);
            if !file.is_file() {
                return Err(err(format!(
                    "{ctx}: data file {} not found (looked for {})",
                    r.file.display(),
                    file.display()
                )));
            }
            runs.push(ManifestRun {
                campaign: r.campaign.clone(),
                current_ma: r.current_ma,
                intensity: r.intensity,
                file,
                file_as_written: r.file.clone(),
                read,
            });
        }
        refuse_repeated_runs(&runs, &text).map_err(err)?;
        let cavity = keys
            .cavity
            .map(|c| -> Result<Cavity> {
                let losses = match (c.loss, c.q_factor) {
                    (Some(l), None) => Losses::Loss(l),
                    (None, Some(q)) => Losses::QFactor(q),
                    _ => return Err(err("[cavity]: give exactly one of loss and q_factor".into())),
                };
                let frequency_hz = match (c.frequency_hz, c.wavelength_nm) {
                    (Some(f), None) => f,
                    (None, Some(w)) => frequency_from_wavelength_nm(w),
                    _ => {
                        return Err(err(
                            "[cavity]: give exactly one of frequency_hz and wavelength_nm".into(),
                        ))
                    }
                };
                Ok(Cavity {
                    modes: c.modes,
                    scale_factor_per_rad: c.scale_factor,
                    path_length_m: c.path_length_m,
                    losses,
                    power_w: c.power_w,
                    frequency_hz,
                })
            })
            .transpose()?;
        let mut campaigns = Vec::with_capacity(keys.campaign.len());
        for (name, c) in keys.campaign {
            if !runs.iter().any(|r| r.campaign == name) {
                return Err(err(format!(
                    "[campaign.{name}]: no [[run]] has campaign = {name:?}"
                )));
            }
            let text_key = |key: &str, v: Option<String>| -> Result<Option<String>> {
                match v {
                    Some(t) if t.trim().is_empty() => {
                        Err(err(format!("[campaign.{name}]: {key} is empty")))
                    }
                    v => Ok(v.map(|t| t.trim().to_string())),
                }
            };
            let date = c
                .date
                .map(|d| {
                    d.parse::<CalendarDate>().map_err(|reason| {
                        err(format!("[campaign.{name}]: invalid date = {d:?}: {reason}"))
                    })
                })
                .transpose()?;
            campaigns.push(CampaignInfo {
                gyro: text_key("gyro", c.gyro)?,
                note: text_key("note", c.note)?,
                date,
                name,
            });
        }
        Ok(Manifest {
            path: path.to_path_buf(),
            runs,
            cavity,
            campaigns,
        })
    }
}

/// How each run of a manifest is analysed.
#[derive(Debug, Clone, PartialEq)]
pub struct AnalysisOptions {
    /// The variance estimator (OAVAR or classical for the model fit).
    pub estimator: Estimator,
    /// The tau grid.
    pub grid: TauGrid,
    /// The model fit.
    pub fit: FitOptions,
}

/// One analysed run: the Allan curve and the model fit.
#[derive(Debug, Clone, PartialEq)]
pub struct RunAnalysis {
    /// The run.
    pub run: ManifestRun,
    /// Number of rate samples read.
    pub n_samples: usize,
    /// The stability curve.
    pub curve: Curve,
    /// The model fit.
    pub fit: ModelFit,
}

/// Reads one run and analyses it with [`crate::analysis::run`] under
/// [`AnalysisRequest::manifest`](crate::analysis::AnalysisRequest::manifest): the chain of
/// `gyronoise fit` with outliers flagged. A run read from counts passes its counting
/// readout to the fit (unless `opts.fit.counting` is already set); a run whose record
/// holds outliers has them judged by their effect
/// ([`crate::fit::apply_outliers`]), with a
/// [`FitWarning::Outliers`](crate::model::FitWarning::Outliers) saying where.
///
/// # Errors
/// Any error of [`read_series`] or [`crate::analysis::run`]; a failed fit is named as
/// the run's.
pub fn analyze_run(run: &ManifestRun, opts: &AnalysisOptions) -> Result<RunAnalysis> {
    let series: Series = read_series(&run.file, &run.read)?;
    let req = crate::analysis::AnalysisRequest::manifest(opts);
    let a = crate::analysis::run_staged(series, run.read.input, &req).map_err(|f| match f {
        crate::analysis::Failure::Curve(e) => e,
        crate::analysis::Failure::Fit(e) => {
            Error::Numerical(format!("{}: model fit failed: {e}", run.file.display()))
        }
    })?;
    Ok(RunAnalysis {
        run: run.clone(),
        n_samples: a.n_samples,
        curve: a.curve,
        fit: a
            .fit
            .ok_or_else(|| Error::Numerical("a manifest run without its fit".into()))?,
    })
}

/// Analyses every run of a manifest, in order.
///
/// # Errors
/// The first run's error.
pub fn analyze(manifest: &Manifest, opts: &AnalysisOptions) -> Result<Vec<RunAnalysis>> {
    manifest.runs.iter().map(|r| analyze_run(r, opts)).collect()
}

/// The sweep inputs of analysed runs: a1 and its standard error in 1e-8 deg^2/h.
pub fn sweep_runs(analyses: &[RunAnalysis]) -> Vec<SweepRun> {
    analyses
        .iter()
        .map(|a| {
            let (a1, se) = a.fit.a1_paper_units();
            SweepRun {
                campaign: a.run.campaign.clone(),
                current_ma: a.run.current_ma,
                intensity: a.run.intensity,
                a1,
                a1_stderr: se.is_finite().then_some(se),
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn setup(manifest: &str, files: &[&str]) -> (tempfile::TempDir, PathBuf) {
        let d = tempfile::tempdir().unwrap();
        std::fs::create_dir_all(d.path().join("runs")).unwrap();
        for f in files {
            std::fs::write(d.path().join(f), "1\n2\n3\n").unwrap();
        }
        let p = d.path().join("m.toml");
        std::fs::write(&p, manifest).unwrap();
        (d, p)
    }

    const GOOD: &str = r#"
[defaults]
input = "counts"
scale_factor = 1.38e5
tau0_s = 1.0
[[run]]
campaign = "e1"
current_ma = 0.35
intensity = 0.2189
file = "runs/a.txt"
[[run]]
campaign = "e1"
current_ma = 0.5
intensity = 0.36
file = "runs/b.txt"
input = "rate"
unit = "deg/s"
[truth]
anything = 1
"#;

    #[test]
    fn loads_with_defaults_and_overrides() {
        let (_d, p) = setup(GOOD, &["runs/a.txt", "runs/b.txt"]);
        let m = Manifest::load(&p).unwrap();
        assert_eq!(m.runs.len(), 2);
        assert!(matches!(m.runs[0].read.input, InputKind::Counts { .. }));
        assert_eq!(
            m.runs[1].read.input,
            InputKind::Rate(crate::units::RateUnit::DegPerSecond)
        );
        assert!(m.runs[0].file.ends_with("runs/a.txt"));
        assert!(m.campaigns.is_empty());
    }

    #[test]
    fn campaign_tables() {
        let text = format!(
            "{GOOD}[campaign.e1]\ngyro = \"RLG-7\"\ndate = \"2012-02-29\"\nnote = \"new mirrors\"\n"
        );
        let (_d, p) = setup(&text, &["runs/a.txt", "runs/b.txt"]);
        let m = Manifest::load(&p).unwrap();
        let c = m.campaign_info("e1").unwrap();
        assert_eq!(c.gyro.as_deref(), Some("RLG-7"));
        assert_eq!(c.date.unwrap().to_string(), "2012-02-29");
        assert_eq!(c.note.as_deref(), Some("new mirrors"));
        assert!(m.campaign_info("e2").is_none());
    }

    #[test]
    fn calendar_dates() {
        for good in ["2008-04-01", "2000-02-29", "1999-12-31"] {
            assert_eq!(good.parse::<CalendarDate>().unwrap().to_string(), good);
        }
        for bad in [
            "2008-04",
            "2008-4-01",
            "1900-02-29",
            "2008-13-01",
            "2008-00-10",
            "20080401",
            "0999-01-01",
            "2008-04-31",
        ] {
            assert!(bad.parse::<CalendarDate>().is_err(), "{bad}");
        }
        let a: CalendarDate = "2008-04-01".parse().unwrap();
        let b: CalendarDate = "2010-02-01".parse().unwrap();
        assert!(a < b);
    }

    #[test]
    fn missing_file_names_the_run() {
        let (_d, p) = setup(GOOD, &["runs/a.txt"]);
        let e = Manifest::load(&p).unwrap_err().to_string();
        assert!(
            e.contains("run 2") && e.contains("runs/b.txt") && e.contains("not found"),
            "{e}"
        );
    }

    #[test]
    fn bad_keys_and_values() {
        let (_d, p) = setup(&GOOD.replace("tau0_s = 1.0", "tau0 = 1.0"), &[]);
        let e = Manifest::load(&p).unwrap_err().to_string();
        assert!(e.contains("tau0"), "{e}");
        let (_d, p) = setup(&GOOD.replace("1.38e5", "-3"), &["runs/a.txt", "runs/b.txt"]);
        let e = Manifest::load(&p).unwrap_err().to_string();
        assert!(
            e.contains("run 1") && e.contains("scale_factor = -3"),
            "{e}"
        );
        let (_d, p) = setup(
            &GOOD.replace("intensity = 0.36", "intensity = 0"),
            &["runs/a.txt", "runs/b.txt"],
        );
        let e = Manifest::load(&p).unwrap_err().to_string();
        assert!(e.contains("run 2") && e.contains("intensity"), "{e}");
        let (_d, p) = setup(
            &format!("{GOOD}[campaign.e2]\ngyro = \"G1\"\n"),
            &["runs/a.txt", "runs/b.txt"],
        );
        let e = Manifest::load(&p).unwrap_err().to_string();
        assert!(
            e.contains("[campaign.e2]") && e.contains("no [[run]]"),
            "{e}"
        );
        let (_d, p) = setup(
            &format!("{GOOD}[campaign.e1]\ndate = \"2010-02-30\"\n"),
            &["runs/a.txt", "runs/b.txt"],
        );
        let e = Manifest::load(&p).unwrap_err().to_string();
        assert!(e.contains("2010-02-30") && e.contains("no day 30"), "{e}");
        let (_d, p) = setup(
            &format!("{GOOD}[campaign.e1]\nserial = \"G1\"\n"),
            &["runs/a.txt", "runs/b.txt"],
        );
        let e = Manifest::load(&p).unwrap_err().to_string();
        assert!(e.contains("serial"), "{e}");
        let (_d, p) = setup("[[run]\n", &[]);
        let e = Manifest::load(&p).unwrap_err().to_string();
        assert!(e.contains("line 1"), "{e}");
    }
}
