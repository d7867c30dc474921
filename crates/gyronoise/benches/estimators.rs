//! Per-estimator time for one whole octave curve at N = 1e4 and 1e5 rate samples.
//!
//! Run: `cargo bench -p gyronoise --bench estimators`. Each benchmark computes the full
//! octave grid (every tau the estimator allows) on seeded white rate noise; divan prints
//! the time per curve for each estimator (argument) at each N: all fourteen, the total
//! family (totdev, mtotdev, ttotdev, htotdev) and theo1 included. Taus run in parallel
//! as in `compute`. For process CPU times (on a shared machine) and a single-threaded
//! run, the same curves: `RAYON_NUM_THREADS=1 cargo run --release -p gyronoise --example
//! estimator_times`.

use gyronoise::variance::ALL_ESTIMATORS;
use gyronoise::{compute, Estimator, Series, SeriesUnit, TauGrid};

fn main() {
    divan::main();
}

/// Seeded white-ish rate noise (a 64-bit LCG mapped to [-1, 1)), so the bench needs no
/// RNG crate.
fn series(n: usize) -> Series {
    let mut s: u64 = 0x9E37_79B9_7F4A_7C15;
    let y: Vec<f64> = (0..n)
        .map(|_| {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 52) as f64 - 1.0
        })
        .collect();
    Series::from_rate(&y, 1.0, SeriesUnit::None).unwrap()
}

#[divan::bench(args = ALL_ESTIMATORS, sample_count = 3, sample_size = 1, max_time = 60)]
fn octave_n1e4(bencher: divan::Bencher, e: &Estimator) {
    let s = series(10_000);
    bencher.bench(|| compute(divan::black_box(&s), *e, &TauGrid::Octave).unwrap());
}

#[divan::bench(args = ALL_ESTIMATORS, sample_count = 1, sample_size = 1, max_time = 60)]
fn octave_n1e5(bencher: divan::Bencher, e: &Estimator) {
    let s = series(100_000);
    bencher.bench(|| compute(divan::black_box(&s), *e, &TauGrid::Octave).unwrap());
}
