//! The JSON documents of the results: the noise-model fit ([`fit`], with [`outliers`]
//! and [`readings`]), the spectrum ([`psd`]), the dynamic Allan deviation and its
//! verdict ([`davar`], [`stationarity`]), the test plan ([`plan`]) and the cavity loss
//! ([`loss`]). One builder per result: the CLI's `--json` prints it (adding the `source`
//! it read), the Python package returns it as a dict, so a number cannot differ between
//! the two. Keys carry their units; the
//! `units` member names the rest.

use crate::davar::{Davar, Stationarity};
use crate::error::{respell, Spelling};
use crate::model::readings::Readings;
use crate::model::{FitWarning, ModelFit, Term};
use crate::outliers::{OutlierPolicy, OutlierReport};
use crate::plan::Plan;
use crate::psd::Psd;
use crate::theory::loss::LossAnswer;
use crate::Curve;
use serde_json::{json, Value};

/// The version of every `--json` document's layout (`schema_version`), raised when a key
/// changes meaning or goes away (new keys do not raise it).
pub const SCHEMA_VERSION: u32 = 3;

/// A Welch spectrum: the bins, the white level as a noise density (`null` without a
/// white plateau) and the lines.
pub fn psd(p: &Psd) -> Value {
    let u = p.unit.rate_label();
    let white = p.white.map(|w| {
        json!({
            "value": w.density.value, "low": w.density.low, "high": w.density.high,
            "unit": format!("{u}/sqrt(Hz)"),
            "arw_deg_per_sqrt_h": w.arw_deg_per_sqrt_h,
            "psd": w.psd,
            "band_hz": [w.f_low_hz, w.f_high_hz],
            "n_bins": w.n_bins, "dof": w.dof,
        })
    });
    json!({
        "schema_version": SCHEMA_VERSION,
        "tau0_s": p.tau0_s,
        "segment_len": p.segment_len,
        "n_segments": p.n_segments,
        "dof": p.dof,
        "confidence": p.confidence,
        "frequency_hz": p.frequency_hz,
        "psd": p.psd,
        "psd_low": p.psd_low,
        "psd_high": p.psd_high,
        "noise_density": white,
        "lines": p.lines.iter().map(|l| json!({
            "frequency_hz": l.frequency_hz, "amplitude": l.amplitude, "ratio": l.ratio,
        })).collect::<Vec<_>>(),
        "units": {
            "frequency_hz": "Hz", "psd": format!("({u})^2/Hz (one-sided)"),
            "noise_density": format!("{u}/sqrt(Hz)"), "amplitude": u,
        },
    })
}

/// The stationarity verdict: the keys `davar`'s document and the fit's `stationarity`
/// member share.
pub fn stationarity(s: &Stationarity) -> Value {
    json!({
        "stationary": s.stationary,
        "warmup_end_s": s.warmup_end_s,
        "warmup_found": s.warmup_found,
        "change_tau_s": s.change_tau_s,
        "change_time_s": s.change_time_s,
        "segments": s.test.segments,
        "level": s.test.level,
        "test": s.test.taus.iter().map(|t| json!({
            "tau_s": t.tau_s, "statistic": t.statistic, "dof": t.dof,
            "p_value": t.p_value, "worst_segment_start_s": t.worst_segment_start_s,
        })).collect::<Vec<_>>(),
    })
}

/// The dynamic Allan deviation (`rate_unit`: the deviation's unit), with the verdict's
/// keys at the top level.
pub fn davar(d: &Davar, rate_unit: &str) -> Value {
    let mut v = json!({
        "schema_version": SCHEMA_VERSION,
        "tau0_s": d.tau0_s,
        "window_s": d.window_s,
        "step_s": d.step_s,
        "tau_s": d.tau_s,
        "windows": d.windows.iter().map(|w| json!({
            "start_s": w.start_s, "centre_s": w.centre_s,
            "adev": w.adev.iter().map(|x| if x.is_finite() { json!(x) } else { Value::Null }).collect::<Vec<_>>(),
        })).collect::<Vec<_>>(),
        "term_shifts": d.term_shifts.iter().map(|t| json!({
            "term": t.term.ieee_key(), "whole": t.whole, "after_warmup": t.after_warmup,
        })).collect::<Vec<_>>(),
        "units": {"adev": rate_unit, "tau_s": "s", "window_s": "s", "warmup_end_s": "s"},
        "reference": "Galleani & Tavella, IEEE Trans. UFFC 56(3), 2009 (dynamic Allan variance); Bartlett 1937 (test)",
    });
    if let (Value::Object(m), Value::Object(s)) = (&mut v, stationarity(&d.stationarity)) {
        m.extend(s);
    }
    v
}

/// The test plan: per term (the fit's IEEE keys) the record length, samples and tau range
/// that resolve it.
pub fn plan(p: &Plan) -> Value {
    let mut terms = serde_json::Map::new();
    for t in &p.terms {
        terms.insert(
            t.term.ieee_key().into(),
            json!({
                "value": t.value,
                "record_length_s": t.record_length_s,
                "n_samples": t.n_samples,
                "tau_range_s": t.tau_range_s.map(|(a, b)| [a, b]),
                "reachable": t.record_length_s.is_some(),
            }),
        );
    }
    json!({
        "schema_version": SCHEMA_VERSION,
        "tau0_s": p.tau0_s,
        "rel_error": p.rel_error,
        "confidence": p.confidence,
        "z": p.z,
        "record_length_s": p.record_length_s,
        "terms": terms,
        "max_record_samples": crate::plan::MAX_PLAN_SAMPLES,
        "method": "GLS of the octave OAVAR points (m <= N/8) with their exact covariance at the model; \
                   term resolved when z se / term <= rel_error (docs/plan.md)",
        "units": {"record_length_s": "s", "tau_range_s": "s", "tau0_s": "s",
                  "arw_deg_per_sqrt_h": "deg/sqrt(h)", "bias_instability_deg_per_h": "deg/h",
                  "quantization_deg": "deg", "rate_random_walk_deg_per_h_per_sqrt_h": "deg/h/sqrt(h)",
                  "rate_ramp_deg_per_h2": "deg/h^2"},
    })
}

/// The cavity loss from b1 and what reaches a target ARW.
pub fn loss(a: &LossAnswer) -> Value {
    let r = &a.request;
    json!({
        "schema_version": SCHEMA_VERSION,
        "model": if r.cavity.modes == 2 { "round-trip loss from b1, two-mode gyro (eq. 6)" }
                 else { "round-trip loss from b1, four-mode gyro (eqs. 8, 9)" },
        "gamma": a.loss.map(|l| json!({"value": l.gamma, "low": l.low, "high": l.high,
                                       "confidence": l.confidence})),
        "q_factor": a.loss.map(|l| l.q_factor),
        "target": a.target.map(|t| json!({
            "target_arw_deg_per_sqrt_h": t.target_arw_deg_per_sqrt_h,
            "loss_for_target": t.loss_for_target,
            "intensity_quantum_only": t.intensity_quantum_only,
            "intensity_with_b0": t.intensity_with_b0})),
        "inputs": {"b1_1e8_deg2_per_h_w": r.b1_1e8_deg2_per_h_w, "b1_stderr": r.b1_stderr,
            "k4_per_rad": r.cavity.scale_factor_per_rad, "length_m": r.cavity.path_length_m,
            "wavelength_nm": r.wavelength_nm, "frequency_hz": r.cavity.frequency_hz,
            "modes": r.cavity.modes, "target_arw_deg_per_sqrt_h": r.target_arw_deg_per_sqrt_h,
            "power_w": r.power_w, "b0_1e8_deg2_per_h": r.b0_1e8_deg2_per_h},
        "units": {"gamma": "fraction per round trip", "q_factor": "1",
                  "intensity_quantum_only": "the unit of P in b1 (W for b1 in 1e-8 deg^2/h W)",
                  "intensity_with_b0": "the unit of P in b1"},
    })
}

/// The outlier screen's report with the policy applied, when it found outliers.
pub fn outliers(r: &OutlierReport, policy: OutlierPolicy) -> Option<Value> {
    r.any().then(|| {
        let mut v = json!(r);
        v["policy"] = json!(policy.name());
        v
    })
}

/// The noise-model fit of `curve` (`fit --json`): coefficients and IEEE terms, each with
/// its one verdict, its 95 % upper bound when unresolved, the record length that would
/// resolve a term the record is too short for and the outliers' effect; the adequacy,
/// the regions left out, the readings, the stationarity verdict. The warnings are the
/// library's messages with the parameters they mention spelled by `spelling` (the CLI's
/// flags, the Python keywords); `FitWarning`s keep their typed form in the fit itself.
pub fn fit(f: &ModelFit, curve: &Curve, spelling: &dyn Spelling) -> Value {
    let mut coefficients = serde_json::Map::new();
    for term in Term::ALL {
        let c = f.coefficients[term.index()];
        coefficients.insert(
            term.coefficient_name().into(),
            json!({"value": c.value, "stderr": c.stderr, "resolved": c.resolved,
                   "verdict": f.verdict(term).name(),
                   "at_bound": c.at_bound, "fixed": c.fixed,
                   "fitted": c.value.is_some()}),
        );
    }
    let mut terms = serde_json::Map::new();
    for (term, t) in f.ieee_terms() {
        terms.insert(
            term.ieee_key().into(),
            // One verdict per physical term: `resolved` and `verdict` are the
            // coefficient's (`ModelFit::verdict`); `upper_95` only when unresolved.
            {
                let verdict = f.verdict(term);
                let mut e = json!({"value": t.value, "stderr": t.stderr,
                                   "resolved": verdict.is_resolved(),
                                   "verdict": verdict.name()});
                if let Some(u) = f.upper_95(term) {
                    e["upper_95"] = json!(u);
                }
                if let Some(l) = f.resolving_record_s[term.index()] {
                    e["resolving_record_s"] = json!(l);
                }
                if let Some(x) = f.outlier_effect.iter().find(|x| x.term == term) {
                    e["outlier_effect"] = json!({"value_recorded": x.value_recorded,
                        "value_cleaned": x.value_cleaned, "shift": x.shift,
                        "tolerance": x.tolerance, "moved": x.moved});
                }
                e
            },
        );
    }
    let (a1, a1se) = f.a1_paper_units();
    let mut v = json!({
        "schema_version": SCHEMA_VERSION,
        "estimator": curve.estimator.name(),
        "tau0_s": curve.tau0_s,
        "n_samples": curve.n_samples,
        "coefficients": coefficients,
        "terms": terms,
        "a1_1e8_deg2_per_h": {"value": a1, "stderr": a1se},
        "tau_range_s": [f.tau_range_s.0, f.tau_range_s.1],
        "n_points": f.n_points,
        "weighting": f.weighting,
        "nonneg": f.nonneg,
        "reduced_chi2": f.reduced_chi2,
        "model_adequacy": f.adequacy.map(|a| {
            let mut v = adequacy(&a);
            v["level"] = json!(crate::model::ADEQUACY_LEVEL);
            v["residual_region"] = json!(a.region);
            v
        }),
        "uncertainty": f.uncertainty,
        "counting_model": f.counting,
        "uncertainty_method": crate::uncertainty::describe(&f.uncertainty),
        "warnings": f.warnings.iter().map(|w| respell(&w.to_string(), spelling)).collect::<Vec<_>>(),
        "units": {
            "a0": Term::BiasInstability.coefficient_unit(),
            "a1": Term::AngleRandomWalk.coefficient_unit(),
            "a2": Term::Quantization.coefficient_unit(),
            "a3": Term::RateRandomWalk.coefficient_unit(),
            "a4": Term::RateRamp.coefficient_unit(),
            "tau_in_model": "h", "tau_range_s": "s",
            "arw_deg_per_sqrt_h": "deg/sqrt(h)", "bias_instability_deg_per_h": "deg/h",
            "quantization_deg": "deg", "rate_random_walk_deg_per_h_per_sqrt_h": "deg/h/sqrt(h)",
            "rate_ramp_deg_per_h2": "deg/h^2", "a1_1e8_deg2_per_h": "1e-8 deg^2/h",
        },
    });
    // The Markov and sinusoidal terms (new keys; `terms.*` and `coefficients.aK.*` keep
    // their meaning: N and B are the white and flicker levels of a1 and a0).
    if let Some(k) = f.markov {
        v["markov"] = json!(k);
    }
    if let Some(s) = f.sinusoid {
        v["sinusoid"] = json!(s);
    }
    let added: Vec<&str> = f
        .warnings
        .iter()
        .find_map(|w| match w {
            FitWarning::TermsAdded { terms, .. } => Some(terms.iter().map(|t| t.name()).collect()),
            _ => None,
        })
        .unwrap_or_default();
    v["added_terms"] = json!(added);
    v["units"]["markov"] = json!({"q_c_deg_per_h_per_sqrt_h": "deg/h/sqrt(h)", "t_c_s": "s",
        "white_level_deg2_per_h": "deg^2/h"});
    v["units"]["sinusoid"] = json!({"amplitude_deg_per_h": "deg/h", "f_hz": "Hz"});
    // The typed outlier report, found by its variant (never by the warning's text).
    let screened = f.warnings.iter().find_map(|w| match w {
        FitWarning::Outliers {
            report,
            policy,
            cleaned,
            ..
        } => Some((report, *policy, *cleaned)),
        _ => None,
    });
    if let Some((mut o, cleaned)) = screened.and_then(|(r, p, c)| Some((outliers(r, p)?, c))) {
        // Whether the fit reported is that of the record with them replaced.
        o["fit_of_cleaned_record"] = json!(cleaned);
        v["outliers"] = o;
    }
    // The spectral lines taken out of the points before the fit (found by the variant).
    let lines = f.warnings.iter().find_map(|w| match w {
        FitWarning::LinesTakenOut { correction } => Some(correction),
        _ => None,
    });
    if let Some(c) = lines {
        v["lines_taken_out"] = json!(c);
    }
    if let Some(r) = &f.readings {
        v["readings"] = readings(r);
    }
    // The tau regions a rejected model was judged without (found by the variant).
    let excluded = f.warnings.iter().find_map(|w| match w {
        FitWarning::RegionsLeftOut { exclusion } => Some(exclusion),
        _ => None,
    });
    if let Some(x) = excluded {
        let a = x.full;
        let shifts: serde_json::Map<String, Value> = x
            .shifts
            .iter()
            .map(|s| {
                (
                    s.term.coefficient_name().to_string(),
                    json!({"value_full": s.value_full, "value_kept": s.value_kept,
                           "stderr_kept": s.stderr_kept}),
                )
            })
            .collect();
        v["excluded_regions"] = json!({
            "regions": x.regions,
            "full_range_adequacy": adequacy(&a),
            "shifts": shifts,
        });
    }
    // The davar verdict (`davar --json`'s keys); null for a record with gaps or too short
    // for the test.
    v["stationarity"] = f.stationarity.as_ref().map_or(Value::Null, stationarity);
    v
}

/// An adequacy test's statistic, degrees of freedom, p-value, verdict and reference.
fn adequacy(a: &crate::model::adequacy::Adequacy) -> Value {
    json!({"statistic": a.statistic, "dof": a.dof, "p_value": a.p_value,
           "verdict": a.verdict.name(), "reference": a.reference})
}

/// The datasheet readings as JSON (`readings.arw` ...), in the IEEE units of `terms`.
pub fn readings(r: &Readings) -> Value {
    let mut m = serde_json::Map::new();
    for (term, key, x) in r.list() {
        m.insert(
            key.into(),
            json!({"value": x.value, "low": x.low, "high": x.high, "tau_s": x.tau_s,
                   "resolved": x.resolved, "verdict": x.verdict.name(),
                   "region_s": x.region_s.map(|(a, b)| [a, b]),
                   "unit": term.ieee_unit()}),
        );
    }
    m.insert(
        "confidence".into(),
        json!(crate::model::readings::READING_CONFIDENCE),
    );
    m.insert(
        "method".into(),
        json!("IEEE Std 952-1997 Annex C slope method: N on the -1/2 line at tau = 1 s, K on the +1/2 line at tau = 3 s, B = min sigma / 0.664"),
    );
    Value::Object(m)
}
