//! The general covariance: fast lag sum against the lag-by-lag sum, expected values
//! against the closed forms.

use super::terms::Pair;
use super::*;

fn markov(q_c: f64, t_c_s: f64) -> Component {
    Component::Markov { q_c, t_c_s }
}

fn sine(amplitude: f64, f_hz: f64) -> Component {
    Component::Sinusoid { amplitude, f_hz }
}

/// `R(0)` of a term at `m1 = m2 = m` over `2 m^2` is its expected OAVAR.
#[test]
fn variance_of_d_gives_the_closed_forms() {
    let tau0 = 0.01;
    let comps = [
        Component::Flicker { a0: 2.5 },
        Component::RandomWalk { a3: 0.7 },
        markov(1.3, 0.004),
        markov(1.3, 0.05),
        markov(0.2, 30.0),
        markov(0.2, 3e5),
        sine(0.8, 3.3),
        sine(0.8, 0.0123),
        sine(0.8, 77.0),
        Component::Ramp { a4: 0.02 },
    ];
    for c in comps {
        let md = model_of(tau0, &[c]).unwrap();
        for m in [1usize, 2, 3, 7, 64, 1000, 65_536] {
            let p = Pair::new(&md, m, m);
            let r0 = p.r_other(0.0) + p.sine_b.iter().sum::<f64>() + p.ramp();
            let got = r0 / (2.0 * (m * m) as f64);
            let want = oavar_expected(tau0, m, &c).unwrap();
            assert!(
                (got - want).abs() <= crate::prec::CLOSED_FORM_VS_SUM_REL * want.abs().max(1e-300),
                "{c:?} m {m}: {got} vs {want}"
            );
        }
    }
}

fn check_fast(n: usize, ms: &[usize], comps: &[Component], tol: f64) {
    let pts: Vec<PointSpec> = ms.iter().map(|&m| PointSpec { m }).collect();
    let fast = oavar_covariance(n, 0.1, &pts, comps).unwrap();
    let naive = oavar_covariance_naive(n, 0.1, &pts, comps).unwrap();
    for i in 0..pts.len() {
        for j in 0..pts.len() {
            let (f, d) = (fast[(i, j)], naive[(i, j)]);
            // Relative to the diagonal scale: an off-diagonal may be near zero.
            let scale = (naive[(i, i)] * naive[(j, j)]).sqrt();
            assert!(
                (f - d).abs() <= tol * scale,
                "N {n} m {},{} {comps:?}: fast {f} naive {d} (rel {:e})",
                ms[i],
                ms[j],
                (f - d).abs() / scale
            );
        }
    }
}

/// The fast lag sum against the direct one, every term alone and mixed, over factors
/// from 1 to N/2 and records of several lengths.
#[test]
fn fast_sum_matches_the_direct_lag_sum() {
    let white = Component::White { a1: 1.0 };
    let cases: Vec<Vec<Component>> = vec![
        vec![Component::Flicker { a0: 1.0 }],
        vec![Component::RandomWalk { a3: 1.0 }],
        vec![markov(1.0, 0.35)],
        vec![markov(1.0, 40.0)],
        vec![
            white,
            Component::Flicker { a0: 0.3 },
            Component::RandomWalk { a3: 0.01 },
        ],
        vec![white, Component::WhiteAngle { a2: 0.05 }, markov(2.0, 1.0)],
        vec![white, sine(1.0, 0.37)],
        vec![white, sine(1.0, 4.1)],
        vec![Component::Flicker { a0: 1.0 }, sine(1.0, 0.0031)],
        vec![markov(1.0, 2.0), sine(2.0, 1.7)],
        vec![white, Component::Ramp { a4: 1e-4 }],
        vec![Component::Flicker { a0: 1.0 }, Component::Ramp { a4: 1e-4 }],
    ];
    for n in [997usize, 20_011] {
        let ms: Vec<usize> = [1usize, 2, 3, 8, 33, 100, 256, n / 5, n / 2]
            .into_iter()
            .filter(|&m| 2 * m <= n)
            .collect();
        for comps in &cases {
            check_fast(n, &ms, comps, 1e-9);
        }
    }
}
