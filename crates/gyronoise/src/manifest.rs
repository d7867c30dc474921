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
//! [cavity]                # optional: parameters for the quantum-limit comparison
//! modes = 4
//! scale_factor = 1.38e5
//! path_length_m = 0.26
//! loss = 0.001            # or q_factor
//! power_w = 0.2
//! frequency_hz = 4.74e14  # or wavelength_nm
//! ```
//!
//! Keys of `[defaults]`, `[[run]]` and `[cavity]` are checked (a misspelt key is an error);
//! other top-level tables (for example a simulator's `[truth]`) are ignored.

use crate::error::{Error, Result};
use crate::fit::fit;
use crate::model::{FitOptions, ModelFit};
use crate::read::{read_series, Column, Format, InputKind, ReadOptions};
use crate::series::Series;
use crate::sweep::SweepRun;
use crate::tau::TauGrid;
use crate::theory::{frequency_from_wavelength_nm, Cavity, Losses};
use crate::uncertainty::Counting;
use crate::variance::{compute, Curve, Estimator};
use serde::Deserialize;
use std::path::{Path, PathBuf};

#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct ReadKeys {
    input: Option<String>,
    scale_factor: Option<f64>,
    unit: Option<String>,
    tau0_s: Option<f64>,
    format: Option<String>,
    column: Option<Column>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct RunKeys {
    campaign: String,
    current_ma: f64,
    intensity: f64,
    file: PathBuf,
    input: Option<String>,
    scale_factor: Option<f64>,
    unit: Option<String>,
    tau0_s: Option<f64>,
    format: Option<String>,
    column: Option<Column>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct CavityKeys {
    modes: u32,
    scale_factor: f64,
    path_length_m: f64,
    loss: Option<f64>,
    q_factor: Option<f64>,
    power_w: f64,
    frequency_hz: Option<f64>,
    wavelength_nm: Option<f64>,
}

#[derive(Debug, Clone, Deserialize)]
struct ManifestKeys {
    #[serde(default)]
    defaults: ReadKeys,
    #[serde(default)]
    run: Vec<RunKeys>,
    cavity: Option<CavityKeys>,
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
        let keys: ManifestKeys = toml::from_str(&text).map_err(|e| err(e.to_string()))?;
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
            let in_run = |e: Error| match e {
                Error::InvalidParameter {
                    name,
                    value,
                    reason,
                } => err(format!(
                    "{ctx}: invalid {} = {value}: {reason}",
                    flag_to_key(&name)
                )),
                e => err(format!("{ctx}: {e}")),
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
            };
            read.validate().map_err(in_run)?;
            if let Column::Index(0) = read.column {
                return Err(err(format!("{ctx}: column numbers start at 1")));
            }
            if !(r.intensity.is_finite() && r.intensity > 0.0) {
                return Err(err(format!(
                    "{ctx}: invalid intensity = {}: the intensity P must be positive",
                    r.intensity
                )));
            }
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
        Ok(Manifest {
            path: path.to_path_buf(),
            runs,
            cavity,
        })
    }
}

/// `--scale-factor` -> `scale_factor`, `--tau0` -> `tau0_s`.
fn flag_to_key(flag: &str) -> String {
    match flag {
        "--tau0" => "tau0_s".into(),
        f => f.trim_start_matches("--").replace('-', "_"),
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

/// Reads, computes and fits one run. A run read from counts passes its counting
/// readout (the scale factor and the mean rate) to the fit, so the bootstrap standard
/// errors simulate the real counting error (unless `opts.fit.counting` is already set).
///
/// # Errors
/// Any error of [`read_series`], [`compute`] or [`fit`], prefixed with the run.
pub fn analyze_run(run: &ManifestRun, opts: &AnalysisOptions) -> Result<RunAnalysis> {
    let series: Series = read_series(&run.file, &run.read)?;
    let mut curve = compute(&series, opts.estimator, &opts.grid)?;
    // Each point's edf (Greenhall & Riley) and interval; the fit's weights use the edf.
    if let Ok(kind) = opts.estimator.name().parse::<crate::confidence::EdfKind>() {
        crate::confidence::annotate(
            &mut curve,
            &series,
            kind,
            crate::confidence::DEFAULT_CONFIDENCE,
        )?;
    }
    let mut fit_opts = opts.fit.clone();
    if fit_opts.counting.is_none() {
        fit_opts.counting = Counting::of_input(run.read.input, &series);
    }
    let fit = fit(&curve, &fit_opts)
        .map_err(|e| Error::Numerical(format!("{}: model fit failed: {e}", run.file.display())))?;
    Ok(RunAnalysis {
        run: run.clone(),
        n_samples: series.n_samples(),
        curve,
        fit,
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
        let (_d, p) = setup("[[run]\n", &[]);
        let e = Manifest::load(&p).unwrap_err().to_string();
        assert!(e.contains("line 1"), "{e}");
    }
}
