//! Tests of the fit of eq. 1.

use super::*;
use crate::fit::fit;
use crate::units::SeriesUnit;
use crate::units::S_PER_H;
use std::f64::consts::{LN_2, PI};

fn curve_from(coef: [f64; 5], taus_s: &[f64]) -> Curve {
    let points = taus_s
        .iter()
        .enumerate()
        .map(|(k, &tau_s)| {
            let t = tau_s / 3600.0;
            let v: f64 = (0..5)
                .map(|j| coef[j] * t.powi(Term::from_index(j).power()))
                .sum();
            CurvePoint {
                m: tau_s as usize,
                tau_s,
                variance: v,
                deviation: v.sqrt(),
                n_terms: 1_000_000 >> k,
                edf: None,
                alpha: None,
                ci_low: None,
                ci_high: None,
            }
        })
        .collect();
    Curve {
        estimator: Estimator::Oavar,
        tau0_s: 1.0,
        n_samples: 1 << 22,
        unit: SeriesUnit::DegPerHour,
        points,
    }
}

#[test]
fn recovers_exact_model() {
    // The paper's gyro: a1 = 20e-8 deg^2/h, one pulse 4.15e-4 deg -> Q = q/sqrt(12).
    let q = 4.15e-4 / 12f64.sqrt();
    let truth = [1e-7, 20e-8, 3.0 * q * q, 2e-9, 0.0];
    let taus: Vec<f64> = (0..18).map(|k| 2f64.powi(k)).collect();
    let c = curve_from(truth, &taus);
    for weighting in [Weighting::None, Weighting::Uncertainty, Weighting::Gls] {
        let o = FitOptions {
            weighting,
            nonneg: true,
            terms: "a0,a1,a2,a3".parse().unwrap(),
            uncertainty: UncertaintyMethod::Independent,
            ..FitOptions::new()
        };
        let f = fit(&c, &o).unwrap();
        for j in 0..4 {
            let v = f.coefficients[j].value.unwrap();
            assert!(
                (v - truth[j]).abs() <= crate::prec::EXACT_CURVE_FIT_REL * truth[j],
                "{weighting:?} a{j}: {v}"
            );
        }
        assert!(f.coefficients[4].value.is_none());
    }
}

#[test]
fn nonneg_holds_bound_and_warns() {
    // Pure ARW, but we ask for a3 too: it must sit on the bound, unresolved.
    let taus: Vec<f64> = (0..14).map(|k| 2f64.powi(k)).collect();
    let mut c = curve_from([0.0, 2e-7, 0.0, 0.0, 0.0], &taus);
    // A little downward scatter at long tau pushes an unconstrained a3 negative.
    let last = c.points.len() - 3;
    c.points[last].variance *= 0.8;
    let mut o = FitOptions::new();
    o.uncertainty = UncertaintyMethod::Independent;
    o.terms = "a1,a3".parse().unwrap();
    let f = fit(&c, &o).unwrap();
    assert!(f.coefficients[3].at_bound);
    assert!(!f.coefficients[3].resolved);
    assert!(f.coefficients[1].resolved);
    assert!(f.warnings.iter().any(|w| matches!(
        w,
        FitWarning::Unresolved {
            term: Term::RateRandomWalk,
            ..
        }
    )));
    o.nonneg = false;
    let f = fit(&c, &o).unwrap();
    assert!(f.coefficients[3].value.unwrap() < 0.0);
}

#[test]
fn noise_terms_follow_spec_table() {
    let c = [
        Coefficient {
            value: Some(2.0 * LN_2 / PI * 0.01),
            stderr: Some(0.0),
            resolved: true,
            at_bound: false,
            fixed: false,
        },
        Coefficient {
            value: Some(4e-6),
            stderr: Some(4e-7),
            resolved: true,
            at_bound: false,
            fixed: false,
        },
        Coefficient {
            value: Some(3.0 * 1e-8),
            stderr: Some(0.0),
            resolved: true,
            at_bound: false,
            fixed: false,
        },
        Coefficient {
            value: Some(1.0 / 3.0),
            stderr: Some(0.0),
            resolved: true,
            at_bound: false,
            fixed: false,
        },
        Coefficient {
            value: Some(0.5),
            stderr: Some(0.0),
            resolved: true,
            at_bound: false,
            fixed: false,
        },
    ];
    let t = noise_terms(&c);
    let close = |a: Option<f64>, b: f64| {
        assert!((a.unwrap() - b).abs() < crate::prec::EXACT_F64_REL * b.max(1.0))
    };
    close(t.bias_instability_deg_per_h.value, 0.1);
    close(t.arw_deg_per_sqrt_h.value, 2e-3);
    close(t.arw_deg_per_sqrt_h.stderr, 1e-4);
    close(t.quantization_deg.value, 1e-4);
    close(t.rate_random_walk_deg_per_h_per_sqrt_h.value, 1.0);
    close(t.rate_ramp_deg_per_h2.value, 1.0);
}

fn counts_curve(p: &crate::sim::GyroParams) -> (Curve, Counting) {
    use crate::sim::{OutputKind, Simulator};
    let s = Simulator::new(p)
        .unwrap()
        .into_series(OutputKind::Counts)
        .unwrap();
    let c = crate::compute(&s, Estimator::Oavar, &crate::TauGrid::Octave).unwrap();
    (c, Counting::of_series(&s, p.counts_per_rad()))
}

/// The calibration study's single-run gyro: a1 = 20e-8 deg^2/h, bias 10 deg/h,
/// `resolution` counts per pulse.
fn arw_gyro(resolution: u32, n_samples: u64, seed: u64) -> crate::sim::GyroParams {
    crate::sim::GyroParams {
        white: crate::sim::WhiteRate::Arw {
            arw_deg_per_sqrt_h: 20e-8f64.sqrt(),
        },
        bias_deg_per_h: 10.0,
        resolution,
        n_samples,
        seed,
        ..crate::sim::GyroParams::default()
    }
}

fn independent(counting: Option<Counting>) -> FitOptions {
    FitOptions {
        uncertainty: UncertaintyMethod::Independent,
        counting,
        ..FitOptions::new()
    }
}

/// GLS is the default and is used on an OAVAR curve; a2 of a counts input is held at
/// the counting value q^2/4 and reported as fixed.
#[test]
fn gls_with_the_counting_model_on_a_fine_readout() {
    let p = arw_gyro(256, 1 << 14, 5);
    let (c, k) = counts_curve(&p);
    let f = fit(&c, &independent(Some(k))).unwrap();
    assert_eq!(f.weighting, Weighting::Gls);
    let q = p.count_deg();
    let a2 = f.coefficients[2];
    assert!(a2.fixed && !a2.resolved && a2.stderr == Some(0.0));
    assert!((a2.value.unwrap() / (q * q / 4.0) - 1.0).abs() < crate::prec::EXACT_F64_REL);
    let m = f.counting.unwrap();
    assert!(m.a2_fixed && m.resolvable);
    assert_eq!(f.tau_range_s.0, 1.0, "fine readout: white from tau0");
    let a1 = f.coefficients[1];
    assert!(a1.resolved && (a1.value.unwrap() / 20e-8 - 1.0).abs() < 0.05);
    assert!(
        f.warnings.iter().all(|w| !matches!(
            w,
            FitWarning::Unresolved {
                term: Term::Quantization,
                ..
            }
        )),
        "{:?}",
        f.warnings
    );
    // Without the counting readout (or with --quantization fit) a2 is fitted.
    for o in [
        independent(None),
        FitOptions {
            quantization: Quantization::Fit,
            ..independent(Some(k))
        },
    ] {
        let g = fit(&c, &o).unwrap();
        assert!(!g.coefficients[2].fixed && g.counting.is_none());
    }
}

/// Plain counting on the paper's gyro (regime b of the calibration study): the fit
/// starts where the counting error is white, about 0.25 q^2 / a1 = 775 s.
#[test]
fn plain_counting_starts_where_the_counting_error_is_white() {
    let p = arw_gyro(1, 1 << 18, 11);
    let (c, k) = counts_curve(&p);
    let f = fit(&c, &independent(Some(k))).unwrap();
    let m = f.counting.unwrap();
    let tw = m.white_from_tau_s.unwrap();
    assert!((500.0..1250.0).contains(&tw), "white from {tw} s");
    assert!(f.tau_range_s.0 >= tw, "{:?}", f.tau_range_s);
    assert!(f
        .warnings
        .iter()
        .any(|w| matches!(w, FitWarning::CountingRangeStart { .. })));
    let a1 = f.coefficients[1];
    assert!(a1.resolved, "{:?} {:?}", a1, f.warnings);
    assert!((a1.value.unwrap() - 20e-8).abs() < 3.0 * a1.stderr.unwrap());
}

/// White angle noise well above the counting error (another readout error): a2 is
/// fitted, with a warning.
#[test]
fn excess_white_angle_noise_is_fitted() {
    use crate::sim::{OutputKind, Simulator};
    use rand::SeedableRng;
    use rand_distr::{Distribution, StandardNormal};
    let p = arw_gyro(256, 1 << 14, 9);
    let s = Simulator::new(&p)
        .unwrap()
        .into_series(OutputKind::Counts)
        .unwrap();
    // White angle noise of 3e-4 deg (in deg/h·s), 200 times the counting step.
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
    let x: Vec<f64> = s
        .phase()
        .iter()
        .map(|&v| {
            let z: f64 = StandardNormal.sample(&mut rng);
            v + 3e-4 * S_PER_H * z
        })
        .collect();
    let s2 = crate::Series::from_phase(x, 1.0, crate::SeriesUnit::DegPerHour).unwrap();
    let c = crate::compute(&s2, Estimator::Oavar, &crate::TauGrid::Octave).unwrap();
    let f = fit(
        &c,
        &independent(Some(Counting::of_series(&s2, p.counts_per_rad()))),
    )
    .unwrap();
    assert!(!f.coefficients[2].fixed);
    assert!(!f.counting.unwrap().a2_fixed);
    assert!(f
        .warnings
        .iter()
        .any(|w| matches!(w, FitWarning::ExcessAngleNoise { fitted: true, .. })));
    let a2 = f.coefficients[2].value.unwrap();
    assert!((a2 / (3.0 * 9e-8) - 1.0).abs() < 0.3, "a2 {a2}");
}

#[test]
fn bad_options() {
    let taus: Vec<f64> = (0..6).map(|k| 2f64.powi(k)).collect();
    let c = curve_from([0.0, 2e-7, 0.0, 0.0, 0.0], &taus);
    let mut o = FitOptions::new();
    o.tau_min_s = Some(1000.0);
    assert!(matches!(fit(&c, &o), Err(Error::TooFewSamples { .. })));
    o.tau_min_s = Some(-1.0);
    assert!(fit(&c, &o).unwrap_err().to_string().contains("tau"));
    assert!("a5".parse::<TermSet>().is_err());
}

#[test]
fn warnings_write_coefficient_units_for_the_rate_they_are_given() {
    let w = FitWarning::Unresolved {
        term: Term::AngleRandomWalk,
        why: Unresolved::IntervalIncludesZero {
            value: 1.0,
            stderr: 1.0,
        },
    };
    assert!(w.to_string().ends_with(" deg^2/h)"), "{w}");
    let accel = w.in_unit("m/s^2").to_string();
    assert!(accel.ends_with(" (m/s^2)^2 h)"), "{accel}");
    assert!(!accel.contains("deg"), "{accel}");
    assert_eq!(
        Term::RateRamp.coefficient_unit_for("m/s^2"),
        "(m/s^2)^2/h^2"
    );
}
