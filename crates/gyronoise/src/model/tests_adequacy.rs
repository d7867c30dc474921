//! Tests of the adequacy test and of the automatic fit range.

use super::*;
use crate::fit::fit;
use crate::sim::{
    run_seed, GyroParams, OutputKind, SensorStages, Simulator, SineComponent, WhiteRate,
};

/// The oavar curve of a simulated run (ideal rate output: no counting readout).
pub(super) fn rate_curve(p: &GyroParams, stages: &SensorStages) -> Curve {
    let s = Simulator::with_stages(p, stages)
        .unwrap()
        .into_series(OutputKind::IdealRate)
        .unwrap();
    crate::compute(&s, Estimator::Oavar, &crate::TauGrid::Octave).unwrap()
}

pub(super) fn independent() -> FitOptions {
    FitOptions {
        uncertainty: UncertaintyMethod::Independent,
        ..FitOptions::new()
    }
}

/// White rate noise with the calibration study's level, tau0 = 1 s.
pub(super) fn arw(n_samples: u64, seed: u64) -> GyroParams {
    GyroParams {
        white: WhiteRate::Arw {
            arw_deg_per_sqrt_h: 20e-8f64.sqrt(),
        },
        n_samples,
        seed,
        ..GyroParams::default()
    }
}

/// A strong sinusoid the five power-law terms cannot describe: over the whole range
/// (`--range full`, which also keeps its region in) the model is rejected and nothing
/// is resolved. (Under the automatic range its region is left out: tests_regions.)
#[test]
fn a_strong_sinusoid_is_rejected_and_resolves_nothing() {
    let p = arw(1 << 16, 3);
    // Per-sample white noise 0.027 deg/h; the sinusoid's Allan bump (0.52 A^2 near
    // tau = 0.37 / f = 1 100 s) is 100 times the white level there.
    let stages = SensorStages {
        sines: vec![SineComponent {
            amplitude_deg_per_h: 0.01,
            frequency_hz: 1.0 / 3000.0,
            phase_deg: Some(0.0),
        }],
        ..SensorStages::none()
    };
    let c = rate_curve(&p, &stages);
    let o = FitOptions {
        terms: "a0,a1,a2,a3,a4".parse().unwrap(),
        range: RangeChoice::Full,
        ..independent()
    };
    let f = fit(&c, &o).unwrap();
    let a = f.adequacy.expect("an oavar fit is tested");
    assert_eq!(a.verdict, Verdict::Rejected, "{a:?}");
    assert!(a.p_value < 1e-6, "{a:?}");
    assert!(f.coefficients.iter().all(|c| !c.resolved), "{f:?}");
    let r = f
        .warnings
        .iter()
        .find_map(|w| match w {
            FitWarning::ModelRejected { region, .. } => Some(*region),
            _ => None,
        })
        .expect("a rejected model is said so");
    assert!(r.is_some(), "the residuals' region is given");
    // The text says so too (for the user; code looks at the variant).
    assert!(f.warnings.iter().any(|w| w.to_string().contains("reject")));
}

/// On a record of the model itself the model is adequate, the range is the whole
/// default range, and the coefficients are resolved as before.
#[test]
fn a_record_of_the_model_is_adequate_on_the_whole_range() {
    let p = arw(1 << 16, 7);
    let c = rate_curve(&p, &SensorStages::none());
    let f = fit(&c, &independent()).unwrap();
    let a = f.adequacy.unwrap();
    assert_eq!(a.verdict, Verdict::Adequate, "{a:?}");
    assert_eq!(a.reference, Reference::ChiSquared);
    assert_eq!(f.tau_range_s.0, 1.0);
    assert!(f.coefficients[1].resolved);
    assert!(!f
        .warnings
        .iter()
        .any(|w| matches!(w, FitWarning::RangeChosen { .. })));
}

/// The MEMS-like record: white rate noise through a first-order low-pass of time
/// constant 0.02 s at 100 Hz, rounded to a 0.05 deg/s LSB, K = 20 deg/h/sqrt(h), no
/// flicker. Eq. 1 alone is adequate only once the filtered octaves are left out; the
/// default fit describes the filter by a Markov nuisance instead, on the whole range,
/// resolves no B, and its N interval covers the white level at tau >> T_c (the
/// sensor's N plus the LSB's rounding error, white at this LSB: `LSB^2 / 12 tau0`).
#[test]
fn mems_like_record_default_fit_models_the_filter_and_resolves_no_b() {
    let n_arw = 1.0;
    let k = 20.0;
    let lsb = 0.05 * 3600.0;
    let p = GyroParams {
        white: WhiteRate::Arw {
            arw_deg_per_sqrt_h: n_arw,
        },
        rrw_deg_per_h_per_sqrt_h: k,
        tau0_s: 0.01,
        n_samples: 1_000_000,
        seed: 20,
        ..GyroParams::default()
    };
    let stages = SensorStages {
        lowpass_bandwidth_hz: Some(1.0 / (2.0 * std::f64::consts::PI * 0.02)),
        lsb_deg_per_h: Some(lsb),
        ..SensorStages::none()
    };
    let c = rate_curve(&p, &stages);
    let tau0_h = p.tau0_s / crate::units::S_PER_H;
    let a1_true = n_arw * n_arw + lsb * lsb / 12.0 * tau0_h;
    // Eq. 1 alone: adequate from a cut range, the filtered octaves left out.
    let cut = fit(
        &c,
        &FitOptions {
            terms: "a0,a1,a2,a3,a4".parse().unwrap(),
            ..independent()
        },
    )
    .unwrap();
    assert_eq!(cut.adequacy.unwrap().verdict, Verdict::Adequate);
    assert!(cut.tau_range_s.0 > 0.1, "{:?}", cut.tau_range_s);
    assert!(cut
        .warnings
        .iter()
        .any(|w| matches!(w, FitWarning::RangeChosen { .. })));
    // The default: the Markov nuisance on the wider range.
    let f = fit(&c, &independent()).unwrap();
    let a = f.adequacy.unwrap();
    assert_eq!(a.verdict, Verdict::Adequate, "{a:?} {:?}", f.warnings);
    assert!(f.tau_range_s.0 < cut.tau_range_s.0, "{:?}", f.tau_range_s);
    assert!(f.warnings.iter().any(|w| matches!(
        w,
        FitWarning::TermsAdded { widened: true, terms, .. } if terms == &[ExtraTerm::Markov]
    )));
    let m = f.markov.expect("a Markov term");
    assert!(m.filter && m.added, "{m:?}");
    assert!(
        !f.coefficients[0].resolved,
        "no flicker: B must not be resolved: {:?}",
        f.coefficients[0]
    );
    let n = f.terms.arw_deg_per_sqrt_h;
    let (v, se) = (
        n.value.unwrap().powi(2),
        2.0 * n.value.unwrap() * n.stderr.unwrap(),
    );
    assert!(
        f.arw_resolved() && (v - a1_true).abs() < 2.5 * se,
        "N^2 {v} +- {se} vs {a1_true}"
    );
    // The white level is better determined with the filtered octaves than without.
    assert!(
        se < cut.coefficients[1].stderr.unwrap(),
        "{se} vs {:?}",
        cut.coefficients[1]
    );
    // Over the whole range eq. 1 alone is rejected and resolves nothing.
    let full = |terms: &str| {
        fit(
            &c,
            &FitOptions {
                range: RangeChoice::Full,
                terms: terms.parse().unwrap(),
                ..independent()
            },
        )
        .unwrap()
    };
    let eq1 = full("a0,a1,a2,a3,a4");
    assert_eq!(eq1.adequacy.unwrap().verdict, Verdict::Rejected);
    assert!(eq1.coefficients.iter().all(|c| !c.resolved));
    // The default term set describes the filter there by a Markov term of the filter's
    // time constant, a nuisance: N is the white level at tau >> T_c.
    let auto = full("auto");
    assert_eq!(auto.adequacy.unwrap().verdict, Verdict::Adequate);
    let k = auto.markov.expect("a Markov term was added");
    assert!(k.added && k.filter && k.resolved, "{k:?}");
    assert!((k.t_c_s / 0.02 - 1.0).abs() < 0.05, "{k:?}");
    let n = auto.terms.arw_deg_per_sqrt_h;
    let (v, se) = (n.value.unwrap(), n.stderr.unwrap());
    assert!(
        (v - a1_true.sqrt()).abs() < 2.5 * se && se < 0.02 * v,
        "N {v} +- {se} vs {}",
        a1_true.sqrt()
    );
    // coefficients.a1 keeps its meaning: the fitted white term of eq. 1 beside it.
    assert!(auto.coefficients[1].value.unwrap() < 0.5 * a1_true);
}

/// The false rejection rate on records of the model itself (white rate noise, 2^16
/// samples, default fit range) is the test's level within binomial scatter. Reduced
/// from the `adequacy` example (which runs the calibration regimes): `cargo test -p
/// gyronoise --lib -- --ignored false_rejection`; `GYRONOISE_RUNS` sets the seeds.
#[test]
#[ignore = "statistical study: 400 fits"]
fn false_rejection_rate_matches_the_level() {
    use rayon::prelude::*;
    let runs: usize = std::env::var("GYRONOISE_RUNS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(400);
    // (p-value over the whole default range, final verdict, range moved).
    let p: Vec<(f64, Verdict, bool)> = (0..runs)
        .into_par_iter()
        .map(|k| {
            let c = rate_curve(&arw(1 << 16, run_seed(11, k)), &SensorStages::none());
            let full = FitOptions {
                range: RangeChoice::Full,
                ..independent()
            };
            let p_full = fit(&c, &full).unwrap().adequacy.unwrap().p_value;
            let f = fit(&c, &independent()).unwrap();
            let moved = f
                .warnings
                .iter()
                .any(|w| matches!(w, FitWarning::RangeChosen { .. }));
            (p_full, f.adequacy.unwrap().verdict, moved)
        })
        .collect();
    let n = p.len() as f64;
    let share = |pred: &dyn Fn(&(f64, Verdict, bool)) -> bool| {
        p.iter().filter(|r| pred(r)).count() as f64 / n
    };
    let rej_full = share(&|r| r.0 < ADEQUACY_LEVEL);
    let rej = share(&|r| r.1 == Verdict::Rejected);
    let moved = share(&|r| r.2);
    let below = |l: f64| share(&|r| r.0 < l);
    eprintln!(
        "runs {runs}: whole range rejected {:.2} %, p < 5 %: {:.1} %, p < 10 %: {:.1} %; \
         range moved {:.1} %, rejected after the range choice {:.2} %",
        100.0 * rej_full,
        100.0 * below(0.05),
        100.0 * below(0.10),
        100.0 * moved,
        100.0 * rej,
    );
    // The test's level within three binomial sigmas, and a uniform p-value.
    let sd = |q: f64| (q * (1.0 - q) / n).sqrt();
    for l in [ADEQUACY_LEVEL, 0.05, 0.10] {
        assert!((below(l) - l).abs() <= 3.0 * sd(l), "{l}: {}", below(l));
    }
    // The range moves only where the whole range is rejected.
    assert!(moved <= rej_full && rej <= rej_full);
}
