//! Sensor-like components and output stages of a simulated run, beyond the eq. 1 noise of
//! [`GyroParams`](super::GyroParams): Gauss–Markov and sinusoidal rate components, a
//! first-order low-pass output filter, an N-tap moving average with decimation, the
//! quantization of the output rate to an LSB step, and outliers (spikes).
//!
//! ## The chain
//!
//! A real MEMS gyro samples its physical rate fast, filters it, decimates it to the output
//! rate, rounds it to its register's LSB and sends it (where a glitch can corrupt a
//! sample). The simulator follows that order:
//!
//! 1. **physical rate** at the internal interval `h = tau0 / D` (`D` the decimation,
//!    `--decimation`, 1 by default): every component of [`GyroParams`](super::GyroParams)
//!    (white, flicker, random walk, ramp, bias) plus the [`MarkovComponent`]s and
//!    [`SineComponent`]s, each as the mean over its interval `h` (the Gauss–Markov
//!    interval means are drawn exactly, jointly with the state; the sinusoid's mean is
//!    `A sin(2 pi f t_mid + phi) sin(pi f h) / (pi f h)`);
//! 2. **low-pass** (`--bandwidth F`, -3 dB bandwidth `f_c` in Hz of the continuous
//!    first-order filter, `T_c = 1 / (2 pi f_c)`): the one-pole IIR a MEMS part's digital
//!    filter is, `y_k = y_{k-1} + alpha (x_k - y_{k-1})` with `alpha = 1 - exp(-h / T_c)`
//!    (the continuous filter's pole, matched; unit gain at DC, so the white level seen at
//!    long tau is kept exactly). When `f_c` is not well below `1 / h` the discrete filter's
//!    own -3 dB point differs from `f_c`; its Allan variance is given exactly by
//!    [`analytic::WhiteChain`](super::analytic::WhiteChain);
//! 3. **moving average and decimation** (`--moving-average N`, `--decimation D`): the mean
//!    of the last `N` internal samples, taken every `D`-th internal sample (`N = D` by
//!    default: each output sample is the mean of its own `D` internal samples);
//! 4. **LSB quantization** (`--lsb Q`, deg/h): the output rate rounded to the nearest
//!    multiple of `Q` (a register's rounding of the rate, unlike the counting readout
//!    which quantizes the angle);
//! 5. **spikes** (`--spikes S:P`): with probability `P` per output sample, independently,
//!    `+S` or `-S` (equally likely) is added to that one sample (after the rounding, as a
//!    corrupted transfer; give `S` as a multiple of the LSB to keep the output on its
//!    grid).
//!
//! The counting readout (`--output counts` or `rate`) then counts the angle of this
//! output rate at `tau0`; `--output ideal-rate` writes the output rate itself.
//!
//! The filters start `30 T_c / h` internal samples (plus `N - D` for the moving average)
//! before the record, so the record starts in the stationary state (the transient is
//! `exp(-30)` of the start value). The Markov states start from their stationary
//! distribution.
//!
//! Every component and stage draws from its own random stream of the seed, and with no
//! component or stage the simulator is the plain eq. 1 simulator, output bit for bit.

use super::{rng_for, stream};
use crate::error::{Error, Param, Result};
use crate::units::S_PER_H;
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use std::f64::consts::PI;

/// A first-order Gauss–Markov (exponentially correlated) rate component (IEEE Std
/// 952-1997, Annex C): `dOmega/dt = -Omega / T_c + q_c w(t)`, `w` unit white noise. Its
/// variance is `q_c^2 T_c / 2`; its Allan variance rises as `q_c^2 tau / 3` for
/// `tau << T_c` and falls as `(q_c T_c)^2 / tau` for `tau >> T_c`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MarkovComponent {
    /// The amplitude q_c, deg/h/sqrt(h) (the unit of a rate random walk).
    pub qc_deg_per_h_per_sqrt_h: f64,
    /// The correlation time T_c, s.
    pub tc_s: f64,
}

impl MarkovComponent {
    /// The stationary standard deviation `q_c sqrt(T_c / 2)`, deg/h.
    pub fn sigma_deg_per_h(&self) -> f64 {
        self.qc_deg_per_h_per_sqrt_h * (self.tc_s / S_PER_H / 2.0).sqrt()
    }
}

/// A sinusoidal rate component `A sin(2 pi f t + phi)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SineComponent {
    /// The amplitude A (peak), deg/h.
    pub amplitude_deg_per_h: f64,
    /// The frequency f, Hz.
    pub frequency_hz: f64,
    /// The phase phi at the start of the record, degrees; `None` draws it uniformly from
    /// the seed (the Allan variance of IEEE Std 952 Annex C is the mean over the phase).
    pub phase_deg: Option<f64>,
}

/// Outliers: single-sample spikes of either sign.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Spikes {
    /// The size S of a spike, deg/h.
    pub size_deg_per_h: f64,
    /// The probability P of a spike in each output sample.
    pub probability: f64,
}

/// The sensor-like components and output stages of a run (see the [module
/// docs](self)). The default has none: the run is the plain eq. 1 simulation.
#[derive(Debug, Clone, PartialEq)]
pub struct SensorStages {
    /// Gauss–Markov rate components (`--markov`, repeatable).
    pub markov: Vec<MarkovComponent>,
    /// Sinusoidal rate components (`--sine`, repeatable).
    pub sines: Vec<SineComponent>,
    /// The -3 dB bandwidth f_c of the first-order low-pass (`--bandwidth`), Hz.
    pub lowpass_bandwidth_hz: Option<f64>,
    /// Taps of the moving average (`--moving-average`); `None` is the decimation factor.
    pub moving_average_taps: Option<u32>,
    /// The decimation factor D (`--decimation`): the simulator runs at `tau0 / D`
    /// internally; 1 is no decimation.
    pub decimation: u32,
    /// The LSB step of the output rate (`--lsb`), deg/h.
    pub lsb_deg_per_h: Option<f64>,
    /// Outliers (`--spikes`).
    pub spikes: Option<Spikes>,
}

/// Largest moving average and decimation factor accepted (the ring buffer's size).
pub const MAX_TAPS: u32 = 1 << 20;
/// Largest low-pass time constant accepted, in internal samples (its warm-up is 30 times
/// this).
pub const MAX_TC_OVER_H: f64 = 1e7;
/// Warm-up of the low-pass, in time constants.
const LOWPASS_WARMUP_TC: f64 = 30.0;

impl Default for SensorStages {
    /// No component and no stage (decimation 1).
    fn default() -> Self {
        SensorStages {
            markov: Vec::new(),
            sines: Vec::new(),
            lowpass_bandwidth_hz: None,
            moving_average_taps: None,
            decimation: 1,
            lsb_deg_per_h: None,
            spikes: None,
        }
    }
}

impl SensorStages {
    /// No component and no stage: [`SensorStages::default`].
    pub fn none() -> SensorStages {
        SensorStages::default()
    }

    /// The decimation factor.
    pub fn decimation(&self) -> u32 {
        self.decimation
    }

    /// The moving average's taps (the decimation factor when unset).
    pub fn taps(&self) -> u32 {
        self.moving_average_taps.unwrap_or(self.decimation())
    }

    /// The low-pass time constant `T_c = 1 / (2 pi f_c)`, s.
    pub fn lowpass_tc_s(&self) -> Option<f64> {
        self.lowpass_bandwidth_hz.map(|f| 1.0 / (2.0 * PI * f))
    }

    /// True when there is nothing beyond the eq. 1 simulation.
    pub fn is_empty(&self) -> bool {
        self.markov.is_empty()
            && self.sines.is_empty()
            && !self.has_output_stages()
            && self.decimation() == 1
    }

    /// True when the output goes through a filter, LSB or spikes stage.
    pub(crate) fn has_output_stages(&self) -> bool {
        self.lowpass_bandwidth_hz.is_some()
            || self.taps() != 1
            || self.decimation() != 1
            || self.lsb_deg_per_h.is_some()
            || self.spikes.is_some()
    }

    /// Checks every value, naming the parameter ([`Param`]); `tau0_s` is the output
    /// interval.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a negative or non-finite amplitude, a correlation
    /// time, frequency, bandwidth or LSB that is not a positive finite number, taps or
    /// decimation 0 or above [`MAX_TAPS`], a spike probability outside `[0, 1]`, or a
    /// low-pass slower than [`MAX_TC_OVER_H`] internal samples.
    pub fn validate(&self, tau0_s: f64) -> Result<()> {
        for m in &self.markov {
            let v = format!("{}:{}", m.qc_deg_per_h_per_sqrt_h, m.tc_s);
            if !(m.qc_deg_per_h_per_sqrt_h.is_finite() && m.qc_deg_per_h_per_sqrt_h >= 0.0) {
                return Err(Error::invalid(
                    Param::Markov,
                    v,
                    "the amplitude q_c must be a finite number >= 0 (deg/h/sqrt(h))",
                ));
            }
            if !(m.tc_s.is_finite() && m.tc_s > 0.0) {
                return Err(Error::invalid(
                    Param::Markov,
                    v,
                    "the correlation time T_c must be a positive number of seconds",
                ));
            }
        }
        for s in &self.sines {
            let v = format!(
                "{}:{}{}",
                s.amplitude_deg_per_h,
                s.frequency_hz,
                s.phase_deg.map_or(String::new(), |p| format!(":{p}"))
            );
            if !(s.amplitude_deg_per_h.is_finite() && s.amplitude_deg_per_h >= 0.0) {
                return Err(Error::invalid(
                    Param::Sine,
                    v,
                    "the amplitude must be a finite number >= 0 (deg/h)",
                ));
            }
            if !(s.frequency_hz.is_finite() && s.frequency_hz > 0.0) {
                return Err(Error::invalid(
                    Param::Sine,
                    v,
                    "the frequency must be a positive number of Hz",
                ));
            }
            if s.phase_deg.is_some_and(|p| !p.is_finite()) {
                return Err(Error::invalid(
                    Param::Sine,
                    v,
                    "the phase must be a finite number of degrees",
                ));
            }
        }
        for (flag, n) in [
            (Param::Decimation, self.decimation()),
            (Param::MovingAverage, self.taps()),
        ] {
            if n == 0 || n > MAX_TAPS {
                return Err(Error::invalid(
                    flag,
                    n,
                    &format!("must be a whole number from 1 to {MAX_TAPS}"),
                ));
            }
        }
        if let Some(f) = self.lowpass_bandwidth_hz {
            if !(f.is_finite() && f > 0.0) {
                return Err(Error::invalid(
                    Param::Bandwidth,
                    f,
                    "the low-pass bandwidth must be a positive number of Hz",
                ));
            }
            let h = tau0_s / self.decimation() as f64;
            if 1.0 / (2.0 * PI * f) / h > MAX_TC_OVER_H {
                return Err(Error::invalid(
                    Param::Bandwidth,
                    f,
                    &format!(
                        "the filter's time constant is more than {MAX_TC_OVER_H:e} internal \
                         samples; raise the bandwidth"
                    ),
                ));
            }
        }
        if let Some(q) = self.lsb_deg_per_h {
            if !(q.is_finite() && q > 0.0) {
                return Err(Error::invalid(
                    Param::Lsb,
                    q,
                    "the LSB must be a positive number of deg/h",
                ));
            }
        }
        if let Some(s) = self.spikes {
            let v = format!("{}:{}", s.size_deg_per_h, s.probability);
            if !(s.size_deg_per_h.is_finite() && s.size_deg_per_h >= 0.0) {
                return Err(Error::invalid(
                    Param::Spikes,
                    v,
                    "the spike size must be a finite number >= 0 (deg/h)",
                ));
            }
            if !(s.probability.is_finite() && (0.0..=1.0).contains(&s.probability)) {
                return Err(Error::invalid(
                    Param::Spikes,
                    v,
                    "the spike probability per sample must be in [0, 1]",
                ));
            }
        }
        Ok(())
    }

    /// Internal samples generated before the record's first: the moving average's
    /// `N - D` and the low-pass's warm-up.
    pub(crate) fn warmup_samples(&self, tau0_s: f64) -> u64 {
        let d = self.decimation() as u64;
        let ma = (self.taps() as u64).saturating_sub(d);
        let lp = self.lowpass_tc_s().map_or(0, |tc| {
            let h = tau0_s / d as f64;
            (LOWPASS_WARMUP_TC * tc / h).ceil() as u64
        });
        ma + lp
    }
}

/// The state of one Gauss–Markov component: its value at the start of the interval and
/// the exact joint step of (value at the end, mean over the interval).
#[derive(Debug, Clone)]
pub(crate) struct Markov {
    x: f64,
    /// `exp(-h / T_c)`.
    a: f64,
    /// `1 - a`, over `h / T_c` (the weight of the start value in the interval mean).
    w0: f64,
    /// Cholesky factors of the innovations, deg/h: end value `l11 z1`, interval mean
    /// `l21 z1 + l22 z2`.
    l11: f64,
    l21: f64,
    l22: f64,
    rng: ChaCha8Rng,
}

/// `x - 2 (1 - e^-x) + (1 - e^-2x) / 2`, the variance of the integral's innovation over
/// `q_c^2 T_c^3`, with its series where it cancels.
fn integral_innovation(x: f64) -> f64 {
    if x < 1e-3 {
        x * x * x * (1.0 / 3.0 - x / 4.0 + 7.0 * x * x / 60.0 - x * x * x / 24.0)
    } else {
        x + 2.0 * (-x).exp_m1() - 0.5 * (-2.0 * x).exp_m1()
    }
}

impl Markov {
    /// For `c` at the internal interval `h_s`, starting from the stationary distribution.
    pub(crate) fn new(c: &MarkovComponent, h_s: f64, mut rng: ChaCha8Rng) -> Markov {
        let t_h = c.tc_s / S_PER_H;
        let q = c.qc_deg_per_h_per_sqrt_h;
        let x = h_s / c.tc_s;
        let a = (-x).exp();
        let one_minus_a = -(-x).exp_m1();
        // Unit: q^2 T_c (deg/h)^2. Over one interval, with e1 the end value's innovation
        // and e2 = (integral of the interval) / T_c - (1 - a) x0:
        // Var e1 = (1 - a^2) / 2, Cov = (1 - a)^2 / 2, Var e2 = integral_innovation(x).
        let var = q * q * t_h;
        let v1 = -(-2.0 * x).exp_m1() / 2.0;
        let c12 = one_minus_a * one_minus_a / 2.0;
        let cond = (integral_innovation(x) - one_minus_a.powi(3) / (2.0 * (1.0 + a))).max(0.0);
        let l11 = (var * v1).sqrt();
        let l21 = if v1 > 0.0 { c12 / v1.sqrt() } else { 0.0 } * var.sqrt() / x;
        let l22 = (var * cond).sqrt() / x;
        let x0 = c.sigma_deg_per_h() * rng.sample::<f64, _>(StandardNormal);
        Markov {
            x: x0,
            a,
            w0: one_minus_a / x,
            l11,
            l21,
            l22,
            rng,
        }
    }

    /// Adds the next interval means to `out`.
    pub(crate) fn add_to(&mut self, out: &mut [f64]) {
        for o in out.iter_mut() {
            let z1: f64 = self.rng.sample(StandardNormal);
            let z2: f64 = self.rng.sample(StandardNormal);
            *o += self.w0 * self.x + self.l21 * z1 + self.l22 * z2;
            self.x = self.a * self.x + self.l11 * z1;
        }
    }
}

/// A sinusoid's interval means.
#[derive(Debug, Clone)]
pub(crate) struct Sine {
    /// `A sin(pi f h) / (pi f h)`, deg/h.
    amp: f64,
    /// Cycles per internal sample, `f h`.
    cycles_per_sample: f64,
    /// Phase, rad.
    phase: f64,
}

impl Sine {
    pub(crate) fn new(c: &SineComponent, h_s: f64, phase_rng: &mut ChaCha8Rng) -> Sine {
        let u = PI * c.frequency_hz * h_s;
        let sinc = if u == 0.0 { 1.0 } else { u.sin() / u };
        // The random phase is drawn for every component, given or not, so that giving
        // one component's phase leaves the others' draws alone.
        let drawn = 2.0 * PI * phase_rng.random::<f64>();
        Sine {
            amp: c.amplitude_deg_per_h * sinc,
            cycles_per_sample: c.frequency_hz * h_s,
            phase: c.phase_deg.map_or(drawn, f64::to_radians),
        }
    }

    /// Adds the means of internal samples `first..` (counted from the record's start,
    /// negative in the warm-up) to `out`.
    pub(crate) fn add_to(&self, first: i64, out: &mut [f64]) {
        for (j, o) in out.iter_mut().enumerate() {
            let cycles = self.cycles_per_sample * ((first + j as i64) as f64 + 0.5);
            let frac = cycles - cycles.floor();
            *o += self.amp * (2.0 * PI * frac + self.phase).sin();
        }
    }
}

/// The output stages: low-pass, moving average, decimation, LSB, spikes.
#[derive(Debug, Clone)]
pub(crate) struct Chain {
    alpha: Option<f64>,
    lp: Option<f64>,
    ring: Box<[f64]>,
    ring_pos: usize,
    decimation: u32,
    since_output: u32,
    warmup_left: u64,
    lsb: Option<f64>,
    spikes: Option<(Spikes, ChaCha8Rng)>,
    /// Internal samples generated and not yet consumed.
    buf: Box<[f64]>,
    buf_len: usize,
    buf_pos: usize,
}

impl Chain {
    pub(crate) fn new(s: &SensorStages, tau0_s: f64, seed: u64) -> Chain {
        let h = tau0_s / s.decimation() as f64;
        Chain {
            alpha: s.lowpass_tc_s().map(|tc| -(-h / tc).exp_m1()),
            lp: None,
            ring: vec![0.0; s.taps() as usize].into_boxed_slice(),
            ring_pos: 0,
            decimation: s.decimation(),
            since_output: 0,
            warmup_left: s.warmup_samples(tau0_s),
            lsb: s.lsb_deg_per_h,
            spikes: s.spikes.map(|p| (p, rng_for(seed, stream::SPIKES))),
            buf: vec![0.0; super::BLOCK].into_boxed_slice(),
            buf_len: 0,
            buf_pos: 0,
        }
    }

    /// Bytes of heap state.
    pub(crate) fn heap_bytes(&self) -> usize {
        (self.ring.len() + self.buf.len()) * std::mem::size_of::<f64>()
    }

    /// Fills `out` with output samples, pulling internal samples from `next_internal`
    /// (which fills a buffer with the next internal samples).
    pub(crate) fn fill(&mut self, out: &mut [f64], next_internal: &mut dyn FnMut(&mut [f64])) {
        let taps = self.ring.len();
        for o in out.iter_mut() {
            loop {
                if self.buf_pos == self.buf_len {
                    next_internal(&mut self.buf);
                    self.buf_len = self.buf.len();
                    self.buf_pos = 0;
                }
                let mut x = self.buf[self.buf_pos];
                self.buf_pos += 1;
                if let Some(alpha) = self.alpha {
                    let y = match self.lp {
                        Some(y) => y + alpha * (x - y),
                        None => x,
                    };
                    self.lp = Some(y);
                    x = y;
                }
                self.ring[self.ring_pos] = x;
                self.ring_pos = if self.ring_pos + 1 == taps {
                    0
                } else {
                    self.ring_pos + 1
                };
                if self.warmup_left > 0 {
                    self.warmup_left -= 1;
                    continue;
                }
                self.since_output += 1;
                if self.since_output == self.decimation {
                    self.since_output = 0;
                    break;
                }
            }
            let mut y = if taps == 1 {
                self.ring[0]
            } else {
                self.ring.iter().sum::<f64>() / taps as f64
            };
            if let Some(q) = self.lsb {
                y = (y / q).round() * q;
            }
            if let Some((s, rng)) = self.spikes.as_mut() {
                if rng.random::<f64>() < s.probability {
                    y += if rng.random::<bool>() {
                        s.size_deg_per_h
                    } else {
                        -s.size_deg_per_h
                    };
                }
            }
            *o = y;
        }
    }
}
