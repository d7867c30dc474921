//! A run: rate samples at a fixed sampling interval, held as the integrated angle.
//!
//! Convention (docs/conventions.md §3): with rate samples `y_k`, `k = 0..N-1`, the series stores the
//! angle (phase) `x_0 = 0`, `x_{k+1} = x_k + y_k * tau0`, i.e. `N + 1` points. Every
//! estimator works on `x`: it is the one array of `N + 1` values a run costs in memory.
//! Units: rate in [`SeriesUnit`] (deg/h for gyros), angle in that unit times seconds.

use crate::error::{Error, Param, Result};
use crate::sum::Neumaier;
use crate::units::SeriesUnit;

/// One run of one gyro axis, ready for the estimators.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    phase: Vec<f64>,
    tau0_s: f64,
    unit: SeriesUnit,
    /// Gaps: `missing[k]` = number of missing rate samples among `y_0 .. y_{k-1}`
    /// (`N + 1` entries), present only when the series has gaps.
    missing: Option<Vec<u32>>,
    /// The constant rate removed before integrating (see [`Series::rate_offset`]).
    rate_offset: f64,
}

/// Checks a sampling interval.
///
/// # Errors
/// [`Error::InvalidParameter`] naming [`Param::Tau0`] when `tau0_s` is not finite and positive.
pub fn check_tau0(tau0_s: f64) -> Result<()> {
    if tau0_s.is_finite() && tau0_s > 0.0 {
        Ok(())
    } else {
        Err(Error::invalid(
            Param::Tau0,
            tau0_s,
            "the sample interval must be a positive number of seconds",
        ))
    }
}

/// Builds the angle array from rate samples one at a time, with compensated
/// (Neumaier) summation so that records of 1e9 samples keep full precision.
#[derive(Debug, Clone)]
pub struct PhaseBuilder {
    phase: Vec<f64>,
    acc: Neumaier,
    tau0_s: f64,
    missing: Option<Vec<u32>>,
    n_missing: u32,
    /// The raw value (before scaling) subtracted from every bulk sample, once chosen.
    reference: Option<f64>,
    /// The rate that reference stands for, in the series' unit.
    rate_offset: f64,
}

/// Asks the kernel to back a large, not yet touched array with transparent huge pages
/// (Linux `madvise(MADV_HUGEPAGE)`): filling an 80 MB angle array then takes 40 page
/// faults instead of 20 000, which is a third of the time of reading a 1e7-sample file.
/// Only whole 2 MiB pages inside the allocation are advised; elsewhere this does nothing.
fn advise_huge_pages(v: &Vec<f64>) {
    #[cfg(target_os = "linux")]
    {
        const HUGE: usize = 2 << 20;
        let bytes = v.capacity() * std::mem::size_of::<f64>();
        if bytes < 4 * HUGE {
            return;
        }
        let start = v.as_ptr() as usize;
        let lo = start.div_ceil(HUGE) * HUGE;
        let hi = (start + bytes) / HUGE * HUGE;
        if hi > lo {
            // SAFETY: [lo, hi) lies inside the vector's own allocation; MADV_HUGEPAGE only
            // changes how the kernel backs the pages, never their contents.
            unsafe {
                libc::madvise(lo as *mut libc::c_void, hi - lo, libc::MADV_HUGEPAGE);
            }
        }
    }
    #[cfg(not(target_os = "linux"))]
    let _ = v;
}

impl PhaseBuilder {
    /// A builder for samples at `tau0_s`, with room for `capacity` samples.
    pub fn new(tau0_s: f64, capacity: usize) -> Self {
        let mut phase = Vec::with_capacity(capacity + 1);
        advise_huge_pages(&phase);
        phase.push(0.0);
        PhaseBuilder {
            phase,
            acc: Neumaier::default(),
            tau0_s,
            missing: None,
            n_missing: 0,
            reference: None,
            rate_offset: 0.0,
        }
    }

    /// Subtracts `raw` (a raw sample, before `scale`) from every sample of the bulk paths
    /// ([`push_scaled_increments`](Self::push_scaled_increments) and the binary reads)
    /// and records `raw * scale / tau0` as the series' rate offset. Set once, from the
    /// first sample: a large constant rate then never enters the angle array, whose
    /// rounding would otherwise swamp the noise (1e12 deg/h plus 1e-3 of noise loses all
    /// of it). Later calls are ignored.
    pub fn set_reference(&mut self, raw: f64, scale: f64) {
        if self.reference.is_none() && raw.is_finite() {
            self.reference = Some(raw);
            self.rate_offset = raw * scale / self.tau0_s;
        }
    }

    /// Records the rate offset a caller removed itself (the readers' exact integer
    /// and angle paths), in the series' unit.
    pub(crate) fn set_rate_offset(&mut self, rate: f64) {
        self.rate_offset = rate;
    }

    /// Appends an angle point computed exactly elsewhere (an integer running sum):
    /// no summation, so no rounding but the final conversion.
    #[inline]
    pub(crate) fn push_point(&mut self, x: f64) {
        self.acc = Neumaier { sum: x, comp: 0.0 };
        self.phase.push(x);
        if let Some(m) = self.missing.as_mut() {
            m.push(self.n_missing);
        }
    }

    /// Reserves room for `additional` more samples.
    pub fn reserve(&mut self, additional: usize) {
        self.phase.reserve_exact(additional);
        advise_huge_pages(&self.phase);
    }

    /// Appends a missing rate sample (a gap). Its angle increment is taken as zero and
    /// the sample is marked, so gap-tolerant estimators skip every term whose window
    /// contains it; estimators that do not tolerate gaps refuse the series.
    pub fn push_missing(&mut self) {
        let n = self.len();
        let missing = self.missing.get_or_insert_with(|| {
            let mut v = Vec::with_capacity(self.phase.capacity());
            v.resize(n + 1, 0);
            v
        });
        self.n_missing += 1;
        missing.push(self.n_missing);
        let last = *self.phase.last().expect("phase starts with x_0");
        self.phase.push(last);
    }

    /// Appends one rate sample.
    #[inline]
    pub fn push_rate(&mut self, rate: f64) {
        self.push_increment(rate * self.tau0_s);
    }

    /// Appends one angle increment (`y_k * tau0`).
    #[inline]
    pub fn push_increment(&mut self, dx: f64) {
        self.acc.add(dx);
        let x = self.acc.value();
        self.phase.push(x);
        if let Some(m) = self.missing.as_mut() {
            m.push(self.n_missing);
        }
    }

    /// Appends the angle increments `scale * v` for every `v` in `values`, which must all
    /// be finite: [`push_increment`](Self::push_increment) in a loop the compiler can
    /// keep in registers (the bulk path of binary reads).
    /// The reference ([`set_reference`](Self::set_reference)) is subtracted first.
    pub fn push_scaled_increments(&mut self, values: &[f64], scale: f64) {
        // A local copy the compiler can keep in registers.
        let mut acc = self.acc;
        let r = self.reference.unwrap_or(0.0);
        self.phase.extend(values.iter().map(|&v| {
            acc.add((v - r) * scale);
            acc.value()
        }));
        self.acc = acc;
        if let Some(m) = self.missing.as_mut() {
            m.resize(m.len() + values.len(), self.n_missing);
        }
    }

    /// Number of rate samples pushed so far.
    pub fn len(&self) -> usize {
        self.phase.len() - 1
    }

    /// True when no sample has been pushed.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The finished series.
    ///
    /// # Errors
    /// As [`Series::from_phase`].
    pub fn finish(self, unit: SeriesUnit) -> Result<Series> {
        // A NaN angle can only come from a NaN running sum (an increment of inf - inf),
        // which then stays NaN: when the last point is a number, no point is NaN and the
        // scan of `from_phase` is not needed.
        if self.phase.len() >= 2 && !self.phase[self.phase.len() - 1].is_nan() {
            check_tau0(self.tau0_s)?;
            return Ok(Series {
                phase: self.phase,
                tau0_s: self.tau0_s,
                unit,
                missing: self.missing,
                rate_offset: self.rate_offset,
            });
        }
        let mut s = Series::from_phase(self.phase, self.tau0_s, unit)?;
        s.missing = self.missing;
        s.rate_offset = self.rate_offset;
        Ok(s)
    }

    /// Reads `n` little-endian f64 samples from `r` straight into the angle array and
    /// turns them into angle increments `scale * v` in place, `chunk` samples at a time
    /// (so each chunk is still in cache when it is summed; `progress` gets the count
    /// done after each). No intermediate buffer and no decode: on a little-endian
    /// machine the file's bytes are the values. Every value must be finite: at the first
    /// one that is not, returns `Some((index in this call, value))` and leaves the
    /// builder unusable (the caller reports the error).
    ///
    /// # Errors
    /// The reader's I/O error.
    #[cfg(target_endian = "little")]
    pub(crate) fn read_f64_increments(
        &mut self,
        r: &mut impl std::io::Read,
        n: usize,
        scale: f64,
        chunk: usize,
        mut progress: impl FnMut(usize),
    ) -> std::io::Result<Option<(usize, f64)>> {
        assert!(
            self.missing.is_none(),
            "bulk reads are for series without gaps"
        );
        let mut acc = self.acc;
        let mut done = 0;
        while done < n {
            let k = chunk.min(n - done);
            let start = self.phase.len();
            self.phase.resize(start + k, 0.0);
            let dst = &mut self.phase[start..];
            // SAFETY: the byte view covers exactly `dst`; u8 has no alignment or
            // validity requirement, and every bit pattern is a valid f64.
            let bytes =
                unsafe { std::slice::from_raw_parts_mut(dst.as_mut_ptr().cast::<u8>(), 8 * k) };
            r.read_exact(bytes)?;
            // Finite and within the reader's sample limit (crate::read::MAX_SAMPLE_MAGNITUDE).
            let ok = |v: &f64| v.abs() <= crate::read::MAX_SAMPLE_MAGNITUDE;
            if !dst.iter().fold(true, |all, v| all & ok(v)) {
                let j = dst.iter().position(|v| !ok(v)).expect("one is not");
                return Ok(Some((done + j, dst[j])));
            }
            if k > 0 {
                let first = self.phase[start];
                self.set_reference(first, scale);
            }
            let r = self.reference.unwrap_or(0.0);
            for v in self.phase[start..].iter_mut() {
                acc.add((*v - r) * scale);
                *v = acc.value();
            }
            done += k;
            progress(done);
        }
        self.acc = acc;
        Ok(None)
    }
}

impl Series {
    /// A series from rate samples `y_k`. A NaN sample is a gap ([`PhaseBuilder::push_missing`]).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a bad `tau0_s`, [`Error::TooFewSamples`] for an
    /// empty input.
    ///
    /// # Examples
    /// ```
    /// use gyronoise::{Series, SeriesUnit};
    /// let s = Series::from_rate(&[1.0, 2.0, 3.0], 0.5, SeriesUnit::DegPerHour).unwrap();
    /// assert_eq!(s.phase(), &[0.0, 0.5, 1.5, 3.0]);
    /// assert_eq!(s.n_samples(), 3);
    /// ```
    pub fn from_rate(rate: &[f64], tau0_s: f64, unit: SeriesUnit) -> Result<Series> {
        check_tau0(tau0_s)?;
        let mut b = PhaseBuilder::new(tau0_s, rate.len());
        for &y in rate {
            if y.is_nan() {
                b.push_missing();
            } else {
                b.push_rate(y);
            }
        }
        b.finish(unit)
    }

    /// A series from angle (phase) samples, `N + 1` points for `N` rate samples. The
    /// angle is in the rate unit times seconds. A NaN angle point is a gap: both rate
    /// samples next to it are marked missing (the stored angle is then rebuilt from the
    /// known increments, starting at 0).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a bad `tau0_s`, [`Error::TooFewSamples`] for fewer
    /// than two angle points.
    pub fn from_phase(phase: Vec<f64>, tau0_s: f64, unit: SeriesUnit) -> Result<Series> {
        check_tau0(tau0_s)?;
        if phase.len() < 2 {
            return Err(Error::TooFewSamples {
                what: "a series".into(),
                needed: 1,
                have: 0,
            });
        }
        // A fold, not `any`: without the early exit the scan vectorises.
        if phase.iter().fold(false, |nan, v| nan | v.is_nan()) {
            // A missing angle point leaves both rate samples next to it unknown.
            let mut b = PhaseBuilder::new(tau0_s, phase.len() - 1);
            for w in phase.windows(2) {
                if w[0].is_nan() || w[1].is_nan() {
                    b.push_missing();
                } else {
                    b.push_increment(w[1] - w[0]);
                }
            }
            return b.finish(unit);
        }
        Ok(Series {
            phase,
            tau0_s,
            unit,
            missing: None,
            rate_offset: 0.0,
        })
    }

    /// The angle points `x_0 … x_N`.
    pub fn phase(&self) -> &[f64] {
        &self.phase
    }

    /// The gap prefix counts (`missing[k]` = number of missing rate samples before
    /// sample k, `N + 1` entries), or `None` for a series without gaps.
    pub fn missing_prefix(&self) -> Option<&[u32]> {
        self.missing.as_deref()
    }

    /// The number of missing rate samples.
    pub fn n_missing(&self) -> usize {
        self.missing.as_ref().map_or(0, |m| m[m.len() - 1] as usize)
    }

    /// The sampling interval in seconds.
    pub fn tau0_s(&self) -> f64 {
        self.tau0_s
    }

    /// The number of rate samples `N`.
    pub fn n_samples(&self) -> usize {
        self.phase.len() - 1
    }

    /// The unit of the rate.
    pub fn unit(&self) -> SeriesUnit {
        self.unit
    }

    /// The rate samples, recomputed from the angle plus the rate offset (a gap reads as
    /// 0).
    pub fn rates(&self) -> impl Iterator<Item = f64> + '_ {
        let (t, c) = (self.tau0_s, self.rate_offset);
        let missing = self.missing.as_deref();
        self.phase.windows(2).enumerate().map(move |(k, w)| {
            let gap = missing.is_some_and(|m| m[k + 1] != m[k]);
            if gap {
                0.0
            } else {
                (w[1] - w[0]) / t + c
            }
        })
    }

    /// The mean rate (offset included).
    pub fn mean_rate(&self) -> f64 {
        (self.phase[self.phase.len() - 1] - self.phase[0]) / (self.n_samples() as f64 * self.tau0_s)
            + self.rate_offset
    }

    /// The constant rate removed before integrating, in the series' unit: the stored
    /// angle is that of `y_k - rate_offset`, so that its rounding is set by the noise,
    /// not by the offset. The readers take the first sample as the offset (exact for
    /// integer inputs). Every estimator built on second or higher differences of the
    /// angle (Allan, modified, Hadamard, total and Theo families) and the classical
    /// variance are exactly invariant to a constant rate; TIE and MTIE are not, and are
    /// computed on the angle as given (the offset restored, [`Series::phase_as_given`]),
    /// as Stable32 and allantools compute them.
    pub fn rate_offset(&self) -> f64 {
        self.rate_offset
    }

    /// The angle with the rate offset restored (`x_k + rate_offset * k * tau0`):
    /// borrowed when the offset is zero.
    pub fn phase_as_given(&self) -> std::borrow::Cow<'_, [f64]> {
        if self.rate_offset == 0.0 {
            return std::borrow::Cow::Borrowed(&self.phase);
        }
        let step = self.rate_offset * self.tau0_s;
        std::borrow::Cow::Owned(
            self.phase
                .iter()
                .enumerate()
                .map(|(k, &x)| x + step * k as f64)
                .collect(),
        )
    }
}
