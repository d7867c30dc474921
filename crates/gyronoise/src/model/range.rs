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
//! the adequacy test accepts the model, plus [`MARGIN_POINTS`] more, is kept; when none does, the whole range is kept
//! and the fit is reported rejected. The start moves at most to [`MAX_START_TAU0`] and
//! keeps [`MIN_POINTS_PER_TERM`] points per term. `--tau-min` (or `--range full`) turns
//! the choice off. Each candidate is tested with the chi-squared reference
//! ([`super::adequacy`]); the bootstrap's replicates are refitted on the chosen range.

use super::warnings::FitWarning;
use super::{fit_points, FitOptions, ModelFit, Verdict};
use crate::error::Result;
use crate::variance::Curve;
use serde::{Deserialize, Serialize};
use std::str::FromStr;

/// The automatic start is at most this many tau0: a sensor's filter or readout shapes
/// the first octaves (a first-order low-pass of time constant `T_c` lowers white-noise
/// Allan variance by about `3 T_c / (2 tau)`, IEEE Std 952-1997 Annex C.6, so a few
/// percent at `tau = 100 T_c`), while a misfit at longer tau is a missing term (a bump,
/// a sinusoid) that dropping points would only hide.
pub const MAX_START_TAU0: f64 = 1024.0;

/// The automatic choice keeps at least this many points per fitted term, so the test
/// on the range kept still has the power to reject.
pub const MIN_POINTS_PER_TERM: usize = 2;

/// Points left out beyond the first adequate start (see `choose`).
pub const MARGIN_POINTS: usize = 1;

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

impl RangeChoice {
    /// The name as a manifest and the command line write it.
    pub fn name(self) -> &'static str {
        match self {
            RangeChoice::Auto => "auto",
            RangeChoice::Full => "full",
        }
    }
}

impl FromStr for RangeChoice {
    type Err = crate::error::Error;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "auto" => Ok(RangeChoice::Auto),
            "full" => Ok(RangeChoice::Full),
            _ => Err(crate::error::Error::invalid(
                crate::error::Param::Range,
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
    let n_terms = opts.terms.n_parameters();
    let allowed = |dropped: usize| {
        dropped < taus.len()
            && taus.len() - dropped >= MIN_POINTS_PER_TERM * n_terms
            && taus[dropped] <= MAX_START_TAU0 * curve.tau0_s * (1.0 + crate::prec::TAU_MATCH_REL)
    };
    let fit_from = |dropped: usize| -> Option<ModelFit> {
        let o = FitOptions {
            tau_min_s: Some(taus[dropped]),
            ..opts.clone()
        };
        fit_range(curve, &o).ok()
    };
    let adequate = |f: &ModelFit| f.adequacy.is_some_and(|a| a.verdict == Verdict::Adequate);
    for dropped in 1..taus.len() {
        if !allowed(dropped) {
            break;
        }
        let Some(first) = fit_from(dropped) else {
            break;
        };
        if !adequate(&first) {
            continue;
        }
        // The first start the test accepts is where the filter's deficit has just
        // become too small to reject at 1 %, so it still biases a1 by about two of its
        // standard errors; one point (an octave) more halves that deficit (it falls
        // as 1 / tau) for a modest loss of precision, as one reads the start of the
        // -1/2 slope by eye.
        let margin = (MARGIN_POINTS > 0 && allowed(dropped + MARGIN_POINTS))
            .then(|| fit_from(dropped + MARGIN_POINTS))
            .flatten()
            .filter(adequate);
        let first_adequate_tau_s = first.tau_range_s.0;
        let (mut f, dropped) = match margin {
            Some(f) => (f, dropped + MARGIN_POINTS),
            None => (first, dropped),
        };
        f.warnings.insert(
            0,
            FitWarning::RangeChosen {
                tau_min_s: f.tau_range_s.0,
                first_adequate_tau_s,
                dropped,
                p_value_full: p_full,
            },
        );
        return Ok(f);
    }
    Ok(full)
}
