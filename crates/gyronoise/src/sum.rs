//! Compensated summation: the one implementation of Neumaier's algorithm (A. Neumaier,
//! "Rundungsfehleranalyse einiger Verfahren zur Summation endlicher Summen", ZAMM 54
//! (1974) 39-51; Kahan's compensation that stays exact when an addend is larger than the
//! running sum). The error of `n` additions is about `2 eps sum |x_i|` plus one rounding
//! of the result, independent of `n`, which is what records of 1e9 samples need.

/// A running compensated sum: `sum` (the naive sum) and `comp` (the rounding errors
/// lost from it, summed); the total is `sum + comp`. The state is two floats so that
/// callers can checkpoint it and resume from it bit for bit.
#[derive(Debug, Default, Clone, Copy, PartialEq)]
pub(crate) struct Neumaier {
    /// The naive running sum.
    pub(crate) sum: f64,
    /// The compensation: the sum of the rounding errors of `sum`.
    pub(crate) comp: f64,
}

impl Neumaier {
    /// Adds `v`.
    #[inline(always)]
    pub(crate) fn add(&mut self, v: f64) {
        let t = self.sum + v;
        self.comp += if self.sum.abs() >= v.abs() {
            (self.sum - t) + v
        } else {
            (v - t) + self.sum
        };
        self.sum = t;
    }

    /// The compensated total.
    #[inline(always)]
    pub(crate) fn value(&self) -> f64 {
        self.sum + self.comp
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recovers_what_naive_summation_loses() {
        // 1 + 1e100 + 1 - 1e100 = 2: the naive sum gives 0, Kahan's 0 as well (the big
        // addend comes second), Neumaier's 2.
        let mut n = Neumaier::default();
        for v in [1.0, 1e100, 1.0, -1e100] {
            n.add(v);
        }
        assert_eq!(n.value(), 2.0);
        // 0.1 ten million times: the naive sum is off by about 1e-9 relative.
        let mut n = Neumaier::default();
        let mut naive = 0.0;
        for _ in 0..10_000_000 {
            n.add(0.1);
            naive += 0.1;
        }
        assert_eq!(n.value(), 1_000_000.0);
        assert!((naive - 1_000_000.0f64).abs() > 1e-6);
    }
}
