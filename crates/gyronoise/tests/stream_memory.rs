//! Issue 12: `--taus all` in memory bounded by about twice the angle array. A counting
//! global allocator measures the peak of live heap bytes above what the series itself
//! holds while [`compute_streamed`] runs every tau, annotated and bias-corrected, on a
//! record long enough for the estimators' all-at-once (banded) sums.
//!
//! One test function: the allocator's counters are global, so two measurements must not
//! run at the same time.

use gyronoise::confidence::AnnotateOptions;
use gyronoise::stream::{compute_streamed, StreamOptions};
use gyronoise::{Estimator, Series, SeriesUnit, TauGrid};
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering::SeqCst};

struct Counting;

static LIVE: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

fn grew(bytes: usize) {
    let now = LIVE.fetch_add(bytes, SeqCst) + bytes;
    PEAK.fetch_max(now, SeqCst);
}

// SAFETY: every call is passed to the system allocator unchanged; only sizes are counted.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let p = System.alloc(layout);
        if !p.is_null() {
            grew(layout.size());
        }
        p
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        let p = System.alloc_zeroed(layout);
        if !p.is_null() {
            grew(layout.size());
        }
        p
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        System.dealloc(ptr, layout);
        LIVE.fetch_sub(layout.size(), SeqCst);
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        let p = System.realloc(ptr, layout, new_size);
        if !p.is_null() {
            LIVE.fetch_sub(layout.size(), SeqCst);
            grew(new_size);
        }
        p
    }
}

#[global_allocator]
static A: Counting = Counting;

/// A reproducible white rate record (a 64-bit LCG; the values need only be noise-like).
fn white(n: usize) -> Vec<f64> {
    let mut s: u64 = 0x9E37_79B9_7F4A_7C15;
    (0..n)
        .map(|_| {
            s = s
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        })
        .collect()
}

/// The peak of live heap bytes above those live before, while `estimator` runs on every
/// tau of `series`, annotated where the estimator has an edf and bias-corrected.
fn peak_above_start(series: &Series, estimator: Estimator) -> (usize, usize) {
    let before = LIVE.load(SeqCst);
    PEAK.store(before, SeqCst);
    let options = StreamOptions {
        annotate: estimator
            .edf_kind()
            .map(|k| (k, AnnotateOptions::default())),
        bias_correction: true,
        chunk_points: 0,
    };
    let mut n_points = 0;
    compute_streamed(series, estimator, &TauGrid::All, &options, |chunk| {
        n_points += chunk.len();
        Ok::<(), gyronoise::Error>(())
    })
    .unwrap();
    (PEAK.load(SeqCst) - before, n_points)
}

#[test]
fn every_tau_needs_at_most_about_twice_the_angle_array() {
    let n = 1 << 18;
    let series = Series::from_rate(&white(n), 1.0, SeriesUnit::DegPerHour).unwrap();
    let angle_bytes = (n + 1) * std::mem::size_of::<f64>();
    // The curve held whole would be N/2 points of about 100 bytes each: 25 times the
    // angle array for OAVAR. The streamed run holds one chunk and the banded sums'
    // scratch.
    for estimator in [
        Estimator::Oavar,
        Estimator::Mdev,
        Estimator::Tdev,
        Estimator::Ohdev,
        Estimator::Avar,
        Estimator::Hdev,
    ] {
        let (peak, n_points) = peak_above_start(&series, estimator);
        let ratio = peak as f64 / angle_bytes as f64;
        eprintln!(
            "{estimator:?}: {n_points} points, peak {peak} bytes = {ratio:.2} x the angle array"
        );
        assert!(n_points > n / 4, "{estimator:?}: {n_points} points");
        assert!(
            ratio <= 2.0,
            "{estimator:?}: peak {peak} bytes above the series = {ratio:.2} x the angle array ({angle_bytes} bytes)"
        );
    }
}
