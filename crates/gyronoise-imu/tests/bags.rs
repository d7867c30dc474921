//! Bags written by real writers (ROS 1 bag writer of this crate, the mcap crate's
//! writer, sqlite through rusqlite) with known white noise: the values come back bit
//! for bit, the topics are listed, and the fitted noise densities lie within their
//! intervals around the truth.

use gyronoise::model::FitOptions;
use gyronoise::timebase::TimeBase;
use gyronoise::uncertainty::UncertaintyMethod;
use gyronoise_imu::analysis::analyze_log;
use gyronoise_imu::kalibr::{kalibr, yaml};
use gyronoise_imu::ros1::{write_bag, Compression};
use gyronoise_imu::{list_topics, read_imu, ImuError, ImuSample};
use rand::SeedableRng;
use rand_distr::{Distribution, Normal};

const RATE_HZ: f64 = 100.0;
/// Gyro white-noise density, rad/s/sqrt(Hz), per axis.
const GYRO_ND: [f64; 3] = [1.0e-3, 2.0e-3, 1.5e-3];
/// Accelerometer white-noise density, m/s^2/sqrt(Hz), per axis.
const ACCEL_ND: [f64; 3] = [2.0e-3, 1.0e-3, 3.0e-3];

/// White rate noise of density d sampled at RATE_HZ has per-sample sigma d sqrt(rate).
fn samples(n: usize, seed: u64) -> Vec<ImuSample> {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let z = Normal::new(0.0, 1.0).unwrap();
    let t0 = 1_700_000_000_000_000_000i64;
    let step = (1e9 / RATE_HZ) as i64;
    (0..n)
        .map(|k| {
            let mut g = [0.0; 3];
            let mut a = [0.0; 3];
            for i in 0..3 {
                g[i] = 0.01 + GYRO_ND[i] * RATE_HZ.sqrt() * z.sample(&mut rng);
                a[i] = if i == 2 { 9.81 } else { 0.1 }
                    + ACCEL_ND[i] * RATE_HZ.sqrt() * z.sample(&mut rng);
            }
            ImuSample {
                stamp_ns: t0 + k as i64 * step,
                gyro: g,
                accel: a,
            }
        })
        .collect()
}

fn check_round_trip(path: &std::path::Path, s: &[ImuSample]) {
    let mut calls = 0;
    let log = read_imu(path, Some("/imu/data"), &mut |_, _| calls += 1).unwrap();
    assert!(calls > 0, "progress never called");
    assert_eq!(log.len(), s.len());
    assert_eq!(log.topic, "/imu/data");
    assert_eq!(log.frame_id, "imu_link");
    assert_eq!(log.t0_ns, s[0].stamp_ns);
    for (k, x) in s.iter().enumerate() {
        assert_eq!(log.t_s[k], (x.stamp_ns - s[0].stamp_ns) as f64 * 1e-9);
        for i in 0..3 {
            assert_eq!(log.gyro[i][k], x.gyro[i]);
            assert_eq!(log.accel[i][k], x.accel[i]);
        }
    }
    // No topic named: the bag's only IMU topic is taken.
    assert_eq!(read_imu(path, None, &mut |_, _| {}).unwrap().len(), s.len());
    let e = read_imu(path, Some("/imu"), &mut |_, _| {}).unwrap_err();
    assert!(matches!(e, ImuError::Topic { .. }));
    let msg = e.to_string();
    assert!(msg.contains("no topic /imu in the bag"), "{msg}");
    assert!(msg.contains("/imu/data (sensor_msgs"), "{msg}");
}

#[test]
fn every_storage_round_trips_the_six_axes_and_stamps() {
    let d = tempfile::tempdir().unwrap();
    let s = samples(3000, 1);
    for (name, c) in [
        ("none.bag", Compression::None),
        ("bz2.bag", Compression::Bz2),
        ("lz4.bag", Compression::Lz4),
    ] {
        let p = d.path().join(name);
        write_bag(&p, "/imu/data", "imu_link", s.iter().copied(), c, 32 * 1024).unwrap();
        check_round_trip(&p, &s);
        let t = list_topics(&p).unwrap();
        assert_eq!(t.len(), 1);
        assert_eq!(t[0].count, Some(3000), "{name}");
    }
    for (name, c) in [
        ("plain.mcap", None),
        ("zstd.mcap", Some(mcap::Compression::Zstd)),
    ] {
        let p = d.path().join(name);
        gyronoise_imu::mcap_io::write_mcap(&p, "/imu/data", "imu_link", s.iter().copied(), c)
            .unwrap();
        check_round_trip(&p, &s);
        assert_eq!(list_topics(&p).unwrap()[0].count, Some(3000));
    }
    // A ROS 2 bag folder: metadata.yaml + its .mcap; and the sqlite3 storage.
    let folder = d.path().join("bag_mcap");
    std::fs::create_dir(&folder).unwrap();
    gyronoise_imu::mcap_io::write_mcap(
        &folder.join("bag_mcap_0.mcap"),
        "/imu/data",
        "imu_link",
        s.iter().copied(),
        None,
    )
    .unwrap();
    std::fs::write(
        folder.join("metadata.yaml"),
        "rosbag2_bagfile_information:\n  storage_identifier: mcap\n  relative_file_paths:\n    - bag_mcap_0.mcap\n  duration:\n    nanoseconds: 1\n",
    )
    .unwrap();
    check_round_trip(&folder, &s);
    let db = d.path().join("bag_db3");
    gyronoise_imu::db3::write_db3_bag(&db, "/imu/data", "imu_link", s.iter().copied()).unwrap();
    check_round_trip(&db, &s);
    check_round_trip(&db.join("bag_db3_0.db3"), &s);
}

#[test]
fn a_file_that_is_no_bag_and_a_damaged_bag_are_refused_by_name() {
    let d = tempfile::tempdir().unwrap();
    let p = d.path().join("x.bag");
    std::fs::write(&p, "t,gx\n0,1\n").unwrap();
    let e = read_imu(&p, None, &mut |_, _| {}).unwrap_err().to_string();
    assert!(e.contains("x.bag: not a ROS bag"), "{e}");
    let s = samples(500, 2);
    write_bag(&p, "/imu/data", "imu", s, Compression::None, 1 << 20).unwrap();
    let mut b = std::fs::read(&p).unwrap();
    b.truncate(b.len() / 2);
    std::fs::write(&p, &b).unwrap();
    assert!(read_imu(&p, Some("/imu/data"), &mut |_, _| {}).is_err());
}

#[test]
fn fitted_noise_densities_come_back_within_their_intervals() {
    let d = tempfile::tempdir().unwrap();
    let p = d.path().join("white.mcap");
    let s = samples(1 << 16, 7);
    gyronoise_imu::mcap_io::write_mcap(&p, "/imu/data", "imu_link", s, None).unwrap();
    let log = read_imu(&p, None, &mut |_, _| {}).unwrap();
    let tb =
        TimeBase::from_times(&log.t_s, "white.mcap", &|k| format!("message {}", k + 1)).unwrap();
    assert!((tb.rate_hz() - RATE_HZ).abs() < 1e-6);
    let mut o = FitOptions::new();
    o.uncertainty = UncertaintyMethod::Independent;
    let axes = analyze_log(&log, &tb, &o).unwrap();
    assert_eq!(axes.len(), 6);
    for (a, truth) in axes.iter().zip(GYRO_ND.iter().chain(ACCEL_ND.iter())) {
        let n = a.si.noise_density;
        let (v, se) = (n.value.unwrap(), n.stderr.unwrap());
        assert!(a.si.noise_density_resolved, "{:?} {}", a.sensor, a.name);
        assert!(
            (v - truth).abs() < 3.0 * se,
            "{:?} {}: {v} +- {se} vs {truth}",
            a.sensor,
            a.name
        );
        assert!(se < 0.1 * truth, "{se}");
    }
    let k = kalibr(&axes, &log.topic, tb.rate_hz());
    let g = k.gyroscope_noise_density.as_ref().unwrap();
    assert_eq!(g.axis, "y");
    let text = yaml(&k, "white.mcap");
    for key in [
        "gyroscope_noise_density: ",
        "gyroscope_random_walk: ",
        "accelerometer_noise_density: ",
        "accelerometer_random_walk: ",
        "rostopic: /imu/data",
        "update_rate: 100.000",
    ] {
        assert!(text.contains(key), "{key} missing in\n{text}");
    }
}

/// The MCAP summary is read with read(2), not through a memory map: a file truncated
/// while it is being listed gives an error or the topics, never SIGBUS (which a map's
/// missing pages raise, killing this test binary). One thread cuts the file to a
/// fraction of its size and restores it, in place, while the other lists its topics.
#[test]
fn an_mcap_truncated_while_listed_is_an_error_not_a_crash() {
    use std::io::{Seek, SeekFrom, Write};
    use std::sync::atomic::{AtomicBool, Ordering};
    let d = tempfile::tempdir().unwrap();
    let p = d.path().join("live.mcap");
    let samples = (0..20_000).map(|k| gyronoise_imu::ImuSample {
        stamp_ns: 1_000_000_000 + k * 5_000_000,
        gyro: [0.01; 3],
        accel: [0.0, 0.0, 9.81],
    });
    gyronoise_imu::mcap_io::write_mcap(&p, "/imu/data", "imu", samples, None).unwrap();
    let whole = std::fs::read(&p).unwrap();
    let stop = AtomicBool::new(false);
    let (mut ok, mut refused) = (0, 0);
    std::thread::scope(|s| {
        s.spawn(|| {
            let mut f = std::fs::OpenOptions::new().write(true).open(&p).unwrap();
            let mut k = 0u64;
            while !stop.load(Ordering::Relaxed) {
                let keep = whole.len() as u64 * (1 + k % 7) / 8;
                f.set_len(keep).unwrap();
                std::thread::yield_now();
                f.seek(SeekFrom::Start(keep)).unwrap();
                f.write_all(&whole[keep as usize..]).unwrap();
                k += 1;
            }
        });
        for _ in 0..300 {
            match gyronoise_imu::mcap_io::topics(&p) {
                Ok(t) => {
                    assert!(t.iter().all(|t| t.name == "/imu/data"), "{t:?}");
                    ok += 1;
                }
                Err(_) => refused += 1,
            }
        }
        stop.store(true, Ordering::Relaxed);
    });
    assert_eq!(ok + refused, 300);
    // The file is whole again: its summary is read.
    assert_eq!(
        gyronoise_imu::mcap_io::topics(&p).unwrap()[0].count,
        Some(20_000)
    );
}
