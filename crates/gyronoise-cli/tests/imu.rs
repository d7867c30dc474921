//! `gyronoise imu` on a real ROS 1 bag, an MCAP bag and a CSV with a time column, and its
//! pointed errors (a wrong topic lists the topics; backwards time names the line; no
//! clock is refused).

use assert_cmd::Command;
use gyronoise_imu::ImuSample;
use predicates::str::contains;

/// A deterministic normal generator (xorshift + Box-Muller): white noise with no
/// dependency.
struct Gauss(u64);

impl Gauss {
    fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        ((self.0 >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }
    fn next(&mut self) -> f64 {
        let (u, v) = (self.uniform(), self.uniform());
        (-2.0 * u.ln()).sqrt() * (2.0 * std::f64::consts::PI * v).cos()
    }
}

const RATE: f64 = 200.0;
/// Gyro density rad/s/sqrt(Hz) and accelerometer density m/s^2/sqrt(Hz).
const GYRO_ND: f64 = 2e-3;
const ACCEL_ND: f64 = 1e-3;

fn samples(n: usize) -> Vec<ImuSample> {
    let mut g = Gauss(0x9E37_79B9_7F4A_7C15);
    (0..n)
        .map(|k| ImuSample {
            stamp_ns: 1_600_000_000_000_000_000 + k as i64 * 5_000_000,
            gyro: [0, 1, 2].map(|_| GYRO_ND * RATE.sqrt() * g.next()),
            accel: [0, 1, 2]
                .map(|i| if i == 2 { 9.8 } else { 0.0 } + ACCEL_ND * RATE.sqrt() * g.next()),
        })
        .collect()
}

fn bin() -> Command {
    Command::cargo_bin("gyronoise").unwrap()
}

fn kalibr_value(text: &str, key: &str) -> f64 {
    let line = text.lines().find(|l| l.starts_with(key)).unwrap();
    line.split_whitespace().nth(1).unwrap().parse().unwrap()
}

#[test]
fn imu_on_a_ros1_bag_and_an_mcap_bag_writes_kalibr_and_figures() {
    let d = tempfile::tempdir().unwrap();
    let s = samples(1 << 14);
    let bag = d.path().join("run.bag");
    gyronoise_imu::ros1::write_bag(
        &bag,
        "/imu/data",
        "imu",
        s.iter().copied(),
        gyronoise_imu::ros1::Compression::Lz4,
        1 << 18,
    )
    .unwrap();
    let mcap = d.path().join("run.mcap");
    gyronoise_imu::mcap_io::write_mcap(&mcap, "/imu/data", "imu", s.iter().copied(), None).unwrap();
    for p in [&bag, &mcap] {
        let y = d.path().join("imu.yaml");
        let fig = d.path().join("allan.svg");
        let out = bin()
            .arg("imu")
            .arg(p)
            .args(["--topic", "/imu/data", "--json", "--kalibr"])
            .arg(&y)
            .arg("--plot")
            .arg(&fig)
            .assert()
            .success()
            .get_output()
            .stdout
            .clone();
        let j: serde_json::Value = serde_json::from_slice(&out).unwrap();
        assert_eq!(j["schema_version"], 3);
        assert_eq!(j["axes"].as_array().unwrap().len(), 6);
        assert!((j["clock"]["rate_hz"].as_f64().unwrap() - RATE).abs() < 1e-6);
        let text = std::fs::read_to_string(&y).unwrap();
        let g = kalibr_value(&text, "gyroscope_noise_density:");
        let a = kalibr_value(&text, "accelerometer_noise_density:");
        // The largest of three axes: a little above the truth, within 10 %.
        assert!((g / GYRO_ND - 1.0).abs() < 0.1, "{g}");
        assert!((a / ACCEL_ND - 1.0).abs() < 0.1, "{a}");
        assert!(text.contains("rostopic: /imu/data"), "{text}");
        assert!(text.contains("update_rate: 200.000"), "{text}");
        for sensor in ["gyro", "accel"] {
            let svg =
                std::fs::read_to_string(d.path().join(format!("allan-{sensor}.svg"))).unwrap();
            for axis in ["x", "y", "z"] {
                assert!(
                    svg.contains(&format!("{sensor} {axis}")),
                    "{sensor} {axis} not in legend"
                );
            }
        }
    }
    // Wrong topic: exit 2, the topics listed with their types.
    bin()
        .arg("imu")
        .arg(&bag)
        .args(["--topic", "/imu"])
        .assert()
        .code(2)
        .stderr(contains("no topic /imu in the bag"))
        .stderr(contains("/imu/data (sensor_msgs/Imu, 16384 messages)"));
    bin()
        .arg("imu")
        .arg(&mcap)
        .arg("--list-topics")
        .assert()
        .success()
        .stdout(contains("/imu/data\tsensor_msgs/msg/Imu\t16384"));
}

/// A bag whose topic is a YAML injection (`"/imu\nrostopic: /evil # x"`) gives an
/// imu.yaml whose one `rostopic` is that topic, verbatim, as a YAML parser reads it;
/// `--list-topics` prints the name escaped, on one line, and JSON carries it verbatim.
#[test]
fn a_hostile_topic_name_stays_one_yaml_value() {
    let d = tempfile::tempdir().unwrap();
    let s = samples(1 << 12);
    let topic = "/imu\nrostopic: /evil # x";
    let bag = d.path().join("run.bag");
    gyronoise_imu::ros1::write_bag(
        &bag,
        topic,
        "imu",
        s.iter().copied(),
        gyronoise_imu::ros1::Compression::None,
        1 << 18,
    )
    .unwrap();
    let mcap = d.path().join("run.mcap");
    gyronoise_imu::mcap_io::write_mcap(&mcap, topic, "imu", s.iter().copied(), None).unwrap();
    for p in [&bag, &mcap] {
        let y = d.path().join("imu.yaml");
        bin()
            .arg("imu")
            .arg(p)
            .arg("--kalibr")
            .arg(&y)
            .assert()
            .success();
        let text = std::fs::read_to_string(&y).unwrap();
        let map: serde_norway::Mapping = serde_norway::from_str(&text).unwrap();
        assert_eq!(map["rostopic"].as_str(), Some(topic), "{text}");
        assert_eq!(
            text.lines().filter(|l| l.starts_with("rostopic")).count(),
            1,
            "{text}"
        );
        let out = bin()
            .arg("imu")
            .arg(p)
            .arg("--list-topics")
            .output()
            .unwrap();
        let listed = String::from_utf8(out.stdout).unwrap();
        assert_eq!(listed.lines().count(), 1, "{listed}");
        assert!(
            listed.starts_with("/imu\\u{a}rostopic: /evil # x\t"),
            "{listed}"
        );
        let out = bin()
            .arg("imu")
            .arg(p)
            .args(["--list-topics", "--json"])
            .output()
            .unwrap();
        let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        assert_eq!(j["schema_version"], 3);
        assert_eq!(j["topics"][0]["name"], topic);
    }
}

fn write_csv(path: &std::path::Path, s: &[ImuSample], backwards_at: Option<usize>) {
    let mut text = String::from("t,gx,gy,gz,ax,ay,az\n");
    for (k, x) in s.iter().enumerate() {
        let mut t = k as f64 / RATE;
        if Some(k) == backwards_at {
            t -= 2.0 / RATE;
        }
        let dps = x.gyro.map(|v| v.to_degrees());
        let g = x.accel.map(|v| v / 9.80665);
        text += &format!(
            "{t:.6},{:.9e},{:.9e},{:.9e},{:.9e},{:.9e},{:.9e}\n",
            dps[0], dps[1], dps[2], g[0], g[1], g[2]
        );
    }
    std::fs::write(path, text).unwrap();
}

#[test]
fn imu_on_a_csv_in_deg_s_and_g_and_its_pointed_errors() {
    let d = tempfile::tempdir().unwrap();
    let csv = d.path().join("imu.csv");
    write_csv(&csv, &samples(1 << 14), None);
    let y = d.path().join("imu.yaml");
    let args = [
        "--time-column",
        "t",
        "--gyro",
        "gx,gy,gz",
        "--gyro-unit",
        "deg/s",
        "--accel",
        "ax,ay,az",
        "--accel-unit",
        "g",
    ];
    let out = bin()
        .arg("imu")
        .arg(&csv)
        .args(args)
        .arg("--kalibr")
        .arg(&y)
        .assert()
        .success()
        .get_output()
        .stdout
        .clone();
    let table = String::from_utf8(out).unwrap();
    assert!(table.contains("clock 200.0000 Hz"), "{table}");
    assert!(
        table.contains("## gyro") && table.contains("## accel"),
        "{table}"
    );
    let text = std::fs::read_to_string(&y).unwrap();
    let g = kalibr_value(&text, "gyroscope_noise_density:");
    assert!((g / GYRO_ND - 1.0).abs() < 0.1, "{g}");
    assert!(text.contains("rostopic: /imu0"));

    // Backwards time: the line is named (data line k is file line k + 2).
    write_csv(&csv, &samples(1000), Some(500));
    bin()
        .arg("imu")
        .arg(&csv)
        .args(args)
        .assert()
        .code(2)
        .stderr(contains("imu.csv: line 502: time"))
        .stderr(contains("goes back in time from line 501"));
    // No clock at all: refused, nothing assumed.
    bin()
        .arg("imu")
        .arg(&csv)
        .args(["--gyro", "gx"])
        .assert()
        .code(2)
        .stderr(contains("the log has no clock"));
    // An accelerometer unit given for the gyro is named.
    bin()
        .arg("imu")
        .arg(&csv)
        .args(["--gyro", "gx", "--gyro-unit", "g", "--rate-hz", "200"])
        .assert()
        .code(2)
        .stderr(contains("that is an accelerometer unit"));
}
