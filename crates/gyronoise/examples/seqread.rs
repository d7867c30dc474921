//! The physical yardstick for `bench/compare.sh`: how fast can this machine stream the
//! same array that the estimators read?
//!
//! ```text
//! cargo run --release -p gyronoise --example seqread -- FILE.f64 [TEXTFILE]
//! ```
//!
//! `FILE.f64` holds little-endian f64 rate samples. The program prints `key=value` lines:
//!
//! - `file_read_gbps`: bytes of the file read with `std::fs::read` (from the page cache,
//!   when the file was just written) per second, including the decode into a `Vec<f64>`.
//! - `seq_sum_gbps`: best of several plain sequential sums over that in-memory `Vec<f64>`
//!   (four lanes, so the loop vectorises): the memory bandwidth a one-pass-per-tau
//!   estimator could reach at best.
//! - `read_series_s`: `gyronoise::read::read_series` on the file (f64, rate).
//! - `compute_s`, `n_taus`: `gyronoise::compute` with OAVAR over the octave grid on that
//!   series, and how many taus it evaluated.
//! - `phase_len`: points of the angle array the estimators read (N + 1).
//! - with `TEXTFILE` (the same kind of samples as text, one per line):
//!   `text_bytes`, `text_read_series_s`: `read_series` with the text format, i.e. parsing
//!   alone, without computing anything.
//!
//! Std only (no mmap), so the example adds no dependency.

use gyronoise::read::{read_series, Column, Format, InputKind, ReadOptions};
use gyronoise::units::RateUnit;
use gyronoise::{compute, Estimator, TauGrid};
use std::hint::black_box;
use std::path::Path;
use std::time::Instant;

/// Sequential sums over the array: enough repetitions for a stable best time.
const SUM_REPS: usize = 5;

fn opts(format: Format) -> ReadOptions {
    ReadOptions {
        format,
        input: InputKind::Rate(RateUnit::DegPerHour),
        tau0_s: 1.0,
        column: Column::Index(1),
        allow_gaps: false,
        decimal_comma: false,
    }
}

fn sum4(v: &[f64]) -> f64 {
    let mut acc = [0.0f64; 4];
    let chunks = v.chunks_exact(4);
    let tail: f64 = chunks.remainder().iter().sum();
    for c in chunks {
        for l in 0..4 {
            acc[l] += c[l];
        }
    }
    (acc[0] + acc[1]) + (acc[2] + acc[3]) + tail
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.is_empty() || args.len() > 2 {
        eprintln!("usage: seqread FILE.f64 [TEXTFILE]");
        std::process::exit(2);
    }
    let path = Path::new(&args[0]);

    let t = Instant::now();
    let bytes = std::fs::read(path).expect("reading the f64 file");
    let v: Vec<f64> = bytes
        .chunks_exact(8)
        .map(|b| f64::from_le_bytes(b.try_into().expect("8 bytes")))
        .collect();
    let read_s = t.elapsed().as_secs_f64();
    drop(bytes);
    let nbytes = (v.len() * 8) as f64;
    println!("n={}", v.len());
    println!("file_read_gbps={:.3}", nbytes / read_s / 1e9);

    let mut best = f64::INFINITY;
    let mut total = 0.0;
    for _ in 0..SUM_REPS {
        let t = Instant::now();
        total += black_box(sum4(black_box(&v)));
        best = best.min(t.elapsed().as_secs_f64());
    }
    black_box(total);
    println!("seq_sum_gbps={:.3}", nbytes / best / 1e9);
    drop(v);

    let t = Instant::now();
    let series = read_series(path, &opts(Format::F64)).expect("read_series f64");
    println!("read_series_s={:.6}", t.elapsed().as_secs_f64());
    let t = Instant::now();
    let curve = compute(&series, Estimator::Oavar, &TauGrid::Octave).expect("compute");
    println!("compute_s={:.6}", t.elapsed().as_secs_f64());
    println!("n_taus={}", curve.points.len());
    println!("phase_len={}", series.phase().len());
    black_box(&curve);
    drop(series);

    if let Some(text) = args.get(1) {
        let text = Path::new(text);
        let len = std::fs::metadata(text).expect("text file").len();
        let t = Instant::now();
        let s = read_series(text, &opts(Format::Text)).expect("read_series text");
        println!("text_bytes={len}");
        println!("text_read_series_s={:.6}", t.elapsed().as_secs_f64());
        black_box(&s);
    }
}
