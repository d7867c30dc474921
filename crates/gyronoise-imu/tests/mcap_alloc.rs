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

/// An LZ4 chunk that claims more uncompressed bytes than its frame holds: the mcap
/// reader (0.24) spun forever on it (found by fuzzing); it must be an error, promptly.
#[test]
fn lz4_chunk_claiming_more_than_its_frame_holds_is_an_error() {
    let d = tempfile::tempdir().unwrap();
    let p = d.path().join("short_frame.mcap");
    let samples = (0..200).map(|k| ImuSample {
        stamp_ns: 1_000_000_000 + k * 10_000_000,
        gyro: [0.01; 3],
        accel: [0.0, 0.0, 9.81],
    });
    write_mcap(
        &p,
        "/imu/data",
        "imu_link",
        samples,
        Some(mcap::Compression::Lz4),
    )
    .unwrap();
    let mut bytes = std::fs::read(&p).unwrap();
    // Walk the records after the magic to the first Chunk (opcode 6); its body starts
    // with message_start_time, message_end_time, uncompressed_size (u64 each).
    let mut at = 8;
    let chunk = loop {
        let len = u64::from_le_bytes(bytes[at + 1..at + 9].try_into().unwrap()) as usize;
        if bytes[at] == 0x06 {
            break at + 9;
        }
        at += 9 + len;
    };
    let size = u64::from_le_bytes(bytes[chunk + 16..chunk + 24].try_into().unwrap());
    bytes[chunk + 16..chunk + 24].copy_from_slice(&(size + 4096).to_le_bytes());
    std::fs::write(&p, &bytes).unwrap();
    let (tx, rx) = std::sync::mpsc::channel();
    let q = p.clone();
    std::thread::spawn(move || {
        let mut log = ImuLog::new("/imu/data");
        let r = read(&q, "/imu/data", &mut log, &mut |_, _| {});
        tx.send(format!("{:?}", r.err())).unwrap();
    });
    let msg = rx
        .recv_timeout(std::time::Duration::from_secs(30))
        .expect("read returns within 30 s");
    assert!(msg.contains("short_frame.mcap"), "{msg}");
}
