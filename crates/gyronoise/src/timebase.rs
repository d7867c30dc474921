//! Sampling clocks from timestamps: the sample interval from the median step, the rate
//! and jitter, gaps, and refusal of repeated or backwards times.
//!
//! Logs from IMUs (CSV with a time column, ROS bag header stamps) carry a time for every
//! sample instead of a nominal interval. The Allan estimators need one interval tau0 and
//! a regular grid, so this module turns the times into that grid:
//!
//! - the stamps are placed on a grid of slots: each stamp is compared with a tracked
//!   grid time (a second-order tracking loop started at the mean of the steps within
//!   [`GAP_FACTOR`] of the median), and a stamp two or more slots ahead ends a gap of
//!   the slots skipped. On a clean clock that is the step rule (a step over
//!   `GAP_FACTOR` periods is a gap); under heavy stamp jitter (10 ms +- 4 ms) the grid
//!   averages the jitter out, so jitter is never read as gaps;
//! - tau0 is the least-squares slope of the times on their slots (a clock that runs at
//!   399.97 Hz stays at 399.97 Hz when its stamps are quantised);
//! - the jitter is the standard deviation of the one-slot steps;
//! - a step that is zero or negative is refused, naming both samples, since no
//!   estimator can place such a sample on the grid;
//! - a sampling rate that changes within the record is refused, naming the first
//!   sample at the other rate ([`Error::RateChange`]): a run of [`RATE_RUN`] equal gaps
//!   is a lower rate, and a block of 256 steps whose period differs from the median
//!   block's by more than 2 % (plus six standard errors under the jitter) is another
//!   rate. One record has one tau0; an average of two rates is neither.
//!
//! Gaps become missing samples of the [`Series`] ([`PhaseBuilder::push_missing`]), which
//! the gap-tolerant overlapping Allan variance skips; [`TimeBase::refuse_gaps`] gives the
//! pointed refusal for the estimators that need a gap-free record.

use crate::error::{Error, Result};
use crate::series::{PhaseBuilder, Series};
use crate::units::SeriesUnit;

/// A step longer than this many median steps is a gap.
pub const GAP_FACTOR: f64 = 1.5;

/// At most this many steps enter the median (an even stride over longer records), so a
/// 24 h, 400 Hz log needs no copy of its 3.5e7 steps.
const MEDIAN_SAMPLE: usize = 1 << 20;

/// The grid may hold at most this many missing samples per timestamp. Beyond it the
/// record is over 99 % gap: no estimator resolves anything from it, and a stray stamp
/// (a year instead of 2.5 ms) would otherwise ask for a grid of 1e13 samples.
pub const MAX_MISSING_PER_SAMPLE: u64 = 100;

/// One gap of the sampling clock.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gap {
    /// 0-based index of the first sample after the gap.
    pub index: usize,
    /// Time of the sample before the gap, s from the first sample.
    pub t_before_s: f64,
    /// The step across the gap, s.
    pub step_s: f64,
    /// Samples missing in it.
    pub missing: u64,
}

/// The sampling clock of a record.
#[derive(Debug, Clone, PartialEq)]
pub struct TimeBase {
    /// The sample interval used for the analysis, s: the mean of the regular steps.
    pub tau0_s: f64,
    /// The median step, s.
    pub median_step_s: f64,
    /// Standard deviation of the regular steps, s (the sampling jitter).
    pub jitter_s: f64,
    /// Number of samples (times).
    pub n_samples: usize,
    /// The gaps, in order.
    pub gaps: Vec<Gap>,
}

/// The phase gain of the grid tracking in [`TimeBase::from_times`]: each stamp moves
/// the tracked grid by this fraction of its residual, so one stamp's jitter moves it by
/// a sixteenth; the period gain is `TRACK_GAIN^2 / 4` (a critically damped second-order
/// loop), so a period off its starting estimate is followed within about 50 samples.
const TRACK_GAIN: f64 = 1.0 / 16.0;

/// Steps per block of the rate check: each block's period (time over grid slots) is
/// compared with the median block's.
const RATE_BLOCK: usize = 256;

/// A block period this far (relative) from the median block's, plus six standard errors
/// of a block period under the measured jitter, is another sampling rate. Crystal
/// clocks drift by 1e-4 at most; 2 % is a rate change, never drift.
const RATE_TOLERANCE: f64 = 0.02;

/// This many consecutive gaps of one size are a lower sampling rate (every other
/// sample "missing" for 16 samples in a row is a clock at half the rate), not losses.
pub const RATE_RUN: usize = 16;

/// The grid a record's stamps are placed on: the gaps, the period, the statistics the
/// rate check and the jitter need.
struct Track {
    gaps: Vec<Gap>,
    /// The least-squares slope of the times on their grid slots, s.
    period_s: f64,
    /// Regular steps (one slot): sum and sum of squares of their differences from the
    /// starting period, and their count.
    reg: (f64, f64, usize),
    /// Each block's first sample and period, s.
    blocks: Vec<(usize, f64)>,
    /// The first run of [`RATE_RUN`] equal gaps: its first sample and slots per step.
    run: Option<(usize, u64)>,
}

impl Track {
    /// Places every stamp of `t_s` (checked: finite, increasing) on a grid of slots.
    ///
    /// Each stamp is compared with a tracked grid time, not with the previous stamp:
    /// the slots it advances are `max(1, round((t - grid) / period))`, and a stamp two
    /// or more slots ahead ends a gap. Jitter on the stamps (10 ms +- 4 ms) thus never
    /// reads as gaps, since the grid averages it out, while a clean clock's gaps are
    /// those of the step rule (a step over [`GAP_FACTOR`] periods). The period is
    /// tracked too (a second-order loop) and finally fitted by least squares over all
    /// stamps and their slots.
    fn run(t_s: &[f64], start_period: f64, bad: &dyn Fn(usize, String) -> Error) -> Result<Track> {
        let t0 = t_s[0];
        let (mut grid, mut period) = (0.0f64, start_period);
        let (lo, hi) = (start_period / GAP_FACTOR, start_period * GAP_FACTOR);
        let mut slot: u64 = 0;
        // Welford's running means and co-moments of (slot, time) for the slope.
        let (mut mean_n, mut mean_t, mut c_nt, mut m2_n) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
        let mut count = 1.0f64;
        let mut gaps: Vec<Gap> = Vec::new();
        let max_missing = MAX_MISSING_PER_SAMPLE.saturating_mul(t_s.len() as u64);
        let mut missing_total = 0u64;
        let mut reg = (0.0, 0.0, 0usize);
        let mut blocks = Vec::new();
        let mut block = (0usize, 0u64, 0.0f64);
        let (mut run_len, mut run_slots, mut run) = (0usize, 0u64, None);
        for k in 1..t_s.len() {
            let t = t_s[k] - t0;
            let step = t_s[k] - t_s[k - 1];
            let ahead = ((t - grid) / period).round().max(1.0);
            // `as` saturates: an infinite lead (times near f64::MAX) is u64::MAX slots,
            // refused below like any too-long gap.
            let slots = ahead as u64;
            if slots >= 2 {
                let missing = slots - 1;
                missing_total = missing_total.saturating_add(missing);
                if missing_total > max_missing {
                    return Err(bad(
                        k,
                        format!(
                            "a gap of {step:e} s after time {} s is {missing} missing samples \
                             of the sample interval {start_period:e} s; the gaps would leave \
                             more than {MAX_MISSING_PER_SAMPLE} missing samples per timestamp \
                             (check the time column and its unit)",
                            t_s[k - 1] - t0
                        ),
                    ));
                }
                let follows = gaps.last().is_some_and(|g: &Gap| g.index + 1 == k);
                if follows && slots == run_slots {
                    run_len += 1;
                } else {
                    (run_len, run_slots) = (1, slots);
                }
                if run_len == RATE_RUN && run.is_none() {
                    run = Some((k + 1 - RATE_RUN, slots));
                }
                gaps.push(Gap {
                    index: k,
                    t_before_s: t_s[k - 1] - t0,
                    step_s: step,
                    missing,
                });
            } else {
                let d = step - start_period;
                reg.0 += d;
                reg.1 += d * d;
                reg.2 += 1;
            }
            slot = slot.saturating_add(slots);
            let predicted = grid + ahead * period;
            let r = t - predicted;
            grid = predicted + TRACK_GAIN * r;
            period = (period + TRACK_GAIN * TRACK_GAIN / 4.0 * r / ahead).clamp(lo, hi);
            count += 1.0;
            let n = slot as f64;
            let dn = n - mean_n;
            mean_n += dn / count;
            mean_t += (t - mean_t) / count;
            c_nt += dn * (t - mean_t);
            m2_n += dn * (n - mean_n);
            if k - block.0 == RATE_BLOCK {
                blocks.push((block.0, (t - block.2) / (slot - block.1) as f64));
                block = (k, slot, t);
            }
        }
        Ok(Track {
            gaps,
            period_s: c_nt / m2_n,
            reg,
            blocks,
            run,
        })
    }

    /// Standard deviation of the regular steps, s.
    fn jitter_s(&self) -> f64 {
        let (sum, sum2, n) = self.reg;
        if n < 2 {
            return 0.0;
        }
        let nf = n as f64;
        let mean = sum / nf;
        ((sum2 / nf - mean * mean).max(0.0) * nf / (nf - 1.0)).sqrt()
    }

    /// The first place where the sampling rate differs from the record's: `(sample,
    /// period there, period of most of the record)`, s.
    fn rate_change(&self) -> Option<(usize, f64, f64)> {
        if let Some((k, slots)) = self.run {
            return Some((k, slots as f64 * self.period_s, self.period_s));
        }
        if self.blocks.len() < 2 {
            return None;
        }
        let mut p: Vec<f64> = self.blocks.iter().map(|b| b.1).collect();
        let mid = p.len() / 2;
        let most = *p.select_nth_unstable_by(mid, |a, b| a.total_cmp(b)).1;
        let tol = RATE_TOLERANCE + 6.0 * self.jitter_s() / (most * (RATE_BLOCK as f64).sqrt());
        self.blocks
            .iter()
            .find(|b| !((b.1 / most - 1.0).abs() <= tol))
            .map(|b| (b.0, b.1, most))
    }
}

impl TimeBase {
    /// Sampling rate, Hz.
    pub fn rate_hz(&self) -> f64 {
        1.0 / self.tau0_s
    }

    /// Total missing samples over all gaps.
    pub fn n_missing(&self) -> u64 {
        self.gaps.iter().map(|g| g.missing).sum()
    }

    /// Reads the clock of `t_s` (seconds, any origin). `name(k)` names the 0-based
    /// sample `k` as the source counts it ("line 14", "message 9"); `source_name` is the
    /// file or bag.
    ///
    /// # Errors
    /// [`Error::TooFewSamples`] for fewer than 3 times, [`Error::BadTimestamps`] for a
    /// non-finite time or a step that is zero or negative (naming both samples and
    /// times).
    pub fn from_times(
        t_s: &[f64],
        source_name: &str,
        name: &dyn Fn(usize) -> String,
    ) -> Result<TimeBase> {
        if t_s.len() < 3 {
            return Err(Error::TooFewSamples {
                what: "a sampling clock from timestamps".into(),
                needed: 3,
                have: t_s.len() as u64,
            });
        }
        let bad = |k: usize, reason: String| Error::BadTimestamps {
            source_name: source_name.to_string(),
            at: name(k),
            reason,
        };
        for (k, w) in t_s.windows(2).enumerate() {
            if !w[1].is_finite() || (k == 0 && !w[0].is_finite()) {
                let j = if w[0].is_finite() { k + 1 } else { k };
                return Err(bad(j, format!("time {} is not a number", t_s[j])));
            }
            if w[1] <= w[0] {
                let what = if w[1] == w[0] {
                    "repeats the time of"
                } else {
                    "goes back in time from"
                };
                return Err(bad(
                    k + 1,
                    format!(
                        "time {} s {what} {} (time {} s); timestamps must increase",
                        w[1] - t_s[0],
                        name(k),
                        w[0] - t_s[0]
                    ),
                ));
            }
            if !(w[1] - w[0]).is_finite() {
                return Err(bad(
                    k + 1,
                    format!(
                        "time {:e} s is too far from time {:e} s: the step overflows",
                        w[1], w[0]
                    ),
                ));
            }
        }
        let n_steps = t_s.len() - 1;
        let stride = n_steps.div_ceil(MEDIAN_SAMPLE);
        let mut sample: Vec<f64> = (0..n_steps)
            .step_by(stride)
            .map(|k| t_s[k + 1] - t_s[k])
            .collect();
        let mid = sample.len() / 2;
        let median = *sample.select_nth_unstable_by(mid, |a, b| a.total_cmp(b)).1;
        // The starting period: the mean of the steps within GAP_FACTOR of the median. It
        // is the interval of a clean clock, stays at the nominal step under symmetric
        // stamp jitter (the steps spread evenly around it) and is not the median's
        // quantum for quantised stamps (steps of 2 and 3 ms at 400 Hz).
        let (mut s0, mut n0) = (0.0, 0usize);
        for &s in &sample {
            if s <= GAP_FACTOR * median && s * GAP_FACTOR >= median {
                s0 += s - median;
                n0 += 1;
            }
        }
        drop(sample);
        let start_period = median + s0 / n0.max(1) as f64;
        let track = Track::run(t_s, start_period, &bad)?;
        if let Some((k, here, most)) = track.rate_change() {
            return Err(Error::RateChange {
                source_name: source_name.to_string(),
                at: name(k),
                rate_here_hz: 1.0 / here,
                rate_hz: 1.0 / most,
            });
        }
        Ok(TimeBase {
            tau0_s: track.period_s,
            median_step_s: median,
            jitter_s: track.jitter_s(),
            n_samples: t_s.len(),
            gaps: track.gaps,
        })
    }

    /// Reads the clock of a text table's time column: `times` in units of
    /// `seconds_per_unit`, any origin, row `k` on line `lines[k]`.
    ///
    /// # Errors
    /// As [`TimeBase::from_times`], naming lines.
    pub fn from_time_column(
        mut times: Vec<f64>,
        seconds_per_unit: f64,
        source_name: &str,
        lines: &[u64],
    ) -> Result<TimeBase> {
        // Times from the first sample: a 1.7e9 s epoch would otherwise leave steps of
        // milliseconds only a few digits.
        let t0 = times.first().copied().unwrap_or(0.0);
        for v in times.iter_mut() {
            *v = (*v - t0) * seconds_per_unit;
        }
        TimeBase::from_times(&times, source_name, &|k| format!("line {}", lines[k]))
    }

    /// The pointed refusal for an estimator that needs a gap-free record: names the
    /// first gap's sample and time.
    ///
    /// # Errors
    /// [`Error::BadTimestamps`] when there is a gap.
    pub fn refuse_gaps(
        &self,
        estimator: &str,
        source_name: &str,
        name: &dyn Fn(usize) -> String,
    ) -> Result<()> {
        match self.gaps.first() {
            None => Ok(()),
            Some(g) => Err(Error::BadTimestamps {
                source_name: source_name.to_string(),
                at: name(g.index),
                reason: format!(
                    "a gap of {:.6} s ({} missing sample(s)) after time {:.6} s; {} gap(s) \
                     in all. {estimator} needs a gap-free record: cut the record at the \
                     gap, or use the gap-tolerant overlapping Allan variance (oavar), which \
                     skips every term that touches a gap",
                    g.step_s,
                    g.missing,
                    g.t_before_s,
                    self.gaps.len()
                ),
            }),
        }
    }

    /// The series of `values` (one per time) on this clock, each multiplied by `scale`
    /// (to the series unit), with the gaps as missing samples.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] when `values` does not have one value per time; as
    /// [`PhaseBuilder::finish`].
    pub fn series(&self, values: &[f64], scale: f64, unit: SeriesUnit) -> Result<Series> {
        if values.len() != self.n_samples {
            return Err(Error::invalid(
                crate::error::Param::Data,
                values.len(),
                "need one value per timestamp",
            ));
        }
        // The readers name a bad value by line or message before this; the check here
        // keeps the rule for a caller that built the values itself.
        if let Some(k) = values.iter().position(|&v| !crate::read::sample_allowed(v)) {
            return Err(Error::invalid(
                crate::error::Param::Data,
                format!("[{k}] = {}", values[k]),
                "NaN, infinity and magnitudes above 1e150 are not allowed as samples",
            ));
        }
        let total = self.n_samples + self.n_missing() as usize;
        let mut b = PhaseBuilder::new(self.tau0_s, total);
        let mut start = 0;
        for g in &self.gaps {
            b.push_scaled_increments(&values[start..g.index], scale * self.tau0_s);
            for _ in 0..g.missing {
                b.push_missing();
            }
            start = g.index;
        }
        b.push_scaled_increments(&values[start..], scale * self.tau0_s);
        b.finish(unit)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn line(k: usize) -> String {
        format!("line {}", k + 2)
    }

    #[test]
    fn regular_clock_with_jitter_gives_mean_step_and_jitter() {
        // 400 Hz with a +-1 us alternating jitter: median 2.5 ms, jitter 1 us.
        let t: Vec<f64> = (0..1001)
            .map(|k| k as f64 * 0.0025 + if k % 2 == 0 { 0.0 } else { 1e-6 })
            .collect();
        let tb = TimeBase::from_times(&t, "f.csv", &line).unwrap();
        assert!((tb.tau0_s - 0.0025).abs() < 1e-12, "{}", tb.tau0_s);
        assert!((tb.rate_hz() - 400.0).abs() < 1e-6);
        assert!((tb.jitter_s - 1e-6).abs() < 1e-8, "{}", tb.jitter_s);
        assert!(tb.gaps.is_empty());
    }

    #[test]
    fn gap_becomes_missing_samples_and_a_pointed_refusal() {
        let mut t: Vec<f64> = (0..100).map(|k| k as f64 * 0.01).collect();
        // Drop samples 50..53: a step of 0.04 s = 3 missing samples.
        t.drain(50..53);
        let tb = TimeBase::from_times(&t, "f.csv", &line).unwrap();
        assert_eq!(tb.gaps.len(), 1);
        assert_eq!(tb.gaps[0].index, 50);
        assert_eq!(tb.gaps[0].missing, 3);
        let s = tb
            .series(&vec![1.0; t.len()], 2.0, SeriesUnit::None)
            .unwrap();
        assert_eq!(s.n_samples(), 100);
        assert_eq!(s.n_missing(), 3);
        let e = tb
            .refuse_gaps("mdev", "f.csv", &line)
            .unwrap_err()
            .to_string();
        assert!(e.contains("f.csv: line 52"), "{e}");
        assert!(e.contains("after time 0.490000 s"), "{e}");
    }

    #[test]
    fn backwards_and_repeated_times_are_refused_with_their_lines() {
        let mut t: Vec<f64> = (0..10).map(|k| k as f64).collect();
        t[6] = 4.5;
        let e = TimeBase::from_times(&t, "f.csv", &line)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("f.csv: line 8: time 4.5 s goes back in time from line 7"),
            "{e}"
        );
        t[6] = 5.0;
        let e = TimeBase::from_times(&t, "f.csv", &line)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("line 8: time 5 s repeats the time of line 7"),
            "{e}"
        );
        t[6] = f64::NAN;
        assert!(TimeBase::from_times(&t, "f.csv", &line).is_err());
    }

    /// Found by the `timestamps` fuzz target: a stray stamp asked for a grid of 1e300
    /// samples (the gap counts overflowed their u64 sum) and an infinite step gave an
    /// infinite tau0; both are refused naming the sample.
    #[test]
    fn absurd_gaps_and_overflowing_steps_are_refused() {
        let t = [0.0, 1e-3, 2e-3, 3e-3, 1e300, 2e300];
        let e = TimeBase::from_times(&t, "f.csv", &line)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("line 6") && e.contains("missing samples per"),
            "{e}"
        );
        // Exactly at the bound is accepted: 4 times, 400 missing samples.
        let t = [0.0, 1.0, 2.0, 403.0];
        let tb = TimeBase::from_times(&t, "f.csv", &line).unwrap();
        assert_eq!(tb.n_missing(), 400);
        let t = [0.0, 1.0, 2.0, 404.0];
        assert!(TimeBase::from_times(&t, "f.csv", &line).is_err());
        let t = [-1.5e308, 1.5e308, 1.6e308];
        let e = TimeBase::from_times(&t, "f.csv", &line)
            .unwrap_err()
            .to_string();
        assert!(e.contains("line 3") && e.contains("overflows"), "{e}");
    }
}
