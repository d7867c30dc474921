//! The automatic choice of the fit range (default, [`RangeChoice::Auto`]): the widest
//! range, from the long-tau end of the default range down, on which the model is
//! adequate.
//!
//! The long end is the default one (`m <= N/8`: at least eight averaging windows, an
//! edf of about ten or more), where Allan estimates are still usable. At the short end a
//! sensor's filter, an output moving average or a readout step shapes the first octaves
//! (local ADEV slopes of -0.3 to -0.45 where white rate noise gives -0.5), and no term of
//! eq. 1 describes that. So when the model is rejected over the whole range, the
//! shortest-tau points are left out one by one and the first (widest) range on which
//! the adequacy test accepts the model is kept; when none does, the whole range is kept
//! and the fit is reported rejected. `--tau-min` (or an explicit range) turns the choice
//! off. Each candidate is tested with the chi-squared reference
//! ([`super::adequacy`]); the bootstrap's replicates are refitted on the chosen range.

use super::warnings::FitWarning;
use super::{fit_points, FitOptions, ModelFit, Verdict};
use crate::error::Result;
use crate::variance::Curve;
use serde::{Deserialize, Serialize};
use std::str::FromStr;

/// How the fit range is chosen.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum RangeChoice {
    /// The widest range from the long end on which the model is adequate (default).
    #[default]
    Auto,
    /// The whole default range (`m <= N/8`, narrowed by `--tau-min`/`--tau-max`).
    Full,
}

impl FromStr for RangeChoice {
    type Err = crate::error::Error;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "auto" => Ok(RangeChoice::Auto),
            "full" => Ok(RangeChoice::Full),
            _ => Err(crate::error::Error::invalid(
                "--range",
                s,
                "use auto (the widest adequate range) or full",
            )),
        }
    }
}

/// The fit with the range chosen as `opts.range` says; `fit_range` fits one range.
pub(crate) fn choose(
    curve: &Curve,
    opts: &FitOptions,
    fit_range: &dyn Fn(&Curve, &FitOptions) -> Result<ModelFit>,
) -> Result<ModelFit> {
    let full = fit_range(curve, opts)?;
    let rejected = full
        .adequacy
        .is_some_and(|a| a.verdict == Verdict::Rejected);
    if opts.range != RangeChoice::Auto || opts.tau_min_s.is_some() || !rejected {
        return Ok(full);
    }
    let p_full = full.adequacy.map_or(f64::NAN, |a| a.p_value);
    let taus: Vec<f64> = fit_points(curve, opts, None)
        .iter()
        .map(|p| p.tau_s)
        .collect();
    for (dropped, &t) in taus.iter().enumerate().skip(1) {
        let o = FitOptions {
            tau_min_s: Some(t),
            ..opts.clone()
        };
        let Ok(mut f) = fit_range(curve, &o) else {
            break;
        };
        if f.adequacy.is_some_and(|a| a.verdict == Verdict::Adequate) {
            f.warnings.insert(
                0,
                FitWarning::RangeChosen {
                    tau_min_s: f.tau_range_s.0,
                    dropped,
                    p_value_full: p_full,
                },
            );
            return Ok(f);
        }
    }
    Ok(full)
}
