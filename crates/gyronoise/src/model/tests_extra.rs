//! Tests of the Markov and sinusoidal terms of the fit ([`super::extra`]).

use super::tests_adequacy::{arw, rate_curve};
use super::*;
use crate::fit::fit;
use crate::sim::{MarkovComponent, SensorStages, SineComponent};

fn opts(terms: &str) -> FitOptions {
    FitOptions {
        uncertainty: UncertaintyMethod::Analytic,
        terms: terms.parse().unwrap(),
        ..FitOptions::new()
    }
}

/// A Markov bump (q_c = 0.1 deg/h/sqrt(h), T_c = 100 s: about six times the white
/// level near tau = T_c) on white rate noise.
fn markov_stages(q_c: f64, t_c_s: f64) -> SensorStages {
    SensorStages {
        markov: vec![MarkovComponent {
            qc_deg_per_h_per_sqrt_h: q_c,
            tc_s: t_c_s,
        }],
        ..SensorStages::none()
    }
}

fn sine_stages(amplitude: f64, f_hz: f64) -> SensorStages {
    SensorStages {
        sines: vec![SineComponent {
            amplitude_deg_per_h: amplitude,
            frequency_hz: f_hz,
            phase_deg: None,
        }],
        ..SensorStages::none()
    }
}

/// `|x - truth| <= k se`, with a message.
fn within(what: &str, x: f64, se: Option<f64>, truth: f64, k: f64) {
    let se = se.unwrap_or_else(|| panic!("{what}: no standard error"));
    assert!(
        (x - truth).abs() <= k * se,
        "{what}: {x} +- {se} vs {truth}"
    );
}

/// Eq. 1 alone over the whole range is rejected and resolves nothing. (Under the
/// automatic range the extra term's tau region would be left out instead:
/// tests_regions.)
fn eq1_is_rejected_over_the_whole_range(c: &Curve) -> ModelFit {
    let o = FitOptions {
        range: RangeChoice::Full,
        ..opts("a0,a1,a2,a3,a4")
    };
    let eq1 = fit(c, &o).unwrap();
    assert_eq!(eq1.adequacy.unwrap().verdict, Verdict::Rejected);
    assert!(eq1.coefficients.iter().all(|c| !c.resolved));
    eq1
}

/// A Markov bump on white rate noise: eq. 1 alone is rejected and resolves nothing;
/// with the Markov term the model is adequate and T_c, q_c and a1 are recovered within
/// their (analytic) errors; the default term set adds the term by itself and says so.
#[test]
fn markov_bump_is_rejected_by_eq1_and_recovered_with_markov() {
    let (q_c, t_c) = (0.1, 100.0);
    let c = rate_curve(&arw(1 << 18, 4), &markov_stages(q_c, t_c));
    let eq1 = eq1_is_rejected_over_the_whole_range(&c);
    assert!(eq1.markov.is_none());

    let f = fit(&c, &opts("a0,a1,a2,a3,a4,markov")).unwrap();
    assert_eq!(f.adequacy.unwrap().verdict, Verdict::Adequate, "{f:?}");
    let k = f.markov.expect("a Markov term was fitted");
    assert!(k.resolved && !k.added, "{k:?}");
    within("T_c", k.t_c_s, k.t_c_s_stderr, t_c, 2.5);
    within("q_c", k.q_c_deg_per_h_per_sqrt_h, k.q_c_stderr, q_c, 2.5);
    assert!(k.t_c_s_stderr.unwrap() < 0.1 * t_c, "{k:?}");
    let a1 = f.coefficients[1];
    within("a1", a1.value.unwrap(), a1.stderr, 20e-8, 2.5);
    assert!(a1.resolved);
    assert_eq!(f.uncertainty.method, UncertaintyMethod::Analytic);
    // The model carries the term, so predictions and residuals include it.
    let m = f.model();
    assert_eq!(m.markov.len(), 1);
    let tau = 150.0;
    assert!((f.predict(tau) - m.power_law_avar(tau) - k.term().avar(tau)).abs() < 1e-18);

    let auto = fit(&c, &opts("auto")).unwrap();
    assert!(
        auto.markov.is_some_and(|k| k.added && k.resolved),
        "{auto:?}"
    );
    assert!(auto.sinusoid.is_none());
    assert!(auto.warnings.iter().any(|w| matches!(
        w,
        FitWarning::TermsAdded { terms, .. } if terms == &[ExtraTerm::Markov]
    )));
    assert_eq!(auto.adequacy.unwrap().verdict, Verdict::Adequate);
}

/// The same for a sinusoid (A = 0.003 deg/h at f = 1/3000 Hz, about nine times the
/// white level at its Allan peak).
#[test]
fn sinusoid_is_rejected_by_eq1_and_recovered_with_sine() {
    let (amp, f0) = (0.003, 1.0 / 3000.0);
    let c = rate_curve(&arw(1 << 17, 4), &sine_stages(amp, f0));
    eq1_is_rejected_over_the_whole_range(&c);

    let f = fit(&c, &opts("a0,a1,a2,a3,a4,sine")).unwrap();
    assert_eq!(f.adequacy.unwrap().verdict, Verdict::Adequate, "{f:?}");
    let s = f.sinusoid.expect("a sinusoid was fitted");
    assert!(s.resolved, "{s:?}");
    within("f_0", s.f_hz, s.f_hz_stderr, f0, 2.5);
    within(
        "amplitude",
        s.amplitude_deg_per_h,
        s.amplitude_stderr,
        amp,
        2.5,
    );
    assert_eq!(f.model().sinusoids.len(), 1);

    let auto = fit(&c, &opts("auto")).unwrap();
    assert!(
        auto.sinusoid.is_some_and(|s| s.added && s.resolved),
        "{auto:?}"
    );
    assert!(
        auto.markov.is_none(),
        "the sinusoid alone is enough: {auto:?}"
    );
}

/// On a record of eq. 1 itself the default term set adds nothing, and an explicit
/// Markov term finds nothing to resolve.
#[test]
fn no_bump_no_term() {
    let c = rate_curve(&arw(1 << 16, 7), &SensorStages::none());
    let auto = fit(&c, &opts("auto")).unwrap();
    assert!(auto.markov.is_none() && auto.sinusoid.is_none());
    assert!(!auto
        .warnings
        .iter()
        .any(|w| matches!(w, FitWarning::TermsAdded { .. })));
    let f = fit(&c, &opts("a0,a1,markov")).unwrap();
    let k = f.markov.unwrap();
    assert!(!k.resolved, "{k:?}");
    assert!(f.warnings.iter().any(|w| matches!(
        w,
        FitWarning::ExtraUnresolved {
            term: ExtraTerm::Markov,
            ..
        }
    )));
}

#[test]
fn term_sets_parse() {
    let t: TermSet = "a0,a1,a3,markov".parse().unwrap();
    assert_eq!(t.power, [true, true, false, true, false]);
    assert!(t.markov && !t.sinusoid && !t.auto);
    assert_eq!(t.n_parameters(), 5);
    assert_eq!(t.names(), ["a0", "a1", "a3", "markov"]);
    let t: TermSet = "a1,sine".parse().unwrap();
    assert!(t.sinusoid && !t.markov);
    assert_eq!("auto".parse::<TermSet>().unwrap(), TermSet::default());
    assert!(TermSet::default().auto);
    // The library names the option, not a command-line spelling.
    let e = "a1,bump".parse::<TermSet>().unwrap_err().to_string();
    assert!(e.starts_with("invalid terms"), "{e}");
}

/// The coverage of the 95 % intervals of T_c and q_c over seeds (analytic errors).
/// `cargo test -p gyronoise --release --lib -- --ignored markov_coverage --nocapture`;
/// `GYRONOISE_RUNS` sets the number of seeds (default 20).
/// One coverage run: T_c, q_c and a1 covered, adequate, fitted T_c.
type Run = (bool, bool, bool, bool, f64);

#[test]
#[ignore = "statistical check: 20 fits of 2^18 samples"]
fn markov_coverage() {
    use rayon::prelude::*;
    let runs: usize = std::env::var("GYRONOISE_RUNS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(20);
    let (q_c, t_c) = (0.1, 100.0);
    let r: Vec<Run> = (0..runs)
        .into_par_iter()
        .map(|k| {
            let c = rate_curve(
                &arw(1 << 18, crate::sim::run_seed(21, k)),
                &markov_stages(q_c, t_c),
            );
            let f = fit(&c, &opts("a0,a1,a2,a3,a4,markov")).unwrap();
            let m = f.markov.unwrap();
            let cover = |x: f64, se: Option<f64>, t: f64| {
                se.is_some_and(|s| (x - t).abs() <= RESOLVED_Z * s)
            };
            (
                cover(m.t_c_s, m.t_c_s_stderr, t_c),
                cover(m.q_c_deg_per_h_per_sqrt_h, m.q_c_stderr, q_c),
                cover(
                    f.coefficients[1].value.unwrap(),
                    f.coefficients[1].stderr,
                    20e-8,
                ),
                f.adequacy.unwrap().verdict == Verdict::Adequate,
                m.t_c_s,
            )
        })
        .collect();
    let share = |g: &dyn Fn(&Run) -> bool| r.iter().filter(|x| g(x)).count() as f64 / runs as f64;
    let mean_tc = r.iter().map(|x| x.4).sum::<f64>() / runs as f64;
    let sd_tc =
        (r.iter().map(|x| (x.4 - mean_tc).powi(2)).sum::<f64>() / (runs as f64 - 1.0)).sqrt();
    eprintln!(
        "runs {runs}: coverage T_c {:.0} %, q_c {:.0} %, a1 {:.0} %; adequate {:.0} %; T_c mean {mean_tc:.1} s, spread {sd_tc:.1} s",
        100.0 * share(&|x| x.0),
        100.0 * share(&|x| x.1),
        100.0 * share(&|x| x.2),
        100.0 * share(&|x| x.3),
    );
    // Sane: most intervals cover (binomial: 20 runs at 95 % give 16 or more with 99.7 %).
    assert!(share(&|x| x.0) >= 0.8 && share(&|x| x.1) >= 0.8);
}
