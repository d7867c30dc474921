//! Writing simulated runs: one run as text or little-endian binary, and a sweep (one
//! counts file per run plus `manifest.toml`).
//!
//! Every file is streamed block by block to a temporary file in the target's directory,
//! flushed to disk and then renamed over the target, so an error (a full disk, a count
//! that does not fit the chosen format) leaves whatever was there before untouched. A
//! sweep stages all its files first and renames them only when every one is complete.
//!
//! ## The sweep manifest
//!
//! `DIR/manifest.toml` is `toml::to_string` of the reader's own schema,
//! [`ManifestFile`] ([`sweep_manifest`]): `[defaults]` (`input`, `scale_factor` in
//! counts per radian as the reader must use them, i.e. `K * resolution`; `unit =
//! "deg/h"` only for a rate, since the reader refuses a unit on counts; `tau0_s`,
//! `format`, `column`) and one `[[run]]` per file (`campaign`, `current_ma`,
//! `intensity`, `file` relative to the manifest) — and, for people and for tests, a
//! `[truth]` table ([`SweepTruth`]) with the simulated parameters and a `[[truth.run]]`
//! per run (file, seed, true a1). A reader ignores `[truth]`. Floats are written as
//! `toml` writes them (shortest digits that read back exactly, no exponent).

use super::{GyroParams, OutputKind, SensorStages, Simulator, WhiteRate};
use crate::error::{Error, Param, Result};
use crate::manifest::{ManifestFile, ReadKeys, RunKeys};
use crate::output::SafeFile;
use crate::read::Column;
use serde::{Deserialize, Serialize};
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// The file format of a written run: the reader's [`Format`](crate::read::Format), so
/// that what the simulator writes and what `--format` reads are one list. The integer
/// formats hold counts only.
pub use crate::read::Format as SampleFormat;

/// What was written for one run.
#[derive(Debug, Clone, PartialEq)]
pub struct RunSummary {
    /// The file.
    pub path: PathBuf,
    /// Samples written.
    pub n_samples: u64,
    /// Bytes written.
    pub bytes: u64,
    /// The scale factor of the counts, counts per radian (`K * resolution`).
    pub counts_per_rad: f64,
    /// The sum of all counts (the total angle, in counts).
    pub total_counts: i128,
}

fn check_combination(output: OutputKind, format: SampleFormat) -> Result<()> {
    if output != OutputKind::Counts && matches!(format, SampleFormat::I32 | SampleFormat::I64) {
        return Err(Error::invalid(
            Param::Format,
            format.name(),
            "integer formats hold counts; write a rate as text, f64 or f32",
        ));
    }
    Ok(())
}

/// Streams the rest of `sim` to `out` as `output` in `format`; `name` labels errors
/// (the file, or `-` for standard output). Returns (samples, bytes, sum of counts).
///
/// # Errors
/// [`Error::Io`] on a write error; [`Error::InvalidParameter`] naming [`Param::Format`] for a
/// rate in an integer format, a count beyond `i32` in `i32`, or a count beyond 2^24
/// (not exact) in `f32`.
pub fn write_samples<W: Write>(
    out: &mut W,
    sim: &mut Simulator,
    output: OutputKind,
    format: SampleFormat,
    name: &Path,
) -> Result<(u64, u64, i128)> {
    write_samples_with_progress(out, sim, output, format, name, &mut |_| {})
}

/// As [`write_samples`], calling `progress(samples_written)` after every block (every
/// [`super::BLOCK`] samples), for a progress bar on long runs.
///
/// # Errors
/// As [`write_samples`].
pub fn write_samples_with_progress<W: Write>(
    out: &mut W,
    sim: &mut Simulator,
    output: OutputKind,
    format: SampleFormat,
    name: &Path,
    progress: &mut dyn FnMut(u64),
) -> Result<(u64, u64, i128)> {
    check_combination(output, format)?;
    let io = |source| Error::Io {
        path: name.to_path_buf(),
        source,
    };
    let per_count = sim.params().deg_per_h_per_count();
    let mut buf: Vec<u8> = Vec::with_capacity(super::BLOCK * 24);
    let (mut n, mut bytes, mut total) = (0u64, 0u64, 0i128);
    while let Some(block) = sim.next_block() {
        buf.clear();
        total += block.counts.iter().map(|&c| c as i128).sum::<i128>();
        let bad_count = |j: usize, c: i64, why: &str| {
            Error::invalid(
                Param::Format,
                format.name(),
                &format!(
                    "sample {} has {c} counts, {why}; use i64 (or a lower {})",
                    block.first_index + j as u64 + 1,
                    Param::Resolution.mention()
                ),
            )
        };
        match (output, format) {
            (OutputKind::Counts, SampleFormat::Text) => {
                for &c in block.counts {
                    buf.extend_from_slice(itoa::Buffer::new().format(c).as_bytes());
                    buf.push(b'\n');
                }
            }
            (OutputKind::Counts, SampleFormat::I64) => {
                for &c in block.counts {
                    buf.extend_from_slice(&c.to_le_bytes());
                }
            }
            (OutputKind::Counts, SampleFormat::I32) => {
                for (j, &c) in block.counts.iter().enumerate() {
                    let v = i32::try_from(c).map_err(|_| bad_count(j, c, "beyond i32"))?;
                    buf.extend_from_slice(&v.to_le_bytes());
                }
            }
            (OutputKind::Counts, SampleFormat::F64) => {
                for &c in block.counts {
                    buf.extend_from_slice(&(c as f64).to_le_bytes());
                }
            }
            (OutputKind::Counts, SampleFormat::F32) => {
                for (j, &c) in block.counts.iter().enumerate() {
                    if c.unsigned_abs() > 1 << 24 {
                        return Err(bad_count(j, c, "which f32 does not hold exactly"));
                    }
                    buf.extend_from_slice(&(c as f32).to_le_bytes());
                }
            }
            (_, fmt) => {
                let ideal = output == OutputKind::IdealRate;
                for (j, &c) in block.counts.iter().enumerate() {
                    let v = if ideal {
                        block.ideal_rate_deg_per_h[j]
                    } else {
                        c as f64 * per_count
                    };
                    // Never write what the readers refuse (values of ~1e199 once were).
                    let f32_max = f64::from(f32::MAX);
                    if !crate::read::sample_allowed(v)
                        || (fmt == SampleFormat::F32 && v.abs() > f32_max)
                    {
                        return Err(Error::invalid(
                            Param::Format,
                            format.name(),
                            &format!(
                                "sample {} is {v:e} deg/h, beyond what the readers take ({}): \
                                 lower the noise levels{}",
                                block.first_index + j as u64 + 1,
                                if fmt == SampleFormat::F32 {
                                    "f32 holds at most 3.4e38"
                                } else {
                                    "magnitudes up to 1e150"
                                },
                                if fmt == SampleFormat::F32 {
                                    ", or write f64"
                                } else {
                                    ""
                                }
                            ),
                        ));
                    }
                    match fmt {
                        SampleFormat::Text => {
                            // Shortest representation that reads back exactly (writing
                            // to a Vec cannot fail).
                            let _ = writeln!(buf, "{v:?}");
                        }
                        SampleFormat::F64 => buf.extend_from_slice(&v.to_le_bytes()),
                        SampleFormat::F32 => buf.extend_from_slice(&(v as f32).to_le_bytes()),
                        SampleFormat::I32 | SampleFormat::I64 => {
                            unreachable!("refused by check_combination")
                        }
                    }
                }
            }
        }
        out.write_all(&buf).map_err(io)?;
        n += block.counts.len() as u64;
        bytes += buf.len() as u64;
        progress(n);
    }
    out.flush().map_err(io)?;
    Ok((n, bytes, total))
}

/// A finished output waiting to be put in place (see [`crate::output::SafeFile`]).
struct Staged {
    file: SafeFile,
}

impl Staged {
    /// Renames the temporary file over the target.
    fn commit(self) -> Result<()> {
        self.file.commit()
    }

    /// Removes the temporary file.
    fn discard(self) {
        drop(self.file);
    }
}

/// Writes through `f` to a [`SafeFile`] for `path` (a temporary file beside it, or the
/// device itself); on error the temporary file is removed and `path` is untouched.
fn stage<T>(
    path: &Path,
    f: impl FnOnce(&mut BufWriter<SafeFile>) -> Result<T>,
) -> Result<(Staged, T)> {
    let io = |source| Error::Io {
        path: path.to_path_buf(),
        source,
    };
    crate::output::check_output(Param::SimOutput, path, &[])?;
    let file = SafeFile::create(path)?;
    let mut w = BufWriter::with_capacity(1 << 20, file);
    let v = f(&mut w)?;
    let file = w.into_inner().map_err(|e| io(e.into_error()))?;
    Ok((Staged { file }, v))
}

/// Refuses a simulation whose output cannot fit on its file system (binary formats
/// exactly; text at its smallest, two bytes a sample), before anything is written.
fn check_space(path: &Path, n_files: u64, n_samples: u64, format: SampleFormat) -> Result<()> {
    let per = format.width().unwrap_or(2) as u64;
    let need = n_samples.saturating_mul(per).saturating_mul(n_files);
    let folder = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    crate::output::check_free_space(Param::Samples, folder, need)
}

/// Simulates `params` and writes the run to `path` as `output` in `format`.
///
/// # Errors
/// As [`GyroParams::validate`] and [`write_samples`]; on any error the file at `path`
/// is left as it was.
///
/// # Examples
/// ```
/// use gyronoise::sim::{write_run, GyroParams, OutputKind, SampleFormat, WhiteRate};
/// let dir = std::env::temp_dir().join(format!("gyronoise-doc-{}", std::process::id()));
/// std::fs::create_dir_all(&dir).unwrap();
/// let p = GyroParams {
///     white: WhiteRate::Arw { arw_deg_per_sqrt_h: 0.0045 },
///     n_samples: 1000,
///     ..GyroParams::default()
/// };
/// let s = write_run(&dir.join("run.i32"), &p, OutputKind::Counts, SampleFormat::I32).unwrap();
/// assert_eq!(s.bytes, 4000);
/// assert_eq!(s.counts_per_rad, 1.38e5);
/// # std::fs::remove_dir_all(&dir).unwrap();
/// ```
pub fn write_run(
    path: &Path,
    params: &GyroParams,
    output: OutputKind,
    format: SampleFormat,
) -> Result<RunSummary> {
    write_run_with_progress(path, params, output, format, &mut |_| {})
}

/// As [`write_run`], calling `progress(samples_written)` after every block.
///
/// # Errors
/// As [`write_run`].
pub fn write_run_with_progress(
    path: &Path,
    params: &GyroParams,
    output: OutputKind,
    format: SampleFormat,
    progress: &mut dyn FnMut(u64),
) -> Result<RunSummary> {
    write_sensor_run_with_progress(
        path,
        params,
        &SensorStages::none(),
        output,
        format,
        progress,
    )
}

/// As [`write_run_with_progress`], with the sensor-like components and output stages of
/// `stages` (see [`super::sensor`]).
///
/// # Errors
/// As [`write_run`] and [`SensorStages::validate`].
pub fn write_sensor_run_with_progress(
    path: &Path,
    params: &GyroParams,
    stages: &SensorStages,
    output: OutputKind,
    format: SampleFormat,
    progress: &mut dyn FnMut(u64),
) -> Result<RunSummary> {
    let (staged, summary) = stage_run(path, params, stages, output, format, progress)?;
    staged.commit()?;
    Ok(summary)
}

/// Simulates a run into a staged temporary file.
fn stage_run(
    path: &Path,
    params: &GyroParams,
    stages: &SensorStages,
    output: OutputKind,
    format: SampleFormat,
    progress: &mut dyn FnMut(u64),
) -> Result<(Staged, RunSummary)> {
    check_combination(output, format)?;
    let mut sim = Simulator::with_stages(params, stages)?;
    check_space(path, 1, params.n_samples, format)?;
    let (staged, (n_samples, bytes, total_counts)) = stage(path, |w| {
        write_samples_with_progress(w, &mut sim, output, format, path, progress)
    })?;
    Ok((
        staged,
        RunSummary {
            path: path.to_path_buf(),
            n_samples,
            bytes,
            counts_per_rad: params.counts_per_rad(),
            total_counts,
        },
    ))
}

/// One run of a sweep: a campaign, the discharge current and the detected intensity.
#[derive(Debug, Clone, PartialEq)]
pub struct SimRun {
    /// The campaign (experiment) name; b1 compares only within one campaign.
    pub campaign: String,
    /// The discharge current, mA (`--currents`); the manifest reader requires it.
    pub current_ma: f64,
    /// The detected intensity P, V (`--intensities`).
    pub intensity_v: f64,
}

impl SimRun {
    /// The runs of one campaign from the lists the CLI takes (`--intensities`,
    /// `--currents`, one current per intensity).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming [`Param::Currents`] when the lists differ in length,
    /// `--intensities` when there are none.
    pub fn campaign(
        campaign: &str,
        intensities_v: &[f64],
        currents_ma: &[f64],
    ) -> Result<Vec<SimRun>> {
        if intensities_v.is_empty() {
            return Err(Error::invalid(
                Param::Intensities,
                "",
                "a sweep needs at least one intensity",
            ));
        }
        if currents_ma.len() != intensities_v.len() {
            return Err(Error::invalid(
                Param::Currents,
                format!("{} values", currents_ma.len()),
                &format!(
                    "give one current per intensity ({} intensities)",
                    intensities_v.len()
                ),
            ));
        }
        Ok(intensities_v
            .iter()
            .enumerate()
            .map(|(j, &p)| SimRun {
                campaign: campaign.to_string(),
                current_ma: currents_ma[j],
                intensity_v: p,
            })
            .collect())
    }
}

/// A simulated sweep: runs at different intensities with `a1 = b0 + b1 / P`.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepConfig {
    /// Everything but the white noise, which each run takes from b0, b1 and its P;
    /// `base.seed` is the sweep's seed (run j uses [`run_seed`]`(seed, j)`).
    pub base: GyroParams,
    /// b0 (`--b0`), 1e-8 deg^2/h.
    pub b0_1e8_deg2_per_h: f64,
    /// b1 (`--b1`), 1e-8 deg^2/h times volts.
    pub b1_1e8_deg2_per_h_v: f64,
    /// The runs, in the order they are written.
    pub runs: Vec<SimRun>,
    /// The file format of the runs.
    pub format: SampleFormat,
    /// What the runs hold.
    pub output: OutputKind,
    /// The sensor-like components and output stages of every run.
    pub stages: SensorStages,
}

/// The seed of run `j` (0-based) of a sweep with seed `seed` (SplitMix64 of the pair, so
/// neighbouring seeds and runs give unrelated streams), kept to 63 bits so that the
/// manifest can record it as a TOML integer.
pub fn run_seed(seed: u64, j: usize) -> u64 {
    let mut z = seed ^ (j as u64 + 1).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    (z ^ (z >> 31)) >> 1
}

impl SweepConfig {
    /// The parameters of run `j`.
    pub fn run_params(&self, j: usize) -> GyroParams {
        GyroParams {
            white: WhiteRate::Split {
                b0_1e8_deg2_per_h: self.b0_1e8_deg2_per_h,
                b1_1e8_deg2_per_h_v: self.b1_1e8_deg2_per_h_v,
                intensity_v: self.runs[j].intensity_v,
            },
            seed: run_seed(self.base.seed, j),
            ..self.base.clone()
        }
    }

    /// The file names of the runs, relative to the sweep directory:
    /// `CAMPAIGN_CURRENT.EXT` with the current's `.` spelled `p` (`exp1_0p35.txt`),
    /// the campaign's characters other than ASCII letters, digits, `-` and `_` replaced
    /// by `_`; made unique with `_2`, `_3`, ….
    pub fn file_names(&self) -> Vec<String> {
        let mut names: Vec<String> = Vec::with_capacity(self.runs.len());
        for r in &self.runs {
            let camp: String = r
                .campaign
                .chars()
                .map(|c| {
                    if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                        c
                    } else {
                        '_'
                    }
                })
                .collect();
            let current = format!("{:?}", r.current_ma).replace(['.', '-'], "p");
            let stem = format!("{camp}_{current}");
            let ext = self.format.extension();
            let mut name = format!("{stem}.{ext}");
            let mut k = 2;
            while names.contains(&name) {
                name = format!("{stem}_{k}.{ext}");
                k += 1;
            }
            names.push(name);
        }
        names
    }

    /// Checks the sweep.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming the parameter: [`Param::Intensities`] (none, or one not
    /// positive), `--currents` (not positive), `--campaign` (empty), `--b0`/`--b1`
    /// (negative), `--format` (a rate in an integer format), and as
    /// [`GyroParams::validate`].
    pub fn validate(&self) -> Result<()> {
        if self.runs.is_empty() {
            return Err(Error::invalid(
                Param::Intensities,
                "",
                "a sweep needs at least one intensity",
            ));
        }
        for j in 0..self.runs.len() {
            let r = &self.runs[j];
            if r.campaign.trim().is_empty() {
                return Err(Error::invalid(
                    Param::Campaign,
                    &r.campaign,
                    "a campaign needs a name",
                ));
            }
            let i = r.current_ma;
            if !(i.is_finite() && i > 0.0) {
                return Err(Error::invalid(
                    Param::Currents,
                    i,
                    "every current must be a positive number of mA",
                ));
            }
            self.run_params(j).validate()?;
        }
        self.stages.validate(self.base.tau0_s)?;
        check_combination(self.output, self.format)
    }
}

/// What a sweep wrote.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepSummary {
    /// The manifest, `DIR/manifest.toml`.
    pub manifest: PathBuf,
    /// One summary per run, in order.
    pub runs: Vec<RunSummary>,
}

/// A TOML integer, or a string for values beyond i64 (TOML integers are 64-bit signed).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TomlU64(pub u64);

impl Serialize for TomlU64 {
    fn serialize<S: serde::Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        match i64::try_from(self.0) {
            Ok(v) => s.serialize_i64(v),
            Err(_) => s.serialize_str(&self.0.to_string()),
        }
    }
}

impl<'de> Deserialize<'de> for TomlU64 {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        #[derive(Deserialize)]
        #[serde(untagged)]
        enum Repr {
            Int(u64),
            Text(String),
        }
        match Repr::deserialize(d)? {
            Repr::Int(v) => Ok(TomlU64(v)),
            Repr::Text(t) => t.parse().map(TomlU64).map_err(serde::de::Error::custom),
        }
    }
}

/// A sine's phase in `[truth]`: degrees, or `"random"` when drawn from the seed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum TruthPhase {
    /// The phase at the start of the record, degrees.
    Deg(f64),
    /// Drawn from the seed; written as the string `"random"`.
    Random(String),
}

/// The `[truth]` table of a simulated sweep's manifest: the simulation's true parameters
/// (model coefficients with rate in deg/h and tau in h), for people and for tests.
/// Readers of the manifest ignore it. The sensor-stage keys are written only when the
/// sweep has stages.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepTruth {
    /// `gyronoise VERSION sim`.
    pub generator: String,
    /// What the runs hold (`counts`, `rate`, `ideal-rate`).
    pub output: String,
    /// b0, 1e-8 deg^2/h.
    pub b0_1e8_deg2_per_h: f64,
    /// b1, 1e-8 deg^2/h times volts.
    pub b1_1e8_deg2_per_h_v: f64,
    /// Bias instability B, deg/h.
    pub bias_instability_deg_per_h: f64,
    /// Rate random walk K, deg/h/sqrt(h).
    pub rrw_deg_per_h_per_sqrt_h: f64,
    /// Rate ramp R, deg/h^2.
    pub ramp_deg_per_h2: f64,
    /// Constant bias, deg/h.
    pub bias_deg_per_h: f64,
    /// The gyro's scale factor K, pulses per radian.
    pub scale_factor_pulses_per_rad: f64,
    /// Counts per pulse.
    pub resolution: u32,
    /// Counts per radian, `K * resolution` (the manifest's `scale_factor`).
    pub counts_per_rad: f64,
    /// The sample interval, s.
    pub tau0_s: f64,
    /// Samples per run.
    pub n_samples: TomlU64,
    /// The sweep's seed.
    pub seed: TomlU64,
    /// a0 = (2 ln 2 / pi) B^2, (deg/h)^2.
    pub a0_deg2_per_h2: f64,
    /// a2 = 3 Q^2 of the counting, Q = q / sqrt(12), deg^2.
    pub a2_deg2: f64,
    /// a3 = K^2 / 3, (deg/h)^2/h.
    pub a3_deg2_per_h3: f64,
    /// a4 = R^2 / 2, (deg/h)^2/h^2.
    pub a4_deg2_per_h4: f64,
    /// Gauss-Markov amplitudes q_c, deg/h/sqrt(h).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub markov_qc_deg_per_h_per_sqrt_h: Option<Vec<f64>>,
    /// Gauss-Markov correlation times T_c, s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub markov_tc_s: Option<Vec<f64>>,
    /// Sine amplitudes, deg/h.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sine_amplitude_deg_per_h: Option<Vec<f64>>,
    /// Sine frequencies, Hz.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sine_frequency_hz: Option<Vec<f64>>,
    /// Sine phases.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sine_phase_deg: Option<Vec<TruthPhase>>,
    /// The low-pass's -3 dB bandwidth, Hz.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lowpass_bandwidth_hz: Option<f64>,
    /// Taps of the moving average (with any stage).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub moving_average_taps: Option<u32>,
    /// The decimation factor (with any stage).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub decimation: Option<u32>,
    /// The output's LSB, deg/h.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lsb_deg_per_h: Option<f64>,
    /// Spike size, deg/h.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub spike_size_deg_per_h: Option<f64>,
    /// Spike probability per output sample.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub spike_probability: Option<f64>,
    /// `[[truth.run]]`: one per run, in order.
    pub run: Vec<RunTruth>,
}

/// One `[[truth.run]]`: a run's file, seed and white noise.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunTruth {
    /// The run's file, as in its `[[run]]`.
    pub file: String,
    /// The run's seed ([`run_seed`]).
    pub seed: TomlU64,
    /// The true a1, 1e-8 deg^2/h.
    pub a1_1e8_deg2_per_h: f64,
    /// The true angle random walk, deg/sqrt(h).
    pub arw_deg_per_sqrt_h: f64,
    /// The angle random walk per sample, counts.
    pub white_sigma_counts: f64,
}

/// The `[truth]` of `cfg` with run files `names`.
pub fn sweep_truth(cfg: &SweepConfig, names: &[String]) -> SweepTruth {
    let b = &cfg.base;
    let t = b.model_truth();
    let st = &cfg.stages;
    let staged = !st.is_empty();
    let nonempty = |v: Vec<f64>| (!v.is_empty()).then_some(v);
    SweepTruth {
        generator: format!("gyronoise {} sim", env!("CARGO_PKG_VERSION")),
        output: cfg.output.name().to_string(),
        b0_1e8_deg2_per_h: cfg.b0_1e8_deg2_per_h,
        b1_1e8_deg2_per_h_v: cfg.b1_1e8_deg2_per_h_v,
        bias_instability_deg_per_h: b.bias_instability_deg_per_h,
        rrw_deg_per_h_per_sqrt_h: b.rrw_deg_per_h_per_sqrt_h,
        ramp_deg_per_h2: b.ramp_deg_per_h2,
        bias_deg_per_h: b.bias_deg_per_h,
        scale_factor_pulses_per_rad: b.scale_factor_pulses_per_rad,
        resolution: b.resolution,
        counts_per_rad: b.counts_per_rad(),
        tau0_s: b.tau0_s,
        n_samples: TomlU64(b.n_samples),
        seed: TomlU64(b.seed),
        a0_deg2_per_h2: t.a0,
        a2_deg2: t.a2,
        a3_deg2_per_h3: t.a3,
        a4_deg2_per_h4: t.a4,
        markov_qc_deg_per_h_per_sqrt_h: nonempty(
            st.markov
                .iter()
                .map(|c| c.qc_deg_per_h_per_sqrt_h)
                .collect(),
        ),
        markov_tc_s: nonempty(st.markov.iter().map(|c| c.tc_s).collect()),
        sine_amplitude_deg_per_h: nonempty(
            st.sines.iter().map(|c| c.amplitude_deg_per_h).collect(),
        ),
        sine_frequency_hz: nonempty(st.sines.iter().map(|c| c.frequency_hz).collect()),
        sine_phase_deg: (!st.sines.is_empty()).then(|| {
            st.sines
                .iter()
                .map(|c| {
                    c.phase_deg
                        .map_or(TruthPhase::Random("random".into()), TruthPhase::Deg)
                })
                .collect()
        }),
        lowpass_bandwidth_hz: st.lowpass_bandwidth_hz,
        moving_average_taps: staged.then(|| st.taps()),
        decimation: staged.then(|| st.decimation()),
        lsb_deg_per_h: st.lsb_deg_per_h,
        spike_size_deg_per_h: st.spikes.map(|s| s.size_deg_per_h),
        spike_probability: st.spikes.map(|s| s.probability),
        run: names
            .iter()
            .enumerate()
            .map(|(j, name)| {
                let p = cfg.run_params(j);
                RunTruth {
                    file: name.clone(),
                    seed: TomlU64(p.seed),
                    a1_1e8_deg2_per_h: p.white.a1_deg2_per_h()
                        / crate::units::A1_PAPER_UNIT_DEG2_PER_H,
                    arw_deg_per_sqrt_h: p.white.arw_deg_per_sqrt_h(),
                    white_sigma_counts: p.white_sigma_counts(),
                }
            })
            .collect(),
    }
}

/// The manifest of `cfg` with run files `names`, in the reader's schema
/// ([`ManifestFile`]): counts carry their scale factor in counts per radian and no unit
/// (the reader refuses one), a rate is in deg/h; `[truth]` is [`sweep_truth`].
pub fn sweep_manifest(cfg: &SweepConfig, names: &[String]) -> ManifestFile {
    let b = &cfg.base;
    let counts = cfg.output == OutputKind::Counts;
    let truth = toml::Table::try_from(sweep_truth(cfg, names))
        .expect("the truth table holds only TOML values");
    ManifestFile {
        defaults: ReadKeys {
            input: Some(if counts { "counts" } else { "rate" }.to_string()),
            scale_factor: counts.then(|| b.counts_per_rad()),
            unit: (!counts).then(|| "deg/h".to_string()),
            tau0_s: Some(b.tau0_s),
            format: Some(cfg.format.name().to_string()),
            column: Some(Column::Index(1)),
            decimal_comma: None,
        },
        run: cfg
            .runs
            .iter()
            .zip(names)
            .map(|(r, name)| RunKeys::new(&r.campaign, r.current_ma, r.intensity_v, name))
            .collect(),
        cavity: None,
        campaign: Default::default(),
        truth: Some(truth),
    }
}

/// The manifest text for `cfg` with run files `names`: a header comment, then
/// `toml::to_string` of [`sweep_manifest`] (see the module docs).
pub fn manifest_text(cfg: &SweepConfig, names: &[String]) -> String {
    let body = toml::to_string(&sweep_manifest(cfg, names))
        .expect("a manifest of finite numbers and strings serialises");
    format!(
        "# Simulated sweep written by gyronoise {} (gyronoise::sim).\n\
         # True parameters are in [truth] at the end (model coefficients: rate in deg/h, tau in h;\n\
         # a0 = (2 ln 2 / pi) B^2, a2 = 3 Q^2 of the counting with Q = q / sqrt(12), a3 = K^2 / 3,\n\
         # a4 = R^2 / 2); readers ignore that table.\n\n{body}",
        env!("CARGO_PKG_VERSION")
    )
}

/// Simulates a sweep into `dir` (created if missing): one file per run and
/// `dir/manifest.toml`. Every file is first written in full to a temporary file; only
/// when all of them are on disk are they renamed over their targets (the manifest
/// last), so an error leaves a previous sweep in `dir` as it was.
///
/// # Errors
/// As [`SweepConfig::validate`] (checked before anything is written), [`Error::Io`],
/// and as [`write_run`].
pub fn write_sweep(dir: &Path, cfg: &SweepConfig) -> Result<SweepSummary> {
    cfg.validate()?;
    std::fs::create_dir_all(dir).map_err(|source| Error::Io {
        path: dir.to_path_buf(),
        source,
    })?;
    let names = cfg.file_names();
    let manifest = dir.join("manifest.toml");
    // Every run is staged before any is renamed: all must fit at once.
    check_space(
        &manifest,
        names.len() as u64,
        cfg.base.n_samples,
        cfg.format,
    )?;
    let text = manifest_text(cfg, &names);
    let mut staged = Vec::with_capacity(names.len() + 1);
    let mut runs = Vec::with_capacity(names.len());
    let result = (|| {
        for (j, name) in names.iter().enumerate() {
            let (st, summary) = stage_run(
                &dir.join(name),
                &cfg.run_params(j),
                &cfg.stages,
                cfg.output,
                cfg.format,
                &mut |_| {},
            )?;
            staged.push(st);
            runs.push(summary);
        }
        let (st, ()) = stage(&manifest, |w| {
            w.write_all(text.as_bytes()).map_err(|source| Error::Io {
                path: manifest.clone(),
                source,
            })
        })?;
        staged.push(st);
        Ok(())
    })();
    if let Err(e) = result {
        staged.into_iter().for_each(Staged::discard);
        return Err(e);
    }
    for st in staged {
        st.commit()?;
    }
    Ok(SweepSummary { manifest, runs })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params(n: u64) -> GyroParams {
        GyroParams {
            white: WhiteRate::Arw {
                arw_deg_per_sqrt_h: 0.0045,
            },
            bias_instability_deg_per_h: 0.003,
            bias_deg_per_h: -10.0,
            resolution: 16,
            tau0_s: 0.01,
            n_samples: n,
            seed: 3,
            ..GyroParams::default()
        }
    }

    fn decode(fmt: SampleFormat, bytes: &[u8]) -> Vec<f64> {
        match fmt {
            SampleFormat::Text => std::str::from_utf8(bytes)
                .unwrap()
                .lines()
                .map(|l| l.parse::<f64>().unwrap())
                .collect(),
            SampleFormat::F64 => bytes
                .chunks_exact(8)
                .map(|b| f64::from_le_bytes(b.try_into().unwrap()))
                .collect(),
            SampleFormat::F32 => bytes
                .chunks_exact(4)
                .map(|b| f32::from_le_bytes(b.try_into().unwrap()) as f64)
                .collect(),
            SampleFormat::I32 => bytes
                .chunks_exact(4)
                .map(|b| i32::from_le_bytes(b.try_into().unwrap()) as f64)
                .collect(),
            SampleFormat::I64 => bytes
                .chunks_exact(8)
                .map(|b| i64::from_le_bytes(b.try_into().unwrap()) as f64)
                .collect(),
        }
    }

    #[test]
    fn runs_round_trip_in_every_format() {
        let dir = tempfile::tempdir().unwrap();
        let p = params(2 * crate::sim::BLOCK as u64 + 5);
        let samples: Vec<crate::sim::Sample> = Simulator::new(&p).unwrap().collect();
        let per_count = p.deg_per_h_per_count();
        for fmt in [
            SampleFormat::Text,
            SampleFormat::F64,
            SampleFormat::F32,
            SampleFormat::I32,
            SampleFormat::I64,
        ] {
            for out in [OutputKind::Counts, OutputKind::Rate, OutputKind::IdealRate] {
                let path = dir
                    .path()
                    .join(format!("run.{}.{}", out.name(), fmt.name()));
                let r = write_run(&path, &p, out, fmt);
                if out != OutputKind::Counts && matches!(fmt, SampleFormat::I32 | SampleFormat::I64)
                {
                    assert!(matches!(r, Err(Error::InvalidParameter { .. })));
                    assert!(!path.exists());
                    continue;
                }
                let r = r.unwrap();
                let bytes = std::fs::read(&path).unwrap();
                assert_eq!(r.bytes, bytes.len() as u64);
                assert_eq!(r.n_samples, samples.len() as u64);
                assert_eq!(
                    r.total_counts,
                    samples.iter().map(|s| s.counts as i128).sum::<i128>()
                );
                let back = decode(fmt, &bytes);
                assert_eq!(back.len(), samples.len());
                for (b, s) in back.iter().zip(&samples) {
                    let want = match out {
                        OutputKind::Counts => s.counts as f64,
                        OutputKind::Rate => s.counts as f64 * per_count,
                        OutputKind::IdealRate => s.ideal_rate_deg_per_h,
                    };
                    if fmt == SampleFormat::F32 {
                        assert!(
                            (b - want).abs() <= crate::prec::F32_ROUND_TRIP_REL * want.abs(),
                            "{fmt:?} {out:?}"
                        );
                    } else {
                        assert_eq!(*b, want, "{fmt:?} {out:?}");
                    }
                }
            }
        }
        // Progress is reported after every block, ending at N.
        let mut seen = Vec::new();
        let path = dir.path().join("progress.i64");
        write_run_with_progress(&path, &p, OutputKind::Counts, SampleFormat::I64, &mut |k| {
            seen.push(k)
        })
        .unwrap();
        let b = crate::sim::BLOCK as u64;
        assert_eq!(seen, [b, 2 * b, 2 * b + 5]);
        // No temporary file is left behind.
        for e in std::fs::read_dir(dir.path()).unwrap() {
            let name = e.unwrap().file_name().into_string().unwrap();
            assert!(!name.starts_with('.'), "{name}");
        }
    }

    #[test]
    fn a_failed_write_keeps_the_old_file() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("run.i32");
        std::fs::write(&path, b"precious").unwrap();
        // 1e6 deg/h for 10 s at 1.38e9 counts/rad is 6.7e10 counts per sample.
        let p = GyroParams {
            bias_deg_per_h: 1e6,
            tau0_s: 10.0,
            resolution: 10_000,
            n_samples: 10,
            ..GyroParams::default()
        };
        match write_run(&path, &p, OutputKind::Counts, SampleFormat::I32) {
            Err(Error::InvalidParameter { param, reason, .. }) => {
                assert_eq!(param, Param::Format);
                assert!(reason.contains("sample 1 "), "{reason}");
            }
            other => panic!("{other:?}"),
        }
        assert_eq!(std::fs::read(&path).unwrap(), b"precious");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
        // i64 holds it.
        write_run(&path, &p, OutputKind::Counts, SampleFormat::I64).unwrap();
        assert_eq!(std::fs::read(&path).unwrap().len(), 80);
        // A directory as the target is refused without harm.
        assert!(write_run(
            dir.path(),
            &params(10),
            OutputKind::Counts,
            SampleFormat::Text
        )
        .is_err());
    }

    /// The manifest as the reader's schema parses it, with its `[truth]` as the writer's.
    fn read_manifest(text: &str) -> (ManifestFile, SweepTruth) {
        let m: ManifestFile = toml::from_str(text).unwrap_or_else(|e| panic!("{e}\n{text}"));
        let truth: SweepTruth = m.truth.clone().unwrap().try_into().unwrap();
        (m, truth)
    }

    #[test]
    fn sweep_writes_runs_and_a_manifest_the_reader_schema_accepts() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("sweep");
        let mut runs = SimRun::campaign("exp1", &[0.22, 0.36, 0.44], &[0.35, 0.5, 0.6]).unwrap();
        runs.extend(SimRun::campaign("exp \"2\"", &[0.38], &[1.0]).unwrap());
        let cfg = SweepConfig {
            base: GyroParams {
                bias_deg_per_h: 10.0,
                resolution: 256,
                n_samples: 2000,
                seed: 11,
                ..GyroParams::default()
            },
            b0_1e8_deg2_per_h: 14.0,
            b1_1e8_deg2_per_h_v: 3.8,
            runs,
            format: SampleFormat::Text,
            output: OutputKind::Counts,
            stages: SensorStages::none(),
        };
        let s = write_sweep(&out, &cfg).unwrap();
        let text = std::fs::read_to_string(&s.manifest).unwrap();
        let (m, truth) = read_manifest(&text);
        // The reader's own types read it back to what was written.
        assert_eq!(m, sweep_manifest(&cfg, &cfg.file_names()));
        let d = &m.defaults;
        assert_eq!(d.input.as_deref(), Some("counts"));
        assert_eq!(d.scale_factor, Some(1.38e5 * 256.0));
        assert_eq!(d.unit, None);
        assert_eq!(d.tau0_s, Some(1.0));
        assert_eq!(d.format.as_deref(), Some("text"));
        assert_eq!(d.column, Some(Column::Index(1)));
        assert!(m
            .run
            .iter()
            .all(|r| r == &RunKeys::new(&r.campaign, r.current_ma, r.intensity, &r.file)));
        let files: Vec<&str> = m.run.iter().map(|r| r.file.to_str().unwrap()).collect();
        assert_eq!(
            files,
            [
                "exp1_0p35.txt",
                "exp1_0p5.txt",
                "exp1_0p6.txt",
                "exp__2__1p0.txt"
            ]
        );
        assert_eq!(m.run[3].campaign, "exp \"2\"");
        assert_eq!(m.run[1].current_ma, 0.5);
        assert_eq!(m.run[2].intensity, 0.44);
        // Every file holds its run, with that run's own seed.
        for (j, r) in m.run.iter().enumerate() {
            let counts: Vec<i64> = std::fs::read_to_string(out.join(&r.file))
                .unwrap()
                .lines()
                .map(|l| l.parse().unwrap())
                .collect();
            let want: Vec<i64> = Simulator::new(&cfg.run_params(j))
                .unwrap()
                .counts()
                .collect();
            assert_eq!(counts, want);
            let t = &truth.run[j];
            assert_eq!(Path::new(&t.file), r.file);
            assert_eq!(t.seed, TomlU64(run_seed(11, j)));
            assert!(
                (t.a1_1e8_deg2_per_h - (14.0 + 3.8 / r.intensity)).abs()
                    < crate::prec::TWO_ROUTES_ABS
            );
        }
        assert_eq!(truth.b0_1e8_deg2_per_h, 14.0);
        assert_eq!(truth.resolution, 256);
        assert_eq!(truth.seed, TomlU64(11));
        assert_eq!(truth.markov_tc_s, None);
        assert_eq!(truth.decimation, None);
        // The manifest loads (the data files are there).
        let loaded = crate::manifest::Manifest::load(&s.manifest).unwrap();
        assert_eq!(loaded.runs.len(), 4);
        assert_eq!(loaded.runs[3].campaign, "exp \"2\"");
        // Runs differ from one another.
        assert_ne!(run_seed(11, 0), run_seed(11, 1));
        assert_ne!(run_seed(11, 0), run_seed(12, 0));
    }

    /// A sweep with sensor stages and a seed beyond i64 writes every stage in `[truth]`
    /// (a random phase as the string `"random"`, the seed as a string) and reads back.
    #[test]
    fn sweep_truth_with_stages_and_a_large_seed_round_trips() {
        let dir = tempfile::tempdir().unwrap();
        let stages = SensorStages {
            markov: vec![crate::sim::MarkovComponent {
                qc_deg_per_h_per_sqrt_h: 0.01,
                tc_s: 30.0,
            }],
            sines: vec![
                crate::sim::SineComponent {
                    amplitude_deg_per_h: 0.1,
                    frequency_hz: 0.01,
                    phase_deg: None,
                },
                crate::sim::SineComponent {
                    amplitude_deg_per_h: 0.2,
                    frequency_hz: 0.02,
                    phase_deg: Some(45.0),
                },
            ],
            lsb_deg_per_h: Some(0.5),
            ..SensorStages::default()
        };
        let cfg = SweepConfig {
            base: GyroParams {
                n_samples: 64,
                seed: u64::MAX,
                ..GyroParams::default()
            },
            b0_1e8_deg2_per_h: 14.0,
            b1_1e8_deg2_per_h_v: 3.8,
            runs: SimRun::campaign("e", &[0.2, 0.3], &[0.5, 0.6]).unwrap(),
            format: SampleFormat::F64,
            output: OutputKind::Rate,
            stages,
        };
        let s = write_sweep(dir.path(), &cfg).unwrap();
        let text = std::fs::read_to_string(&s.manifest).unwrap();
        assert!(text.contains(&format!("seed = \"{}\"", u64::MAX)), "{text}");
        assert!(
            text.contains(r#"sine_phase_deg = ["random", 45.0]"#),
            "{text}"
        );
        let (m, truth) = read_manifest(&text);
        assert_eq!(truth, sweep_truth(&cfg, &cfg.file_names()));
        assert_eq!(truth.seed, TomlU64(u64::MAX));
        assert_eq!(truth.markov_tc_s, Some(vec![30.0]));
        assert_eq!(truth.decimation, Some(1));
        assert_eq!(truth.lsb_deg_per_h, Some(0.5));
        assert_eq!(m.defaults.unit.as_deref(), Some("deg/h"));
        assert_eq!(m.defaults.scale_factor, None);
        let loaded = crate::manifest::Manifest::load(&s.manifest).unwrap();
        assert_eq!(
            loaded.runs[0].read.input,
            crate::read::InputKind::Rate(crate::units::RateUnit::DegPerHour)
        );
    }

    /// End to end through the files: the counts of each run, converted with the
    /// manifest's scale factor as a reader does, give the run's true a1 (the issue's
    /// example sweep: b0 = 14, b1 = 3.8, resolution 256, 10 deg/h bias).
    #[test]
    fn sweep_files_give_the_true_a1_with_the_manifest_scale_factor() {
        let dir = tempfile::tempdir().unwrap();
        let cfg = SweepConfig {
            base: GyroParams {
                bias_deg_per_h: 10.0,
                resolution: 256,
                n_samples: 1 << 15,
                seed: 11,
                ..GyroParams::default()
            },
            b0_1e8_deg2_per_h: 14.0,
            b1_1e8_deg2_per_h_v: 3.8,
            runs: SimRun::campaign("exp1", &[0.22, 0.36, 0.44], &[0.35, 0.5, 0.6]).unwrap(),
            format: SampleFormat::I32,
            output: OutputKind::Counts,
            stages: SensorStages::none(),
        };
        let s = write_sweep(dir.path(), &cfg).unwrap();
        let (m, _) = read_manifest(&std::fs::read_to_string(&s.manifest).unwrap());
        let k = m.defaults.scale_factor.unwrap();
        let tau0_s = m.defaults.tau0_s.unwrap();
        for r in &m.run {
            let bytes = std::fs::read(dir.path().join(&r.file)).unwrap();
            let rate: Vec<f64> = bytes
                .chunks_exact(4)
                .map(|b| {
                    let n = i32::from_le_bytes(b.try_into().unwrap()) as f64;
                    // omega = n / (K tau0) rad/s, in deg/h.
                    n / (k * tau0_s) * crate::units::DEG_PER_RAD * 3600.0
                })
                .collect();
            let series =
                crate::Series::from_rate(&rate, tau0_s, crate::SeriesUnit::DegPerHour).unwrap();
            let (v, _) = crate::variance::oavar(series.phase(), 1.0, 1).unwrap();
            let tau_h = 1.0 / 3600.0;
            let a2 = cfg.base.model_truth().a2;
            let a1_est = (v - a2 / (tau_h * tau_h)) * tau_h / 1e-8;
            let a1 = 14.0 + 3.8 / r.intensity;
            // OAVAR at m = 1 of 2^15 white samples: edf ~ 1.5 N, 0.64 % per run.
            let sd = (2.0 / (1.5 * (1 << 15) as f64)).sqrt();
            assert!(
                (a1_est / a1 - 1.0).abs() < 4.0 * sd,
                "{}: a1 {a1_est:.3} vs {a1:.3}",
                r.file.display()
            );
        }
        assert!(cfg.run_params(0).white_sigma_counts() > 5.0);
    }

    #[test]
    fn a_failed_sweep_leaves_the_previous_one() {
        let files = |d: &Path| -> Vec<(String, Vec<u8>)> {
            let mut v: Vec<_> = std::fs::read_dir(d)
                .unwrap()
                .map(|e| e.unwrap())
                .filter(|e| e.path().is_file())
                .map(|e| {
                    (
                        e.file_name().into_string().unwrap(),
                        std::fs::read(e.path()).unwrap(),
                    )
                })
                .collect();
            v.sort();
            v
        };
        let dir = tempfile::tempdir().unwrap();
        let mut cfg = SweepConfig {
            base: GyroParams {
                resolution: 256,
                n_samples: 100,
                ..GyroParams::default()
            },
            b0_1e8_deg2_per_h: 14.0,
            b1_1e8_deg2_per_h_v: 3.8,
            runs: SimRun::campaign("e", &[0.2, 0.3], &[0.5, 0.6]).unwrap(),
            format: SampleFormat::I32,
            output: OutputKind::Counts,
            stages: SensorStages::none(),
        };
        write_sweep(dir.path(), &cfg).unwrap();
        let before = files(dir.path());
        assert_eq!(before.len(), 3);
        // A new sweep (another seed, a third run) whose third file cannot be written:
        // the first two are staged, then everything is discarded.
        std::fs::create_dir(dir.path().join("e_0p7.i32")).unwrap();
        cfg.base.seed = 99;
        cfg.runs = SimRun::campaign("e", &[0.2, 0.3, 0.4], &[0.5, 0.6, 0.7]).unwrap();
        assert!(write_sweep(dir.path(), &cfg).is_err());
        assert_eq!(files(dir.path()), before);
        // Without the obstacle it goes through and replaces the runs.
        std::fs::remove_dir(dir.path().join("e_0p7.i32")).unwrap();
        write_sweep(dir.path(), &cfg).unwrap();
        let after = files(dir.path());
        assert_eq!(after.len(), 4);
        assert_ne!(after[0], before[0]);
    }

    #[test]
    fn sweep_refuses_bad_lists_before_writing() {
        let dir = tempfile::tempdir().unwrap();
        let e = SimRun::campaign("a", &[0.2, 0.3], &[0.35]).unwrap_err();
        assert!(matches!(e, Error::InvalidParameter { param, .. } if param == Param::Currents));
        let e = SimRun::campaign("a", &[], &[]).unwrap_err();
        assert!(matches!(e, Error::InvalidParameter { param, .. } if param == Param::Intensities));
        let cfg = SweepConfig {
            base: GyroParams::default(),
            b0_1e8_deg2_per_h: 14.0,
            b1_1e8_deg2_per_h_v: -3.8,
            runs: SimRun::campaign("a", &[0.2], &[0.35]).unwrap(),
            format: SampleFormat::I32,
            output: OutputKind::Counts,
            stages: SensorStages::none(),
        };
        let e = write_sweep(&dir.path().join("x"), &cfg).unwrap_err();
        assert!(matches!(e, Error::InvalidParameter { param, .. } if param == Param::B1));
        assert!(!dir.path().join("x").exists());
        let cfg = SweepConfig {
            b1_1e8_deg2_per_h_v: 3.8,
            runs: vec![SimRun {
                campaign: "a".into(),
                current_ma: -1.0,
                intensity_v: 0.2,
            }],
            ..cfg
        };
        let e = write_sweep(&dir.path().join("x"), &cfg).unwrap_err();
        assert!(matches!(e, Error::InvalidParameter { param, .. } if param == Param::Currents));
        // Repeated currents get distinct files.
        let cfg = SweepConfig {
            runs: SimRun::campaign("a", &[0.2, 0.3], &[0.5, 0.5]).unwrap(),
            ..cfg
        };
        assert_eq!(cfg.file_names(), ["a_0p5.i32", "a_0p5_2.i32"]);
    }
}
