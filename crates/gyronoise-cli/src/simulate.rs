//! `gyronoise simulate run|sweep`: arguments and the command.

use crate::choices::{FormatArg, SimOutputArg};
use crate::progress::Bar;
use anyhow::Result;
use clap::{Args, Subcommand};
use gyronoise::sim::{
    write_sensor_run_with_progress, write_sweep, GyroParams, MarkovComponent, OutputKind,
    SampleFormat, SensorStages, SimRun, SineComponent, Spikes, SweepConfig, WhiteRate,
};
use gyronoise::Error;
use std::path::PathBuf;

/// `gyronoise simulate …`.
#[derive(Debug, Subcommand)]
pub enum SimulateCommand {
    /// Simulate one run and write it to a file.
    Run(RunArgs),
    /// Simulate a sweep of runs at several intensities: one counts file per run and DIR/manifest.toml.
    Sweep(SweepArgs),
}

/// Noise and readout flags shared by both commands.
#[derive(Debug, Args, Clone)]
pub struct NoiseArgs {
    /// Bias instability B, deg/h (flicker rate noise).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub bias_instability: f64,
    /// Rate random walk K, deg/h/sqrt(h).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub rrw: f64,
    /// Rate ramp R, deg/h^2.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub ramp: f64,
    /// Constant bias, deg/h (for example Earth rate).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub bias: f64,
    /// Scale factor K, pulses per radian.
    #[arg(long, default_value_t = 1.38e5, allow_negative_numbers = true)]
    pub scale_factor: f64,
    /// Readout resolution, counts per pulse (1 plain counting, 4 quadrature, more for interpolating readouts).
    #[arg(long, default_value_t = 1)]
    pub resolution: u32,
    /// Sample interval tau0, s.
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    pub tau0: f64,
    /// Number of samples per run.
    #[arg(long, default_value_t = 131_072)]
    pub samples: u64,
    /// Seed.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// File format.
    #[arg(long, value_enum, default_value = "text")]
    pub format: FormatArg,
    /// What to write.
    #[arg(long, value_enum, default_value = "counts")]
    pub output: SimOutputArg,
    /// Sensor-like components and output stages.
    #[command(flatten)]
    pub sensor: SensorArgs,
}

/// Sensor-like components and output stages, applied in the order of a real sensor:
/// physical rate (with --markov, --sine) at tau0/D -> --bandwidth low-pass ->
/// --moving-average and --decimation -> --lsb rounding -> --spikes.
#[derive(Debug, Args, Clone)]
#[command(next_help_heading = "Sensor stages")]
pub struct SensorArgs {
    /// A first-order Gauss-Markov rate component QC:TC: amplitude q_c in deg/h/sqrt(h)
    /// and correlation time T_c in s (IEEE 952 Annex C); repeat for several.
    #[arg(long, value_name = "QC:TC")]
    pub markov: Vec<String>,
    /// A sinusoidal rate component A:F or A:F:PHASE: amplitude in deg/h (peak), frequency in
    /// Hz, phase in degrees at the record's start (drawn from the seed when omitted);
    /// repeat for several.
    #[arg(long, value_name = "A:F[:PHASE]")]
    pub sine: Vec<String>,
    /// Output low-pass: the -3 dB bandwidth f_c in Hz of a first-order filter
    /// (T_c = 1/(2 pi f_c)), run as the one-pole IIR of a MEMS part at the internal rate.
    #[arg(long, value_name = "HZ")]
    pub bandwidth: Option<f64>,
    /// Moving average over N internal samples before the decimation (default: the
    /// decimation factor).
    #[arg(long, value_name = "N")]
    pub moving_average: Option<u32>,
    /// Decimation factor D: the physical rate and the low-pass run at D/tau0 internally,
    /// every D-th moving-average output is a sample.
    #[arg(long, value_name = "D", default_value_t = 1)]
    pub decimation: u32,
    /// Output rate quantization: round each rate sample to a multiple of this LSB, deg/h
    /// (0.05 deg/s = 180 deg/h).
    #[arg(long, value_name = "DEG_PER_H", allow_negative_numbers = true)]
    pub lsb: Option<f64>,
    /// Outliers S:P: with probability P per sample, add +S or -S deg/h (equally likely)
    /// to that one sample, after the LSB rounding.
    #[arg(long, value_name = "S:P")]
    pub spikes: Option<String>,
}

/// Splits `v` at `:` into numbers, `min..=max` of them, naming `flag` on error.
fn fields(flag: &'static str, v: &str, min: usize, max: usize, form: &str) -> Result<Vec<f64>> {
    let parts: Vec<&str> = v.split(':').collect();
    let bad = || Error::invalid(flag, v, &format!("expected {form}"));
    if parts.len() < min || parts.len() > max {
        return Err(bad().into());
    }
    parts
        .iter()
        .map(|p| p.trim().parse::<f64>().map_err(|_| bad().into()))
        .collect()
}

impl SensorArgs {
    fn stages(&self) -> Result<SensorStages> {
        let markov = self
            .markov
            .iter()
            .map(|v| {
                let f = fields("--markov", v, 2, 2, "QC:TC (deg/h/sqrt(h) : s)")?;
                Ok(MarkovComponent {
                    qc_deg_per_h_per_sqrt_h: f[0],
                    tc_s: f[1],
                })
            })
            .collect::<Result<Vec<_>>>()?;
        let sines = self
            .sine
            .iter()
            .map(|v| {
                let f = fields("--sine", v, 2, 3, "A:F[:PHASE] (deg/h : Hz : degrees)")?;
                Ok(SineComponent {
                    amplitude_deg_per_h: f[0],
                    frequency_hz: f[1],
                    phase_deg: f.get(2).copied(),
                })
            })
            .collect::<Result<Vec<_>>>()?;
        let spikes = match &self.spikes {
            None => None,
            Some(v) => {
                let f = fields("--spikes", v, 2, 2, "S:P (deg/h : probability per sample)")?;
                Some(Spikes {
                    size_deg_per_h: f[0],
                    probability: f[1],
                })
            }
        };
        Ok(SensorStages {
            markov,
            sines,
            lowpass_bandwidth_hz: self.bandwidth,
            moving_average_taps: self.moving_average,
            decimation: self.decimation,
            lsb_deg_per_h: self.lsb,
            spikes,
        })
    }
}

impl NoiseArgs {
    fn params(&self, white: WhiteRate) -> GyroParams {
        GyroParams {
            white,
            bias_instability_deg_per_h: self.bias_instability,
            rrw_deg_per_h_per_sqrt_h: self.rrw,
            ramp_deg_per_h2: self.ramp,
            bias_deg_per_h: self.bias,
            scale_factor_pulses_per_rad: self.scale_factor,
            resolution: self.resolution,
            tau0_s: self.tau0,
            n_samples: self.samples,
            seed: self.seed,
        }
    }
}

/// `gyronoise simulate run`.
#[derive(Debug, Args)]
pub struct RunArgs {
    /// The output file.
    #[arg(long)]
    pub out: PathBuf,
    /// ARW coefficient N, deg/sqrt(h).
    #[arg(long, allow_negative_numbers = true, conflicts_with_all = ["b0", "b1", "intensity"])]
    pub arw: Option<f64>,
    /// Non-quantum a1 part b0, 1e-8 deg^2/h (with --b1 and --intensity).
    #[arg(long, allow_negative_numbers = true, requires_all = ["b1", "intensity"])]
    pub b0: Option<f64>,
    /// Quantum coefficient b1, 1e-8 deg^2/h per volt of intensity.
    #[arg(long, allow_negative_numbers = true, requires_all = ["b0", "intensity"])]
    pub b1: Option<f64>,
    /// Detected intensity P, V.
    #[arg(long, allow_negative_numbers = true, requires_all = ["b0", "b1"])]
    pub intensity: Option<f64>,
    /// Noise and readout.
    #[command(flatten)]
    pub noise: NoiseArgs,
}

/// `gyronoise simulate sweep`.
#[derive(Debug, Args)]
pub struct SweepArgs {
    /// The output folder (created if missing).
    #[arg(long)]
    pub out: PathBuf,
    /// Non-quantum a1 part b0, 1e-8 deg^2/h.
    #[arg(long, allow_negative_numbers = true)]
    pub b0: f64,
    /// Quantum coefficient b1, 1e-8 deg^2/h per volt.
    #[arg(long, allow_negative_numbers = true)]
    pub b1: f64,
    /// Intensities P of the runs, V (comma list).
    #[arg(
        long,
        value_delimiter = ',',
        allow_negative_numbers = true,
        required = true
    )]
    pub intensities: Vec<f64>,
    /// Discharge currents of the runs, mA (comma list, one per intensity).
    #[arg(
        long,
        value_delimiter = ',',
        allow_negative_numbers = true,
        required = true
    )]
    pub currents: Vec<f64>,
    /// Campaign name.
    #[arg(long, default_value = "sim")]
    pub campaign: String,
    /// Noise and readout.
    #[command(flatten)]
    pub noise: NoiseArgs,
}

fn formats(n: &NoiseArgs) -> Result<(SampleFormat, OutputKind)> {
    Ok((n.format.into(), n.output.into()))
}

/// Runs `simulate`.
pub fn run(cmd: SimulateCommand, quiet: bool) -> Result<()> {
    match cmd {
        SimulateCommand::Run(a) => {
            let white = match (a.arw, a.b0, a.b1, a.intensity) {
                (Some(n), None, None, None) => WhiteRate::Arw {
                    arw_deg_per_sqrt_h: n,
                },
                (None, Some(b0), Some(b1), Some(p)) => WhiteRate::Split {
                    b0_1e8_deg2_per_h: b0,
                    b1_1e8_deg2_per_h_v: b1,
                    intensity_v: p,
                },
                (None, None, None, None) => WhiteRate::Arw {
                    arw_deg_per_sqrt_h: 0.0,
                },
                _ => {
                    return Err(Error::invalid(
                        "--arw",
                        "",
                        "give either --arw or all of --b0, --b1, --intensity",
                    )
                    .into())
                }
            };
            let (format, output) = formats(&a.noise)?;
            let params = a.noise.params(white);
            params.validate()?;
            let stages = a.noise.sensor.stages()?;
            stages.validate(params.tau0_s)?;
            let bar = Bar::new(params.n_samples, "simulating", quiet);
            let s = write_sensor_run_with_progress(
                &a.out,
                &params,
                &stages,
                output,
                format,
                &mut |done| bar.set(done),
            )?;
            bar.finish();
            eprintln!(
                "wrote {} samples ({} bytes) to {}; read it back with --input {} {}--tau0 {}",
                s.n_samples,
                s.bytes,
                s.path.display(),
                if output == OutputKind::Counts {
                    "counts"
                } else {
                    "rate"
                },
                if output == OutputKind::Counts {
                    format!("--scale-factor {} ", s.counts_per_rad)
                } else {
                    "--unit deg/h ".to_string()
                },
                a.noise.tau0
            );
            Ok(())
        }
        SimulateCommand::Sweep(a) => {
            let (format, output) = formats(&a.noise)?;
            let cfg = SweepConfig {
                base: a.noise.params(WhiteRate::Arw {
                    arw_deg_per_sqrt_h: 0.0,
                }),
                b0_1e8_deg2_per_h: a.b0,
                b1_1e8_deg2_per_h_v: a.b1,
                runs: SimRun::campaign(&a.campaign, &a.intensities, &a.currents)?,
                format,
                output,
                stages: a.noise.sensor.stages()?,
            };
            let s = write_sweep(&a.out, &cfg)?;
            eprintln!(
                "wrote {} runs and {}; analyse with: gyronoise sweep {}",
                s.runs.len(),
                s.manifest.display(),
                s.manifest.display()
            );
            Ok(())
        }
    }
}
