//! The spectral view of a run: the one-sided Welch power spectral density of the rate,
//! with chi-squared confidence bands, the white level read off as a noise density, and
//! the spectral lines that stand above the local background.
//!
//! Conventions (docs/psd.md):
//!
//! - **Estimator** (Welch 1967, IEEE Trans. Audio Electroacoust. 15(2), 70-73): segments
//!   of `L` rate samples with 50 % overlap, each with its mean removed and multiplied by
//!   the periodic Hann window `w_t = 1/2 - 1/2 cos(2 pi t / L)`; the periodogram of each is
//!   `|sum_t w_t y_t e^{-2 pi i k t / L}|^2 * tau0 / sum_t w_t^2`, doubled for the one-sided
//!   density, and the segments' periodograms are averaged. Units: the rate unit squared
//!   per Hz. The integral of the one-sided density over `0 .. 1/(2 tau0)` is the rate's
//!   variance, so white rate noise of per-sample standard deviation `sigma` has the level
//!   `2 sigma^2 tau0`. Only the interior bins `0 < f < 1/(2 tau0)` are reported (the
//!   zero-frequency bin is removed with each segment's mean, and the Nyquist bin has half
//!   the degrees of freedom). The same estimator as `scipy.signal.welch` with its defaults
//!   (`window='hann'`, `noverlap=L/2`, `detrend='constant'`, `scaling='density'`), which
//!   reads the records the same way.
//! - **Degrees of freedom.** Each interior bin of the average is approximately
//!   `sigma^2 chi^2_nu / nu` distributed with (Percival & Walden 1993, *Spectral Analysis
//!   for Physical Applications*, eq. 292b)
//!   `nu = 2 K / (1 + 2 sum_{m=1}^{K-1} (1 - m/K) rho(m)^2)`, `rho(m) = sum_t w_t w_{t+mS} /
//!   sum_t w_t^2`, with `K` segments at the shift `S = L/2`; computed from the window itself.
//!   For the Hann window at 50 % overlap `rho(1) = 1/6` and this is P&W eq. 292c,
//!   `nu = 36 K^2 / (19 K - 1)`, about `1.89 K`. (Welch's own 11/9 variance ratio is for
//!   his Parzen-like window, not the Hann window used here.)
//! - **Bands** at confidence `c`: `S nu / chi^2_nu((1+c)/2) <= S_true <= S nu /
//!   chi^2_nu((1-c)/2)`.
//! - **Noise density** of white rate noise: `N = sqrt(S / 2)` in rate unit / sqrt(Hz) (the
//!   two-sided density, which is the IEEE angle random walk coefficient: docs/psd.md, IEEE Std
//!   952-1997 Annex C); for a deg/h series also in deg/sqrt(h) (`/ 60`).

use crate::error::{Error, Param, Result};
use crate::series::Series;
use crate::units::SeriesUnit;
use realfft::RealFftPlanner;
use serde::{Deserialize, Serialize};
use statrs::distribution::{ChiSquared, ContinuousCDF};

/// The shortest segment the estimator accepts (eight interior bins at most of the Hann
/// window's four-bin main lobe).
pub const MIN_SEGMENT_LEN: usize = 16;
/// The default segment length is the largest power of two with at least this many
/// non-overlapping segments in the record (31 at 50 % overlap, nu about 59 per bin): narrow
/// enough bands to read a level at a glance, and bins fine enough (0.003 Hz for 0.9 h at
/// 100 Hz) to separate the lines of a MEMS record.
pub const DEFAULT_MIN_SEGMENTS: usize = 16;
/// The default segment length is at most this (2^20 samples): longer segments resolve
/// nothing a gyro record needs and cost memory.
pub const MAX_DEFAULT_SEGMENT_LEN: usize = 1 << 20;
/// False-alarm probability of the line search over the whole spectrum (Bonferroni over
/// the bins): a record of pure noise shows a spurious line in about 1 % of records.
pub const LINE_FALSE_ALARM: f64 = 0.01;
/// Half-width in bins of the span a line's power is summed over: the Hann window's main
/// lobe is four bins wide, so +-2 bins hold all but the sidelobes (-31 dB) of a sinusoid
/// anywhere between two bins.
const LINE_HALF_WIDTH: usize = 2;
/// Bins left out of the local background on each side of a candidate line.
const LINE_GUARD: usize = 3;
/// Confidence level at which the octave bands' levels must together agree with the white
/// plateau's pooled level to belong to it (each band at this level over the band count).
const PLATEAU_AGREEMENT: f64 = 0.99;

/// Options of [`welch`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PsdOptions {
    /// Segment length in samples; `None` for the default ([`default_segment_len`]).
    pub segment_len: Option<usize>,
    /// Two-sided confidence level of the bands and of the white level's interval.
    pub confidence: f64,
}

impl Default for PsdOptions {
    fn default() -> Self {
        PsdOptions {
            segment_len: None,
            confidence: crate::confidence::DEFAULT_CONFIDENCE,
        }
    }
}

/// A value with its interval.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Interval {
    /// The estimate.
    pub value: f64,
    /// Lower bound.
    pub low: f64,
    /// Upper bound.
    pub high: f64,
}

impl Interval {
    fn map(self, f: impl Fn(f64) -> f64) -> Interval {
        Interval {
            value: f(self.value),
            low: f(self.low),
            high: f(self.high),
        }
    }
}

/// The white level read off the spectrum: the widest run of octave bands whose levels
/// agree with their pooled level.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct WhiteLevel {
    /// The one-sided density, rate unit^2/Hz, with its interval.
    pub psd: Interval,
    /// The noise density `sqrt(psd / 2)`, rate unit/sqrt(Hz).
    pub density: Interval,
    /// The same in deg/sqrt(h) (the angle random walk N), for a deg/h series.
    pub arw_deg_per_sqrt_h: Option<Interval>,
    /// Lower end of the frequency band read, Hz.
    pub f_low_hz: f64,
    /// Upper end of the band, Hz.
    pub f_high_hz: f64,
    /// Bins averaged (lines left out).
    pub n_bins: usize,
    /// Degrees of freedom of the level (bins' correlation accounted).
    pub dof: f64,
}

/// A spectral line above the local background.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Line {
    /// Frequency, Hz (the power-weighted centre of the line's bins).
    pub frequency_hz: f64,
    /// Amplitude `Omega_0` of the sinusoid `Omega_0 sin(2 pi f t)` that has the line's
    /// power above the background, in the rate unit.
    pub amplitude: f64,
    /// The peak bin's density over the local background.
    pub ratio: f64,
}

/// A Welch spectrum of one run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Psd {
    /// Sampling interval, s.
    pub tau0_s: f64,
    /// The rate unit (densities in its square per Hz).
    pub unit: SeriesUnit,
    /// Samples per segment.
    pub segment_len: usize,
    /// Segments averaged (50 % overlap).
    pub n_segments: usize,
    /// Degrees of freedom of each bin.
    pub dof: f64,
    /// Confidence level of the bands.
    pub confidence: f64,
    /// The bins' frequencies, Hz.
    pub frequency_hz: Vec<f64>,
    /// One-sided density, rate unit^2/Hz.
    pub psd: Vec<f64>,
    /// Lower band.
    pub psd_low: Vec<f64>,
    /// Upper band.
    pub psd_high: Vec<f64>,
    /// The white level, when the spectrum has a flat stretch of at least two octaves.
    pub white: Option<WhiteLevel>,
    /// Lines above the local background, by frequency.
    pub lines: Vec<Line>,
}

impl Psd {
    /// Each bin's noise density `sqrt(psd / 2)`, rate unit/sqrt(Hz): the two-sided
    /// amplitude density, which is the IEEE angle random walk coefficient where the
    /// spectrum is white (the module's conventions).
    pub fn noise_density(&self) -> impl Iterator<Item = f64> + '_ {
        self.psd.iter().map(|s| (s / 2.0).sqrt())
    }
}

/// The default segment length for `n` samples: the largest power of two with
/// [`DEFAULT_MIN_SEGMENTS`] non-overlapping segments in the record, between
/// [`MIN_SEGMENT_LEN`] and [`MAX_DEFAULT_SEGMENT_LEN`].
pub fn default_segment_len(n: usize) -> usize {
    let fit = (n / DEFAULT_MIN_SEGMENTS).max(MIN_SEGMENT_LEN);
    let p = 1usize << (usize::BITS - 1 - fit.leading_zeros());
    p.clamp(MIN_SEGMENT_LEN, MAX_DEFAULT_SEGMENT_LEN)
}

/// The periodic Hann window of length `l`.
fn hann(l: usize) -> Vec<f64> {
    (0..l)
        .map(|t| 0.5 - 0.5 * (2.0 * std::f64::consts::PI * t as f64 / l as f64).cos())
        .collect()
}

/// Degrees of freedom of a Welch average of `k` segments of window `w` shifted by `s`
/// (Percival & Walden 1993, eq. 292b).
pub fn welch_dof(w: &[f64], k: usize, s: usize) -> f64 {
    let ww: f64 = w.iter().map(|x| x * x).sum();
    let mut sum = 0.0;
    for m in 1..k {
        let shift = m * s;
        if shift >= w.len() {
            break;
        }
        let rho: f64 = (0..w.len() - shift)
            .map(|t| w[t] * w[t + shift])
            .sum::<f64>()
            / ww;
        sum += (1.0 - m as f64 / k as f64) * rho * rho;
    }
    2.0 * k as f64 / (1.0 + 2.0 * sum)
}

/// Squared correlation of two bins `j` apart of a windowed periodogram of white noise:
/// `|sum_t w_t^2 e^{-2 pi i j t / L}|^2 / (sum_t w_t^2)^2` (Percival & Walden 1993, §6.6):
/// 4/9 for neighbours of the Hann window, 1/36 two apart, 0 beyond.
fn bin_correlation(w: &[f64], j: usize) -> f64 {
    let l = w.len() as f64;
    let (mut re, mut im, mut ww) = (0.0, 0.0, 0.0);
    for (t, x) in w.iter().enumerate() {
        let p = x * x;
        let a = 2.0 * std::f64::consts::PI * (j * t) as f64 / l;
        re += p * a.cos();
        im -= p * a.sin();
        ww += p;
    }
    (re * re + im * im) / (ww * ww)
}

/// The interval `[S nu / chi2((1+c)/2), S nu / chi2((1-c)/2)]` of a density with `nu`
/// degrees of freedom, as factors of `S`.
fn chi2_factors(nu: f64, confidence: f64) -> Result<(f64, f64)> {
    let d = ChiSquared::new(nu).map_err(|e| Error::Numerical(format!("chi-squared({nu}): {e}")))?;
    let hi_q = d.inverse_cdf(0.5 + confidence / 2.0);
    let lo_q = d.inverse_cdf(0.5 - confidence / 2.0);
    Ok((nu / hi_q, nu / lo_q))
}

/// The one-sided Welch PSD of `series`' rate, its bands, white level and lines.
///
/// # Errors
/// [`Error::GapsNotSupported`] for a series with missing samples;
/// [`Error::InvalidParameter`] naming [`Param::Confidence`] or the segment length
/// (`segment_len`) when outside its range; [`Error::TooFewSamples`] when the record holds
/// fewer than two segments.
///
/// # Examples
/// ```
/// use gyronoise::{psd, Series, SeriesUnit};
/// let rate: Vec<f64> = (0..4096).map(|k| ((k * 7919) % 101) as f64 - 50.0).collect();
/// let s = Series::from_rate(&rate, 0.01, SeriesUnit::DegPerHour).unwrap();
/// let p = psd::welch(&s, &psd::PsdOptions::default()).unwrap();
/// assert_eq!(p.segment_len, 256);
/// assert_eq!(p.frequency_hz.len(), 127);
/// ```
pub fn welch(series: &Series, opts: &PsdOptions) -> Result<Psd> {
    if series.n_missing() > 0 {
        return Err(Error::GapsNotSupported {
            estimator: "the Welch spectrum (psd)".into(),
            n_missing: series.n_missing(),
        });
    }
    let rate: Vec<f64> = series.rates().collect();
    welch_of_rates(&rate, series.tau0_s(), series.unit(), opts)
}

/// [`welch`] of the rate samples `rate` (no gaps) at `tau0`, in `unit`.
fn welch_of_rates(rate: &[f64], tau0: f64, unit: SeriesUnit, opts: &PsdOptions) -> Result<Psd> {
    crate::confidence::check_confidence(opts.confidence)?;
    let n = rate.len();
    let l = match opts.segment_len {
        Some(l) => l,
        None => default_segment_len(n),
    };
    if l < MIN_SEGMENT_LEN {
        return Err(Error::invalid(
            Param::Named("segment_len"),
            l,
            &format!("a segment needs at least {MIN_SEGMENT_LEN} samples"),
        ));
    }
    let s = l / 2;
    if n < l + s {
        return Err(Error::TooFewSamples {
            what: format!("a Welch spectrum with segments of {l} samples (two, overlapping)"),
            needed: (l + s) as u64,
            have: n as u64,
        });
    }
    let k = (n - l) / s + 1;
    let w = hann(l);
    let ww: f64 = w.iter().map(|x| x * x).sum();
    let n_bins = (l - 1) / 2;
    let mut acc = vec![0.0; n_bins];
    let mut planner = RealFftPlanner::<f64>::new();
    let fft = planner.plan_fft_forward(l);
    let mut input = fft.make_input_vec();
    let mut spec = fft.make_output_vec();
    for seg in 0..k {
        let y = &rate[seg * s..seg * s + l];
        let mean = y.iter().sum::<f64>() / l as f64;
        for ((dst, &v), &wt) in input.iter_mut().zip(y).zip(&w) {
            *dst = (v - mean) * wt;
        }
        fft.process(&mut input, &mut spec)
            .map_err(|e| Error::Numerical(format!("FFT: {e}")))?;
        for (a, c) in acc.iter_mut().zip(&spec[1..=n_bins]) {
            *a += c.norm_sqr();
        }
    }
    let scale = 2.0 * tau0 / (ww * k as f64);
    let psd: Vec<f64> = acc.iter().map(|a| a * scale).collect();
    let frequency_hz: Vec<f64> = (1..=n_bins).map(|j| j as f64 / (l as f64 * tau0)).collect();
    let dof = welch_dof(&w, k, s);
    let (flo, fhi) = chi2_factors(dof, opts.confidence)?;
    let lines_at = find_lines(&psd, dof)?;
    let df = 1.0 / (l as f64 * tau0);
    let lines = lines_at
        .iter()
        .map(|&(i, bg)| line_at(&psd, &frequency_hz, i, bg, df))
        .collect();
    let mut excluded = vec![false; n_bins];
    for &(i, _) in &lines_at {
        let lo = i.saturating_sub(LINE_HALF_WIDTH);
        let hi = (i + LINE_HALF_WIDTH).min(n_bins - 1);
        excluded[lo..=hi].iter_mut().for_each(|e| *e = true);
    }
    let corr: Vec<f64> = (1..=4).map(|j| bin_correlation(&w, j)).collect();
    let white = white_level(
        &psd,
        &frequency_hz,
        &excluded,
        dof,
        &corr,
        opts.confidence,
        unit,
    )?;
    Ok(Psd {
        tau0_s: tau0,
        unit,
        segment_len: l,
        n_segments: k,
        dof,
        confidence: opts.confidence,
        psd_low: psd.iter().map(|p| p * flo).collect(),
        psd_high: psd.iter().map(|p| p * fhi).collect(),
        frequency_hz,
        psd,
        white,
        lines,
    })
}

/// Samples the fit's line scan ([`record_lines`]) reads at most: its cost stays a small
/// share of the Allan pass at any record length.
pub const LINE_SCAN_MAX_SAMPLES: usize = 1 << 20;
/// Segment length of the line scan, at most: bins of `1 / (4096 tau0)` (0.024 Hz at
/// 100 Hz) separate the lines of a MEMS record, and 511 segments of 2^20 samples give
/// each bin about 970 degrees of freedom, so a line a fifth above the background is found.
pub const LINE_SCAN_SEGMENT_LEN: usize = 4096;

/// The spectral lines of a record as the noise-model fit sees them
/// ([`crate::model::FitOptions::spectral_lines`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RecordLines {
    /// The lines found.
    pub lines: Vec<Line>,
    /// The bin width of the scan, Hz (the lines' frequencies are known to about half of it).
    pub bin_hz: f64,
    /// Degrees of freedom of each bin of the scan ([`Psd::dof`]): with a line's
    /// [`Line::ratio`] it sets how well the line's power is known.
    #[serde(default)]
    pub dof: f64,
}

impl RecordLines {
    /// The relative standard error of `line`'s power: the periodogram of a sinusoid of
    /// power `S` in noise of density `B` per bin varies by `2 S B` per segment (the cross
    /// term; the line itself is deterministic), so over the scan's `dof` degrees of
    /// freedom the power's relative error is about `2 / sqrt(ratio dof)`, with `ratio =
    /// S / B` the line's peak over its background. 1 without a usable ratio or dof.
    pub fn power_rel_error(&self, line: &Line) -> f64 {
        let x = line.ratio * self.dof;
        if x.is_finite() && x > 4.0 {
            2.0 / x.sqrt()
        } else {
            1.0
        }
    }
}

/// The lines of `series` for the fit: a Welch spectrum of its first
/// [`LINE_SCAN_MAX_SAMPLES`] samples in segments of at most [`LINE_SCAN_SEGMENT_LEN`]
/// (a periodic disturbance is in every stretch of a record). `None` for a record with
/// gaps or too short for a spectrum (the fit then knows of no lines).
pub fn record_lines(series: &Series) -> Option<RecordLines> {
    if series.n_missing() > 0 {
        return None;
    }
    let n = series.n_samples().min(LINE_SCAN_MAX_SAMPLES);
    let rate: Vec<f64> = series.rates().take(n).collect();
    let l = default_segment_len(n).min(LINE_SCAN_SEGMENT_LEN);
    let opts = PsdOptions {
        segment_len: Some(l),
        ..PsdOptions::default()
    };
    let p = welch_of_rates(&rate, series.tau0_s(), series.unit(), &opts).ok()?;
    Some(RecordLines {
        lines: p.lines,
        bin_hz: 1.0 / (l as f64 * series.tau0_s()),
        dof: p.dof,
    })
}

/// The degrees of freedom of the mean of `m` adjacent bins each with `nu`, whose squared
/// correlations `j` bins apart are `corr[j - 1]`.
fn mean_dof(nu: f64, m: usize, corr: &[f64]) -> f64 {
    let mf = m as f64;
    let mut f = 1.0;
    for (j, r) in corr.iter().enumerate() {
        let j = j + 1;
        if j >= m {
            break;
        }
        f += 2.0 * (1.0 - j as f64 / mf) * r;
    }
    nu * mf / f
}

/// Candidate lines: bins that are local maxima over +-[`LINE_HALF_WIDTH`] and exceed the
/// local background (the median of the bins around them, the guard left out, corrected
/// for the median of `chi^2_nu / nu`) by the chi-squared quantile at
/// [`LINE_FALSE_ALARM`] over the number of bins. Returns the peak bins and their
/// backgrounds.
fn find_lines(psd: &[f64], nu: f64) -> Result<Vec<(usize, f64)>> {
    let n = psd.len();
    if n < 4 * (LINE_GUARD + 1) {
        return Ok(Vec::new());
    }
    let d = ChiSquared::new(nu).map_err(|e| Error::Numerical(format!("chi-squared({nu}): {e}")))?;
    let median_factor = d.inverse_cdf(0.5) / nu;
    let threshold = d.inverse_cdf(1.0 - LINE_FALSE_ALARM / n as f64) / nu;
    let mut out = Vec::new();
    let mut buf = Vec::new();
    for i in 0..n {
        let lo = i.saturating_sub(LINE_HALF_WIDTH);
        let hi = (i + LINE_HALF_WIDTH).min(n - 1);
        if psd[lo..=hi].iter().any(|&p| p > psd[i]) {
            continue;
        }
        // The background window: 8 bins or an eighth of the frequency each side, so that
        // a sloping background (flicker, a filter) is followed within it.
        let half = (i / 8).max(8) + LINE_GUARD;
        buf.clear();
        let a = i.saturating_sub(half);
        let b = (i + half).min(n - 1);
        for j in a..=b {
            if j + LINE_GUARD < i || j > i + LINE_GUARD {
                buf.push(psd[j]);
            }
        }
        if buf.len() < 8 {
            continue;
        }
        buf.sort_by(f64::total_cmp);
        let bg = buf[buf.len() / 2] / median_factor;
        if bg > 0.0 && psd[i] > threshold * bg {
            out.push((i, bg));
        }
    }
    Ok(out)
}

/// A line's frequency, amplitude and ratio from its peak bin and background.
fn line_at(psd: &[f64], f: &[f64], i: usize, bg: f64, df: f64) -> Line {
    let lo = i.saturating_sub(LINE_HALF_WIDTH);
    let hi = (i + LINE_HALF_WIDTH).min(psd.len() - 1);
    let (mut power, mut moment) = (0.0, 0.0);
    for j in lo..=hi {
        let excess = (psd[j] - bg).max(0.0);
        power += excess * df;
        moment += excess * f[j];
    }
    let centre = if power > 0.0 {
        moment * df / power
    } else {
        f[i]
    };
    Line {
        frequency_hz: centre,
        amplitude: (2.0 * power).sqrt(),
        ratio: psd[i] / bg,
    }
}

/// One octave band of the spectrum: its mean level and degrees of freedom.
struct Band {
    lo: usize,
    hi: usize,
    sum: f64,
    m: usize,
    dof: f64,
}

/// The white level: the octave bands (counted down from the Nyquist frequency) are
/// averaged, lines left out; the widest run of adjacent bands each of which agrees with
/// the run's pooled level at [`PLATEAU_AGREEMENT`] (its chi-squared interval holds the
/// pooled level) is the white plateau, at least two octaves wide. `None` when no two
/// adjacent octaves agree (a spectrum that slopes everywhere has no white level).
#[allow(clippy::too_many_arguments)]
fn white_level(
    psd: &[f64],
    f: &[f64],
    excluded: &[bool],
    nu: f64,
    corr: &[f64],
    confidence: f64,
    unit: SeriesUnit,
) -> Result<Option<WhiteLevel>> {
    let n = psd.len();
    let mut bands = Vec::new();
    let mut hi = n;
    while hi > 0 {
        let lo = hi / 2;
        let idx: Vec<usize> = (lo..hi).filter(|&i| !excluded[i]).collect();
        if idx.len() >= 2 {
            let sum: f64 = idx.iter().map(|&i| psd[i]).sum();
            bands.push(Band {
                lo,
                hi,
                sum,
                m: idx.len(),
                dof: mean_dof(nu, idx.len(), corr),
            });
        }
        hi = lo;
    }
    // Each band is held to the pooled level at PLATEAU_AGREEMENT over all the bands
    // together (Bonferroni): at 99 % per band, one white spectrum in about thirteen lost
    // a top octave to chance.
    let per_band = 1.0 - (1.0 - PLATEAU_AGREEMENT) / bands.len().max(1) as f64;
    let factors: Vec<(f64, f64)> = bands
        .iter()
        .map(|b| chi2_factors(b.dof, per_band))
        .collect::<Result<_>>()?;
    let mut best: Option<(usize, usize, usize)> = None;
    for a in 0..bands.len() {
        for b in a + 1..bands.len() {
            let run = &bands[a..=b];
            let sum: f64 = run.iter().map(|x| x.sum).sum();
            let m: usize = run.iter().map(|x| x.m).sum();
            let pooled = sum / m as f64;
            let ok = run
                .iter()
                .zip(&factors[a..=b])
                .all(|(band, &(lo_f, hi_f))| {
                    let level = band.sum / band.m as f64;
                    pooled >= level * lo_f && pooled <= level * hi_f
                });
            if !ok {
                continue;
            }
            let width = b - a + 1;
            let better = match best {
                None => true,
                Some((ba, bb, bm)) => width > bb - ba + 1 || (width == bb - ba + 1 && m > bm),
            };
            if better {
                best = Some((a, b, m));
            }
        }
    }
    let Some((a, b, m)) = best else {
        return Ok(None);
    };
    let run = &bands[a..=b];
    let sum: f64 = run.iter().map(|x| x.sum).sum();
    let level = sum / m as f64;
    let dof: f64 = run.iter().map(|x| x.dof).sum();
    let (lo_f, hi_f) = chi2_factors(dof, confidence)?;
    let p = Interval {
        value: level,
        low: level * lo_f,
        high: level * hi_f,
    };
    let density = p.map(|x| (x / 2.0).sqrt());
    let arw = (unit == SeriesUnit::DegPerHour).then(|| density.map(|x| x / 60.0));
    Ok(Some(WhiteLevel {
        psd: p,
        density,
        arw_deg_per_sqrt_h: arw,
        f_low_hz: f[run[b - a].lo],
        f_high_hz: f[run[0].hi - 1],
        n_bins: m,
        dof,
    }))
}

#[cfg(test)]
mod tests;
