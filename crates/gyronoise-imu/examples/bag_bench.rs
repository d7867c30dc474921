//! Read-speed benchmark of the bag readers (driven by `bench/imu_read.sh`).
//!
//! `bag_bench write KIND PATH N`: writes N `sensor_msgs/Imu` messages at 400 Hz
//! (KIND: mcap, ros1, ros1-lz4, ros1-bz2, db3), streaming, with white noise.
//! `bag_bench read PATH`: reads the topic, prints messages, bytes, seconds, MB/s and the
//! peak resident memory (VmHWM) of this process.

use std::path::Path;
use std::time::Instant;

use gyronoise_imu::ros1::{write_bag, Compression};
use gyronoise_imu::ImuSample;

fn samples(n: u64) -> impl Iterator<Item = ImuSample> {
    let mut x = 0x2545_F491_4F6C_DD1Du64;
    let mut u = move || {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        (x >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    (0..n).map(move |k| ImuSample {
        stamp_ns: 1_700_000_000_000_000_000 + k as i64 * 2_500_000,
        gyro: [u() * 0.1, u() * 0.1, u() * 0.1],
        accel: [u() * 0.2, u() * 0.2, 9.81 + u() * 0.2],
    })
}

fn vm_hwm_kib() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    s.lines()
        .find(|l| l.starts_with("VmHWM:"))?
        .split_whitespace()
        .nth(1)?
        .parse()
        .ok()
}

fn dir_bytes(p: &Path) -> u64 {
    if p.is_dir() {
        std::fs::read_dir(p)
            .map(|rd| {
                rd.filter_map(|e| e.ok())
                    .map(|e| dir_bytes(&e.path()))
                    .sum()
            })
            .unwrap_or(0)
    } else {
        std::fs::metadata(p).map(|m| m.len()).unwrap_or(0)
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    match args.get(1).map(String::as_str) {
        Some("write") => {
            let (kind, path) = (&args[2], Path::new(&args[3]));
            let n: u64 = args[4].parse::<f64>().expect("N") as u64;
            let s = samples(n);
            let r = match kind.as_str() {
                "mcap" => {
                    gyronoise_imu::mcap_io::write_mcap(path, "/imu/data", "imu_link", s, None)
                }
                "ros1" => write_bag(
                    path,
                    "/imu/data",
                    "imu_link",
                    s,
                    Compression::None,
                    768 * 1024,
                )
                .map_err(|e| e.to_string()),
                "ros1-lz4" => write_bag(
                    path,
                    "/imu/data",
                    "imu_link",
                    s,
                    Compression::Lz4,
                    768 * 1024,
                )
                .map_err(|e| e.to_string()),
                "ros1-bz2" => write_bag(
                    path,
                    "/imu/data",
                    "imu_link",
                    s,
                    Compression::Bz2,
                    768 * 1024,
                )
                .map_err(|e| e.to_string()),
                "db3" => gyronoise_imu::db3::write_db3_bag(path, "/imu/data", "imu_link", s),
                other => panic!("unknown kind {other}"),
            };
            r.expect("write");
        }
        Some("read") => {
            let path = Path::new(&args[2]);
            let bytes = dir_bytes(path);
            let t = Instant::now();
            let log =
                gyronoise_imu::read_imu(path, Some("/imu/data"), &mut |_, _| {}).expect("read");
            let secs = t.elapsed().as_secs_f64();
            println!(
                "messages {} bytes {} seconds {:.3} MB/s {:.1} msgs/s {:.3e} arrays_MiB {:.1} peak_rss_MiB {:.1}",
                log.len(),
                bytes,
                secs,
                bytes as f64 / 1e6 / secs,
                log.len() as f64 / secs,
                log.heap_bytes() as f64 / (1 << 20) as f64,
                vm_hwm_kib().unwrap_or(0) as f64 / 1024.0
            );
        }
        _ => eprintln!("usage: bag_bench write KIND PATH N | read PATH"),
    }
}
