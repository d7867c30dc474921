//! Averaging-time grids (docs/conventions.md §3): tau = m * tau0 with integer averaging factor m.

use crate::error::{Error, Param, Result};
use crate::prec::TAU_MULTIPLE_REL;
use std::str::FromStr;

/// Which averaging factors to evaluate.
#[derive(Debug, Clone, PartialEq)]
pub enum TauGrid {
    /// m = 1, 2, 4, 8, … (the default).
    Octave,
    /// m = 1, 2, 4, 10, 20, 40, 100, … (three points per decade).
    Decade,
    /// Log-spaced, `n` points per decade, rounded to integers and deduplicated.
    PerDecade(u32),
    /// Every m from 1 to the largest the data allow.
    All,
    /// Explicit averaging times in seconds; each must be a whole multiple of tau0.
    List(Vec<f64>),
}

impl FromStr for TauGrid {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        let bad = |why: &str| Error::invalid(Param::Taus, s, why);
        Ok(match s {
            "octave" => TauGrid::Octave,
            "decade" => TauGrid::Decade,
            "all" => TauGrid::All,
            _ if s.starts_with("per-decade:") => {
                let n: u32 = s["per-decade:".len()..]
                    .parse()
                    .map_err(|_| bad("per-decade:N needs a whole number N >= 1"))?;
                if n == 0 || n > 1000 {
                    return Err(bad("per-decade:N needs 1 <= N <= 1000"));
                }
                TauGrid::PerDecade(n)
            }
            _ => {
                let mut v = Vec::new();
                for part in s.split(',') {
                    let t: f64 = part.trim().parse().map_err(|_| {
                        bad("use octave, decade, per-decade:N, all, or a comma list of tau in seconds")
                    })?;
                    if !(t.is_finite() && t > 0.0) {
                        return Err(bad("every tau must be a positive number of seconds"));
                    }
                    v.push(t);
                }
                TauGrid::List(v)
            }
        })
    }
}

impl TauGrid {
    /// The averaging factors for a series of `n_samples` at `tau0_s`, limited to
    /// `max_m` (the largest m the estimator can evaluate on these data). Grids stop at
    /// `max_m`; an explicit list naming a tau beyond it is an error.
    ///
    /// # Errors
    /// [`Error::TooFewSamples`] when `max_m` is 0 or an explicit tau needs more data;
    /// [`Error::InvalidParameter`] for a tau that is not a multiple of tau0.
    pub fn resolve(&self, n_samples: usize, tau0_s: f64, max_m: usize) -> Result<Vec<usize>> {
        let _ = n_samples;
        let mut ms: Vec<usize> = match self {
            TauGrid::Octave => std::iter::successors(Some(1usize), |m| m.checked_mul(2))
                .take_while(|&m| m <= max_m)
                .collect(),
            TauGrid::Decade => {
                let mut v = Vec::new();
                let mut dec = 1usize;
                'outer: loop {
                    for k in [1usize, 2, 4] {
                        let m = dec.saturating_mul(k);
                        if m > max_m {
                            break 'outer;
                        }
                        v.push(m);
                    }
                    dec = match dec.checked_mul(10) {
                        Some(d) => d,
                        None => break,
                    };
                }
                v
            }
            TauGrid::PerDecade(n) => {
                let mut v = Vec::new();
                let mut k = 0u32;
                loop {
                    let m = 10f64.powf(k as f64 / *n as f64).round();
                    if m > max_m as f64 {
                        break;
                    }
                    v.push(m as usize);
                    k += 1;
                }
                v
            }
            TauGrid::All => (1..=max_m).collect(),
            TauGrid::List(taus) => {
                let mut v = Vec::with_capacity(taus.len());
                for &t in taus {
                    let mf = t / tau0_s;
                    let m = mf.round();
                    if m < 1.0 || ((mf - m) / m).abs() > TAU_MULTIPLE_REL {
                        return Err(Error::invalid(
                            Param::Taus,
                            t,
                            &format!("tau must be a whole multiple of tau0 = {tau0_s} s"),
                        ));
                    }
                    let m = m as usize;
                    if m > max_m {
                        return Err(Error::TooFewSamples {
                            what: format!("tau = {t} s (m = {m})"),
                            needed: min_samples_for(m, max_m, n_samples),
                            have: n_samples as u64,
                        });
                    }
                    v.push(m);
                }
                v
            }
        };
        ms.sort_unstable();
        ms.dedup();
        if ms.is_empty() {
            return Err(Error::TooFewSamples {
                what: "the smallest tau (m = 1)".into(),
                needed: min_samples_for(1, max_m, n_samples),
                have: n_samples as u64,
            });
        }
        Ok(ms)
    }
}

/// Rough number of samples needed for factor `m`, scaling the estimator's own limit.
fn min_samples_for(m: usize, max_m: usize, n: usize) -> u64 {
    if max_m == 0 {
        // The estimator cannot run at all; assume it needs about 2m + 1 samples.
        return (2 * m + 1) as u64;
    }
    // max_m ~ n / k for an estimator needing k*m samples.
    let k = (n as f64 / max_m as f64).ceil().max(1.0);
    (k * m as f64).ceil() as u64
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grids() {
        assert_eq!(
            TauGrid::Octave.resolve(100, 1.0, 50).unwrap(),
            vec![1, 2, 4, 8, 16, 32]
        );
        assert_eq!(
            TauGrid::Decade.resolve(1000, 1.0, 500).unwrap(),
            vec![1, 2, 4, 10, 20, 40, 100, 200, 400]
        );
        assert_eq!(
            TauGrid::PerDecade(5).resolve(1000, 1.0, 100).unwrap(),
            vec![1, 2, 3, 4, 6, 10, 16, 25, 40, 63, 100]
        );
        assert_eq!(
            TauGrid::All.resolve(10, 1.0, 5).unwrap(),
            vec![1, 2, 3, 4, 5]
        );
        let l: TauGrid = "2, 0.5".parse().unwrap();
        assert_eq!(l.resolve(100, 0.5, 50).unwrap(), vec![1, 4]);
    }

    #[test]
    fn bad_lists() {
        let l: TauGrid = "0.7".parse().unwrap();
        assert!(matches!(
            l.resolve(100, 0.5, 50),
            Err(Error::InvalidParameter { .. })
        ));
        let l: TauGrid = "100".parse().unwrap();
        assert!(matches!(
            l.resolve(100, 1.0, 50),
            Err(Error::TooFewSamples { .. })
        ));
        assert!("abc".parse::<TauGrid>().is_err());
        assert!("-1".parse::<TauGrid>().is_err());
        assert!("per-decade:0".parse::<TauGrid>().is_err());
    }
}
