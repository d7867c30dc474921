//! A damaged MCAP length field must be refused before anything allocates the length it
//! claims. This binary counts the largest single allocation (its own global allocator),
//! so the test fails if a 4 GiB claimed string is reserved on the way to the error.

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use gyronoise_imu::mcap_io::{read, topics, write_mcap};
use gyronoise_imu::msg::ImuLog;
use gyronoise_imu::ImuSample;

struct Largest;
static LARGEST: AtomicUsize = AtomicUsize::new(0);

// SAFETY: forwards to the system allocator; only records the size asked for.
unsafe impl GlobalAlloc for Largest {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        LARGEST.fetch_max(l.size(), Ordering::Relaxed);
        unsafe { System.alloc(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        unsafe { System.dealloc(p, l) }
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, new: usize) -> *mut u8 {
        LARGEST.fetch_max(new, Ordering::Relaxed);
        unsafe { System.realloc(p, l, new) }
    }
}

#[global_allocator]
static GLOBAL: Largest = Largest;

/// Replaces every `len u32 + name` occurrence of `name` by a claimed length of ~4 GiB.
fn damage(bytes: &mut [u8], name: &[u8]) -> usize {
    let mut pat = (name.len() as u32).to_le_bytes().to_vec();
    pat.extend_from_slice(name);
    let mut hits = 0;
    let mut i = 0;
    while i + pat.len() <= bytes.len() {
        if bytes[i..i + pat.len()] == pat[..] {
            bytes[i..i + 4].copy_from_slice(&0xFFFF_FFF0u32.to_le_bytes());
            hits += 1;
        }
        i += 1;
    }
    hits
}

#[test]
fn damaged_schema_and_channel_lengths_are_refused_without_reserving_them() {
    let d = tempfile::tempdir().unwrap();
    let samples: Vec<ImuSample> = (0..50)
        .map(|k| ImuSample {
            stamp_ns: 1_000_000_000 + k * 10_000_000,
            gyro: [0.01; 3],
            accel: [0.0, 0.0, 9.81],
        })
        .collect();
    for name in [&b"sensor_msgs/msg/Imu"[..], &b"/imu/data"[..]] {
        let p = d.path().join("damaged.mcap");
        write_mcap(&p, "/imu/data", "imu_link", samples.iter().copied(), None).unwrap();
        let mut bytes = std::fs::read(&p).unwrap();
        // In the data section and again in the summary section.
        assert!(
            damage(&mut bytes, name) >= 2,
            "{}",
            String::from_utf8_lossy(name)
        );
        std::fs::write(&p, &bytes).unwrap();
        LARGEST.store(0, Ordering::Relaxed);
        let t = topics(&p);
        let mut log = ImuLog::new("/imu/data");
        let r = read(&p, "/imu/data", &mut log, &mut |_, _| {});
        let largest = LARGEST.load(Ordering::Relaxed);
        assert!(largest < 64 << 20, "largest allocation {largest} bytes");
        let msg = format!("{:?}", r.as_ref().err());
        assert!(t.is_err() && r.is_err(), "{t:?} {msg}");
        assert!(
            msg.contains("damaged.mcap") && msg.contains("claims"),
            "{msg}"
        );
    }
}
