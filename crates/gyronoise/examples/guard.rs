//! The in-process half of `bench/guard.sh`: ratios of two computations timed in one
//! run, alternating, median of `REPS`, so that the machine's load cancels.
//!
//! ```text
//! cargo run --release -p gyronoise --example guard -- write FILE N   # seeded LE f64 rates
//! cargo run --release -p gyronoise --example guard -- ratios [N_SCREEN] [N_ALL] [REPS]
//! ```
//!
//! `ratios` prints `key=value` lines:
//!
//! - `screen_vs_allan`: [`gyronoise::outliers::detect`] against
//!   `compute(Oavar, Octave)` on `N_SCREEN` (default 1e7) white-noise samples: the
//!   screen's cost as a share of the octave Allan pass (issue #23: at most 0.10);
//! - `streamed_vs_whole`: `compute_streamed` with intervals against `compute` then
//!   `annotate` of the whole curve, OAVAR over every tau of `N_ALL` (default 1e5)
//!   samples;
//! - the medians themselves (`*_s`), for the record.

use gyronoise::confidence::{annotate, AnnotateOptions, DEFAULT_CONFIDENCE};
use gyronoise::stream::{compute_streamed, StreamOptions};
use gyronoise::{compute, outliers, Estimator, Series, SeriesUnit, TauGrid};
use std::hint::black_box;
use std::io::Write;
use std::time::Instant;

/// Seeded standard-normal-like samples (sum of uniforms from a 64-bit LCG: no
/// dependency, the same values on every machine).
fn samples(n: usize, seed: u64) -> impl Iterator<Item = f64> {
    let mut s = seed.wrapping_mul(6_364_136_223_846_793_005) | 1;
    (0..n).map(move |_| {
        let mut t = 0.0;
        for _ in 0..4 {
            s = s
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            t += (s >> 11) as f64 / (1u64 << 53) as f64;
        }
        // Four uniforms: mean 2, variance 1/3.
        (t - 2.0) * 3f64.sqrt()
    })
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Medians of `a` and `b`, timed alternately `reps` times each.
fn alternate(reps: usize, mut a: impl FnMut(), mut b: impl FnMut()) -> (f64, f64) {
    let (mut ta, mut tb) = (Vec::new(), Vec::new());
    for _ in 0..reps {
        let t = Instant::now();
        a();
        ta.push(t.elapsed().as_secs_f64());
        let t = Instant::now();
        b();
        tb.push(t.elapsed().as_secs_f64());
    }
    (median(ta), median(tb))
}

fn series(n: usize, seed: u64) -> Series {
    let y: Vec<f64> = samples(n, seed).collect();
    Series::from_rate(&y, 1.0, SeriesUnit::DegPerHour).expect("finite samples")
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let num = |i: usize, d: f64| -> usize {
        args.get(i)
            .map_or(d, |s| s.parse::<f64>().expect("a number"))
            .round() as usize
    };
    match args.first().map(String::as_str) {
        Some("write") => {
            let path = args.get(1).expect("FILE");
            let n = num(2, 1e6);
            let mut f = std::io::BufWriter::new(std::fs::File::create(path).expect("create"));
            for v in samples(n, 20261222) {
                f.write_all(&v.to_le_bytes()).expect("write");
            }
            f.flush().expect("flush");
        }
        Some("ratios") => {
            let (n_screen, n_all, reps) = (num(1, 1e7), num(2, 1e5), num(3, 7.0));
            let s = series(n_screen, 1);
            let (screen, allan) = alternate(
                reps,
                || {
                    black_box(outliers::detect(black_box(&s)));
                },
                || {
                    black_box(compute(&s, Estimator::Oavar, &TauGrid::Octave).unwrap());
                },
            );
            // The physical floor of a separate screen pass: one parallel read of the
            // angle array (four-lane sums per chunk), timed against the screen.
            let (read, _) = alternate(
                reps,
                || {
                    use rayon::prelude::*;
                    let total: f64 = s
                        .phase()
                        .par_chunks(1 << 16)
                        .map(|c| {
                            let mut l = [0.0f64; 4];
                            for q in c.chunks_exact(4) {
                                for j in 0..4 {
                                    l[j] += q[j];
                                }
                            }
                            l.iter().sum::<f64>()
                        })
                        .sum();
                    black_box(total);
                },
                || {},
            );
            println!("screen_s={screen:.6}");
            println!("read_once_s={read:.6}");
            println!("allan_octave_s={allan:.6}");
            println!("screen_vs_allan={:.4}", screen / allan);
            let s = series(n_all, 2);
            let kind = Estimator::Oavar.edf_kind().expect("OAVAR has an edf");
            let opts = StreamOptions {
                annotate: Some((
                    kind,
                    AnnotateOptions {
                        confidence: DEFAULT_CONFIDENCE,
                        ..AnnotateOptions::default()
                    },
                )),
                ..StreamOptions::default()
            };
            let (streamed, whole) = alternate(
                reps,
                || {
                    let mut sum = 0.0;
                    compute_streamed(&s, Estimator::Oavar, &TauGrid::All, &opts, |c| {
                        sum += c.iter().map(|p| p.deviation).sum::<f64>();
                        Ok::<(), gyronoise::Error>(())
                    })
                    .unwrap();
                    black_box(sum);
                },
                || {
                    let mut c = compute(&s, Estimator::Oavar, &TauGrid::All).unwrap();
                    annotate(&mut c, &s, kind, DEFAULT_CONFIDENCE).unwrap();
                    black_box(c.points.iter().map(|p| p.deviation).sum::<f64>());
                },
            );
            println!("streamed_all_s={streamed:.6}");
            println!("whole_all_s={whole:.6}");
            println!("streamed_vs_whole={:.4}", streamed / whole);
        }
        _ => {
            eprintln!("usage: guard write FILE N | guard ratios [N_SCREEN] [N_ALL] [REPS]");
            std::process::exit(2);
        }
    }
}
