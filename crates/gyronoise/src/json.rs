//! The JSON documents of the results that are not the Allan chain's: the spectrum
//! ([`psd`]), the dynamic Allan deviation and its verdict ([`davar`], [`stationarity`]),
//! the test plan ([`plan`]) and the cavity loss ([`loss`]). One builder per result: the
//! CLI's `--json` prints it (adding the `source` it read), the Python package returns it
//! as a dict, so a number cannot differ between the two. Keys carry their units; the
//! `units` member names the rest.

use crate::davar::{Davar, Stationarity};
use crate::plan::Plan;
use crate::psd::Psd;
use crate::theory::loss::LossAnswer;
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
