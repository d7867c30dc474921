//! Tests of the one verdict per physical term ([`super::verdict`]) and of the automatic
//! choice's refusal of a Markov term at its search limit ([`super::extra`]).

use super::tests_adequacy::{arw, rate_curve};
use super::*;
use crate::fit::{apply_outliers, fit};
use crate::outliers::{detect_rates, OutlierPolicy};
use crate::sim::{GyroParams, SensorStages, WhiteRate};

fn analytic() -> FitOptions {
    FitOptions {
        uncertainty: UncertaintyMethod::Analytic,
        ..FitOptions::new()
    }
}

/// Hand-computed bounds: 1 + 1.959964 x 0.5 = 1.979982; clipped at zero; no bound
/// without a standard error.
#[test]
fn upper_95_is_value_plus_1p96_stderr_clipped_at_zero() {
    assert!((upper_95(1.0, Some(0.5)).unwrap() - 1.979_982).abs() < 1e-6);
    assert_eq!(upper_95(-3.0, Some(1.0)), Some(0.0));
    assert_eq!(upper_95(2.0, None), None);
    assert_eq!(upper_95(2.0, Some(f64::NAN)), None);
}

/// The coefficient and its IEEE term carry one verdict; an unresolved fitted term (and
/// only such a term) has the upper bound `value + 1.96 se` of its IEEE term.
fn assert_one_verdict(what: &str, f: &ModelFit) {
    for t in Term::ALL {
        let v = f.verdict(t);
        let c = f.coefficients[t.index()];
        if c.value.is_some() && !c.fixed {
            assert_eq!(c.resolved, v.is_resolved(), "{what}: {t:?} {v:?} {c:?}");
        }
        assert_eq!(f.term_resolved(t), v.is_resolved(), "{what}: {t:?}");
        let n = f.terms.get(t);
        match f.upper_95(t) {
            Some(u) => {
                assert!(v.is_unresolved(), "{what}: {t:?} {v:?}");
                let want = (n.value.unwrap() + RESOLVED_Z * n.stderr.unwrap()).max(0.0);
                assert!(
                    (u - want).abs() <= 1e-12 * want.max(1.0),
                    "{what}: {u} {want}"
                );
            }
            None => assert!(!v.is_unresolved() || n.stderr.is_none(), "{what}: {t:?}"),
        }
    }
}

/// Several simulated records, among them the MEMS-like record whose N is the white
/// level of a filter Markov term plus a1 (where the two used to disagree): the
/// coefficient and the term never disagree, before and after the outlier verdict.
#[test]
fn coefficient_and_ieee_term_share_one_verdict_on_simulated_records() {
    let white = arw(1 << 16, 11);
    let flicker = GyroParams {
        bias_instability_deg_per_h: 0.003,
        ..arw(1 << 16, 12)
    };
    let rrw = GyroParams {
        rrw_deg_per_h_per_sqrt_h: 0.002,
        ..arw(1 << 16, 13)
    };
    let mems = GyroParams {
        white: WhiteRate::Arw {
            arw_deg_per_sqrt_h: 1.0,
        },
        rrw_deg_per_h_per_sqrt_h: 20.0,
        tau0_s: 0.01,
        n_samples: 1 << 18,
        seed: 21,
        ..GyroParams::default()
    };
    let filtered = SensorStages {
        lowpass_bandwidth_hz: Some(1.0 / (2.0 * std::f64::consts::PI * 0.02)),
        lsb_deg_per_h: Some(0.05 * 3600.0),
        ..SensorStages::none()
    };
    let records = [
        ("white", rate_curve(&white, &SensorStages::none())),
        ("white+flicker", rate_curve(&flicker, &SensorStages::none())),
        ("white+rrw", rate_curve(&rrw, &SensorStages::none())),
        ("mems", rate_curve(&mems, &filtered)),
    ];
    let mut verdicts = std::collections::HashSet::new();
    for (what, c) in &records {
        let f = fit(c, &analytic()).unwrap();
        assert_one_verdict(what, &f);
        assert_eq!(
            f.coefficients[1].resolved,
            f.term_resolved(Term::AngleRandomWalk),
            "{what}"
        );
        for t in Term::ALL {
            verdicts.insert(f.verdict(t));
        }
        // Outliers that could not be judged (no cleaned fit): nothing resolved, every
        // fitted term says why, and the two still agree.
        let mut y = crate::testutil::white(4096, 3);
        y[100] += 1e3;
        let mut g = f.clone();
        apply_outliers(&mut g, &detect_rates(&y, 1.0), OutlierPolicy::Flag, None);
        assert_one_verdict(what, &g);
        for t in Term::ALL {
            let c = g.coefficients[t.index()];
            if c.value.is_some() && !c.fixed {
                assert_eq!(g.verdict(t), TermVerdict::Outliers, "{what}: {t:?}");
            }
        }
    }
    // The records exercise more than one reason.
    assert!(verdicts.contains(&TermVerdict::Resolved), "{verdicts:?}");
    assert!(verdicts.len() >= 3, "{verdicts:?}");
}

/// The verdict words of JSON are the documented ones.
#[test]
fn verdict_words() {
    for (v, w) in [
        (TermVerdict::Resolved, "resolved"),
        (TermVerdict::Zero, "zero"),
        (TermVerdict::Bound, "bound"),
        (TermVerdict::Rejected, "rejected"),
        (TermVerdict::Outliers, "outliers"),
        (TermVerdict::Counting, "counting"),
        (TermVerdict::Fixed, "fixed"),
        (TermVerdict::Unfitted, "unfitted"),
    ] {
        assert_eq!(v.name(), w);
        assert_eq!(serde_json::to_value(v).unwrap(), serde_json::json!(w));
    }
}

/// White rate noise plus bias instability (B = 0.001 deg/h, 2^18 s): a Markov term fitted
/// beside eq. 1 ends at the short end of its `T_c` search (`tau_min / 3`), where it is
/// white rate noise over every fitted tau, and swallows a1 (its error grows from 6e-10
/// to 3e-6 deg^2/h). The automatic choice is made to consider it (the eq. 1 fit is given
/// a cut range, so the filter widening applies, `extra::widened_by_filter`): with the
/// search-limit rule it refuses the term and keeps a1 resolved with its own error; the
/// same candidate off its limit would have been kept (the rule is what drops it).
#[test]
fn an_added_markov_term_at_its_search_limit_is_dropped_not_kept_beside_a1() {
    let p = GyroParams {
        bias_instability_deg_per_h: 0.001,
        tau0_s: 1.0,
        ..arw(1 << 18, 15)
    };
    let c = rate_curve(&p, &SensorStages::none());
    let eq1 = fit(
        &c,
        &FitOptions {
            terms: "a0,a1,a2,a3,a4".parse().unwrap(),
            ..analytic()
        },
    )
    .unwrap();
    let with_markov = fit(
        &c,
        &FitOptions {
            terms: "a0,a1,a2,a3,a4,markov".parse().unwrap(),
            ..analytic()
        },
    )
    .unwrap();
    let k = with_markov.markov.unwrap();
    assert!(k.at_search_limit && !k.at_bound, "{k:?}");
    let (se_eq1, se_markov) = (
        eq1.coefficients[1].stderr.unwrap(),
        with_markov.coefficients[1].stderr.unwrap(),
    );
    assert!(se_markov > 100.0 * se_eq1, "{se_markov} vs {se_eq1}");
    // The fits the automatic choice sees: eq. 1 as if its range had been cut at the short
    // end (a sensor filter's signature), the Markov candidate as fitted, its limit flag
    // kept or cleared.
    let fit_terms = |clear_limit: bool| {
        move |c: &Curve, o: &FitOptions| -> crate::error::Result<ModelFit> {
            let mut f = range::choose(c, o, &fit_one_range)?;
            match f.markov.as_mut() {
                Some(k) if clear_limit => k.at_search_limit = false,
                Some(_) => {}
                None => {
                    f.tau_range_s.0 *= 4.0;
                    f.warnings.push(FitWarning::RangeChosen {
                        tau_min_s: f.tau_range_s.0,
                        first_adequate_tau_s: f.tau_range_s.0,
                        dropped: 2,
                        p_value_full: 1e-4,
                    });
                }
            }
            Ok(f)
        }
    };
    let o = analytic();
    let chosen = extra::choose(&c, &o, &fit_terms(false)).unwrap();
    assert!(chosen.markov.is_none(), "{:?}", chosen.markov);
    assert!(
        chosen.coefficients[1].resolved && chosen.coefficients[1].stderr.unwrap() < 2.0 * se_eq1,
        "{:?}",
        chosen.coefficients[1]
    );
    let control = extra::choose(&c, &o, &fit_terms(true)).unwrap();
    assert!(
        control.markov.is_some_and(|k| k.added),
        "{:?}",
        control.markov
    );
}
