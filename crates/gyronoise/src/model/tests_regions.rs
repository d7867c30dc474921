//! Tests of the judgment of each term on the taus where it lives (`regions`).

use super::regions::TauRegion;
use super::tests_adequacy::{arw, independent, rate_curve};
use super::verdict::TermVerdict;
use super::*;
use crate::fit::fit;
use crate::sim::{SensorStages, SineComponent};

fn sine(amplitude_deg_per_h: f64, frequency_hz: f64) -> SensorStages {
    SensorStages {
        sines: vec![SineComponent {
            amplitude_deg_per_h,
            frequency_hz,
            phase_deg: Some(0.0),
        }],
        ..SensorStages::none()
    }
}

fn left_out(f: &ModelFit) -> Option<&Vec<TauRegion>> {
    f.warnings.iter().find_map(|w| match w {
        FitWarning::RegionsLeftOut { exclusion } => Some(&exclusion.regions),
        _ => None,
    })
}

/// A sinusoid whose Allan bump (near tau = 0.37 / f = 1 100 s) is 100 times the white
/// level there rejects eq. 1 (the five power-law terms, no added term) over the whole
/// range; the fit leaves taus on its side out, and
/// N, which the white region 1 .. 256 s determines, is resolved with a value within its
/// error of the truth, while B and K, which the bump's taus would carry, are not.
#[test]
fn a_bump_withholds_only_the_terms_it_determines() {
    let n_true = 20e-8f64.sqrt();
    for seed in [3, 11, 12] {
        let c = rate_curve(&arw(1 << 16, seed), &sine(0.01, 1.0 / 3000.0));
        let o = FitOptions {
            terms: "a0,a1,a2,a3,a4".parse().unwrap(),
            ..independent()
        };
        let f = fit(&c, &o).unwrap();
        let regions = left_out(&f).unwrap_or_else(|| panic!("seed {seed}: {f:?}"));
        // On the bump's side: its peak or its tail (where the sinusoid's 1 / tau^2
        // fall-off oscillates), never the white region that holds N.
        assert!(
            !regions.is_empty() && regions.iter().all(|r| r.tau_from_s >= 256.0),
            "seed {seed}: {regions:?}"
        );
        assert_eq!(
            f.adequacy.map(|a| a.verdict),
            Some(Verdict::Adequate),
            "seed {seed}"
        );
        assert_eq!(
            f.verdict(Term::AngleRandomWalk),
            TermVerdict::Resolved,
            "seed {seed}: {f:?}"
        );
        let n = f.terms.arw_deg_per_sqrt_h;
        let (v, se) = (n.value.unwrap(), n.stderr.unwrap());
        assert!(
            (v - n_true).abs() < 3.0 * se && se < 0.2 * n_true,
            "seed {seed}: N = {v} ± {se}, truth {n_true}"
        );
        for t in [Term::BiasInstability, Term::RateRandomWalk] {
            assert!(!f.verdict(t).is_resolved(), "seed {seed}: {t:?} {f:?}");
        }
        // The same analysis over the whole range, for the comparison: rejected.
        let full = fit(
            &c,
            &FitOptions {
                range: RangeChoice::Full,
                ..o.clone()
            },
        )
        .unwrap();
        assert!(left_out(&full).is_none());
        assert_eq!(full.verdict(Term::AngleRandomWalk), TermVerdict::Rejected);
    }
}

/// The discrepancy is in the error: a coefficient's standard error after the regions
/// are left out is at least the shift that leaving them out made (GUM F.2.4.5).
#[test]
fn the_shift_is_in_the_error() {
    let c = rate_curve(&arw(1 << 16, 3), &sine(0.01, 1.0 / 3000.0));
    let o = FitOptions {
        terms: "a0,a1,a2,a3,a4".parse().unwrap(),
        ..independent()
    };
    let f = fit(&c, &o).unwrap();
    let x = f
        .warnings
        .iter()
        .find_map(|w| match w {
            FitWarning::RegionsLeftOut { exclusion } => Some(exclusion),
            _ => None,
        })
        .expect("regions left out");
    assert!(x.full.verdict == Verdict::Rejected);
    for s in &x.shifts {
        let se = f.coefficients[s.term.index()].stderr.unwrap();
        let shift = (s.value_kept - s.value_full).abs();
        assert!(se >= shift && se >= s.stderr_kept, "{s:?}: se {se}");
        assert!((se * se - s.stderr_kept.powi(2) - shift * shift).abs() <= 1e-9 * se * se);
    }
}

/// A record of the model itself leaves nothing out.
#[test]
fn a_record_of_the_model_leaves_nothing_out() {
    for seed in [7, 8] {
        let c = rate_curve(&arw(1 << 16, seed), &SensorStages::none());
        let f = fit(&c, &independent()).unwrap();
        assert!(left_out(&f).is_none(), "seed {seed}: {f:?}");
    }
}
