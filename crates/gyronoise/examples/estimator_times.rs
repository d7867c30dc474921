//! Per-estimator time for one whole octave curve, wall clock and process CPU time.
//!
//! `cargo run --release -p gyronoise --example estimator_times -- [N ...] [--only NAME,...]`
//! (default N = 1e4 and 1e5, every estimator). For each N and estimator, computes the
//! full octave grid on the same seeded white rate noise as `benches/estimators.rs` and
//! prints the wall time, the CPU time of the whole process over that call (user + system,
//! all threads, from `/proc/self/stat`, Linux only, 10 ms resolution) and the number of
//! taus. Taus run in parallel as in `compute`; set `RAYON_NUM_THREADS=1` for a
//! single-threaded run, whose wall time is then its CPU time on an idle core. The load
//! average is printed before and after so that timings on a shared machine can be judged.

use gyronoise::variance::ALL_ESTIMATORS;
use gyronoise::{compute, Series, SeriesUnit, TauGrid};
use std::time::Instant;

/// Seeded white-ish rate noise (a 64-bit LCG mapped to [-1, 1)), as in the bench.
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
    Series::from_rate(&y, 1.0, SeriesUnit::None).expect("finite samples")
}

/// User + system CPU time of this process in seconds (`None` off Linux).
fn cpu_s() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    // Fields after the parenthesised command name; utime and stime are fields 14 and 15.
    let rest = &stat[stat.rfind(')')? + 2..];
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks: f64 = f.get(11)?.parse::<f64>().ok()? + f.get(12)?.parse::<f64>().ok()?;
    Some(ticks / 100.0) // USER_HZ is 100 on Linux
}

fn loadavg() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .map(|s| s.split_whitespace().take(3).collect::<Vec<_>>().join(" "))
        .unwrap_or_else(|_| "?".into())
}

fn main() {
    let mut ns = Vec::new();
    let mut only: Option<Vec<String>> = None;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        if a == "--only" {
            let list = args.next().expect("--only NAME,...");
            only = Some(list.split(',').map(str::to_string).collect());
        } else {
            ns.push(a.parse::<f64>().expect("N is a number") as usize);
        }
    }
    if ns.is_empty() {
        ns = vec![10_000, 100_000];
    }
    println!(
        "threads {}, load average {}",
        rayon::current_num_threads(),
        loadavg()
    );
    println!(
        "{:>8} {:>10} {:>5} {:>10} {:>10}",
        "N", "estimator", "taus", "wall s", "cpu s"
    );
    for &n in &ns {
        let s = series(n);
        for e in ALL_ESTIMATORS {
            if let Some(o) = &only {
                if !o.iter().any(|x| x == e.name()) {
                    continue;
                }
            }
            let c0 = cpu_s();
            let t0 = Instant::now();
            let c = compute(&s, e, &TauGrid::Octave).expect("octave grid on white noise");
            let wall = t0.elapsed().as_secs_f64();
            let cpu = match (c0, cpu_s()) {
                (Some(a), Some(b)) => format!("{:10.3}", b - a),
                _ => format!("{:>10}", "?"),
            };
            println!(
                "{n:>8} {:>10} {:>5} {wall:10.4} {cpu}",
                e.name(),
                c.points.len()
            );
        }
    }
    println!("load average {}", loadavg());
}
