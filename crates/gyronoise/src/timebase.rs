//! Sampling clocks from timestamps: the sample interval from the median step, the rate
//! and jitter, gaps, and refusal of repeated or backwards times.
//!
//! Logs from IMUs (CSV with a time column, ROS bag header stamps) carry a time for every
//! sample instead of a nominal interval. The Allan estimators need one interval tau0 and
//! a regular grid, so this module turns the times into that grid:
//!
//! - the median step classifies every step: a step over [`GAP_FACTOR`] times it is a gap
//!   of `round(step / median) - 1` missing samples, the rest are regular;
//! - tau0 is the mean of the regular steps (the median for a clean clock; the mean keeps
//!   a clock that runs at 399.97 Hz at 399.97 Hz when its stamps are quantised);
//! - the jitter is the standard deviation of the regular steps;
//! - a step that is zero or negative is refused, naming both samples, since no
//!   estimator can place such a sample on the grid.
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
        let (mut sum, mut sum2, mut n_reg) = (0.0, 0.0, 0usize);
        let mut gaps = Vec::new();
        let max_missing = MAX_MISSING_PER_SAMPLE.saturating_mul(t_s.len() as u64);
        let mut missing_total = 0u64;
        for (k, w) in t_s.windows(2).enumerate() {
            let step = w[1] - w[0];
            if step > GAP_FACTOR * median {
                // `as` saturates: an infinite step (times of opposite signs near f64::MAX)
                // is u64::MAX samples, refused below like any too-long gap.
                let missing = ((step / median).round() as u64).saturating_sub(1).max(1);
                missing_total = missing_total.saturating_add(missing);
                if missing_total > max_missing {
                    return Err(bad(
                        k + 1,
                        format!(
                            "a gap of {step:e} s after time {} s is {missing} missing samples \
                             of the median step {median:e} s; the gaps would leave more than \
                             {MAX_MISSING_PER_SAMPLE} missing samples per timestamp (check \
                             the time column and its unit)",
                            w[0] - t_s[0]
                        ),
                    ));
                }
                gaps.push(Gap {
                    index: k + 1,
                    t_before_s: w[0] - t_s[0],
                    step_s: step,
                    missing,
                });
            } else {
                let d = step - median;
                sum += d;
                sum2 += d * d;
                n_reg += 1;
            }
        }
        let mean_d = sum / n_reg as f64;
        let var = (sum2 / n_reg as f64 - mean_d * mean_d).max(0.0);
        Ok(TimeBase {
            tau0_s: median + mean_d,
            median_step_s: median,
            jitter_s: (var * n_reg as f64 / (n_reg.max(2) - 1) as f64).sqrt(),
            n_samples: t_s.len(),
            gaps,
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
