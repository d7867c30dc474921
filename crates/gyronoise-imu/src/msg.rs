//! `sensor_msgs/Imu`: one decoded sample, the log of a topic, and the two wire formats
//! (ROS 2 CDR and ROS 1 serialization), with encoders for the writers of tests and
//! benchmarks.

/// The fields of one `sensor_msgs/Imu` message that an analysis needs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImuSample {
    /// Header stamp, ns since the epoch (sec * 1e9 + nanosec).
    pub stamp_ns: i64,
    /// angular_velocity x, y, z, rad/s (REP 103).
    pub gyro: [f64; 3],
    /// linear_acceleration x, y, z, m/s^2.
    pub accel: [f64; 3],
}

/// The log of one IMU topic: the stamps and the six axes, nothing else.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ImuLog {
    /// The topic.
    pub topic: String,
    /// frame_id of the first message.
    pub frame_id: String,
    /// Stamp of the first message, ns.
    pub t0_ns: i64,
    /// Stamps relative to the first, s (f64 keeps 0.1 ns over 24 h).
    pub t_s: Vec<f64>,
    /// angular_velocity x, y, z, rad/s.
    pub gyro: [Vec<f64>; 3],
    /// linear_acceleration x, y, z, m/s^2.
    pub accel: [Vec<f64>; 3],
}

impl ImuLog {
    /// An empty log of `topic`.
    pub fn new(topic: &str) -> ImuLog {
        ImuLog {
            topic: topic.to_string(),
            ..Default::default()
        }
    }

    /// Appends one sample.
    pub fn push(&mut self, s: &ImuSample) {
        if self.t_s.is_empty() {
            self.t0_ns = s.stamp_ns;
        }
        self.t_s.push((s.stamp_ns - self.t0_ns) as f64 * 1e-9);
        for i in 0..3 {
            self.gyro[i].push(s.gyro[i]);
            self.accel[i].push(s.accel[i]);
        }
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.t_s.len()
    }

    /// True when the log holds no sample.
    pub fn is_empty(&self) -> bool {
        self.t_s.is_empty()
    }

    /// Bytes the arrays hold.
    pub fn heap_bytes(&self) -> usize {
        7 * self.t_s.capacity() * 8 + self.frame_id.capacity()
    }
}

/// A little or big endian cursor with CDR alignment (relative to the payload start).
struct Cursor<'a> {
    b: &'a [u8],
    pos: usize,
    le: bool,
    align: bool,
}

impl Cursor<'_> {
    fn take(&mut self, n: usize, align: usize) -> Result<&[u8], String> {
        if self.align {
            self.pos = self.pos.div_ceil(align) * align;
        }
        let end = self.pos + n;
        if end > self.b.len() {
            return Err(format!(
                "message ends after {} bytes, {end} needed (not a sensor_msgs/Imu?)",
                self.b.len()
            ));
        }
        let s = &self.b[self.pos..end];
        self.pos = end;
        Ok(s)
    }

    fn u32(&mut self) -> Result<u32, String> {
        let s: [u8; 4] = self.take(4, 4)?.try_into().expect("4 bytes");
        Ok(if self.le {
            u32::from_le_bytes(s)
        } else {
            u32::from_be_bytes(s)
        })
    }

    fn f64(&mut self) -> Result<f64, String> {
        let s: [u8; 8] = self.take(8, 8)?.try_into().expect("8 bytes");
        Ok(if self.le {
            f64::from_le_bytes(s)
        } else {
            f64::from_be_bytes(s)
        })
    }

    fn string(&mut self) -> Result<String, String> {
        let n = self.u32()? as usize;
        let s = self.take(n, 1)?;
        let s = s.strip_suffix(&[0]).unwrap_or(s);
        Ok(String::from_utf8_lossy(s).into_owned())
    }

    /// orientation (4), its covariance (9), angular_velocity (3), covariance (9),
    /// linear_acceleration (3), covariance (9).
    fn body(&mut self, stamp_ns: i64) -> Result<ImuSample, String> {
        let mut v = [0.0; 37];
        for x in v.iter_mut() {
            *x = self.f64()?;
        }
        Ok(ImuSample {
            stamp_ns,
            gyro: [v[13], v[14], v[15]],
            accel: [v[25], v[26], v[27]],
        })
    }
}

/// Decodes a ROS 2 `sensor_msgs/msg/Imu` in CDR (the 4-byte encapsulation header, then
/// the fields with CDR alignment; little or big endian). Returns the sample and the
/// frame_id.
///
/// # Errors
/// A message naming what is wrong (short message, unknown encapsulation).
pub fn decode_cdr(b: &[u8]) -> Result<(ImuSample, String), String> {
    if b.len() < 4 {
        return Err("message shorter than the CDR encapsulation header".into());
    }
    let le = match (b[0], b[1]) {
        (0, 1) => true,
        (0, 0) => false,
        _ => {
            return Err(format!(
                "CDR encapsulation {:02x} {:02x} is not plain CDR (00 00 or 00 01)",
                b[0], b[1]
            ))
        }
    };
    let mut c = Cursor {
        b: &b[4..],
        pos: 0,
        le,
        align: true,
    };
    let sec = c.u32()? as i32;
    let nanosec = c.u32()?;
    let frame = c.string()?;
    let s = c.body(sec as i64 * 1_000_000_000 + nanosec as i64)?;
    Ok((s, frame))
}

/// Decodes a ROS 1 `sensor_msgs/Imu` (little endian, packed: header seq, stamp secs and
/// nsecs, frame_id, then 37 float64).
///
/// # Errors
/// A message naming what is wrong.
pub fn decode_ros1(b: &[u8]) -> Result<(ImuSample, String), String> {
    let mut c = Cursor {
        b,
        pos: 0,
        le: true,
        align: false,
    };
    let _seq = c.u32()?;
    let sec = c.u32()?;
    let nsec = c.u32()?;
    let frame = c.string()?;
    let s = c.body(sec as i64 * 1_000_000_000 + nsec as i64)?;
    Ok((s, frame))
}

fn fields(s: &ImuSample) -> [f64; 37] {
    let mut v = [0.0; 37];
    v[3] = 1.0; // identity orientation
    v[13..16].copy_from_slice(&s.gyro);
    v[25..28].copy_from_slice(&s.accel);
    v
}

/// Encodes a sample as ROS 2 CDR little endian (for test and benchmark writers).
pub fn encode_cdr(s: &ImuSample, frame_id: &str, out: &mut Vec<u8>) {
    out.clear();
    out.extend_from_slice(&[0, 1, 0, 0]);
    let sec = s.stamp_ns.div_euclid(1_000_000_000) as i32;
    let nsec = s.stamp_ns.rem_euclid(1_000_000_000) as u32;
    out.extend_from_slice(&sec.to_le_bytes());
    out.extend_from_slice(&nsec.to_le_bytes());
    out.extend_from_slice(&(frame_id.len() as u32 + 1).to_le_bytes());
    out.extend_from_slice(frame_id.as_bytes());
    out.push(0);
    while !(out.len() - 4).is_multiple_of(8) {
        out.push(0);
    }
    for x in fields(s) {
        out.extend_from_slice(&x.to_le_bytes());
    }
}

/// Encodes a sample in ROS 1 serialization (for test and benchmark writers).
pub fn encode_ros1(s: &ImuSample, seq: u32, frame_id: &str, out: &mut Vec<u8>) {
    out.clear();
    out.extend_from_slice(&seq.to_le_bytes());
    out.extend_from_slice(&((s.stamp_ns / 1_000_000_000) as u32).to_le_bytes());
    out.extend_from_slice(&((s.stamp_ns % 1_000_000_000) as u32).to_le_bytes());
    out.extend_from_slice(&(frame_id.len() as u32).to_le_bytes());
    out.extend_from_slice(frame_id.as_bytes());
    for x in fields(s) {
        out.extend_from_slice(&x.to_le_bytes());
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn both_wire_formats_round_trip_and_refuse_short_messages() {
        let s = ImuSample {
            stamp_ns: 1_700_000_000_123_456_789,
            gyro: [0.1, -0.2, 0.3],
            accel: [0.01, 0.02, 9.81],
        };
        let mut b = Vec::new();
        for frame in ["", "imu", "imu_link"] {
            encode_cdr(&s, frame, &mut b);
            assert_eq!(decode_cdr(&b).unwrap(), (s, frame.to_string()));
            assert!(decode_cdr(&b[..b.len() - 1]).is_err());
            encode_ros1(&s, 7, frame, &mut b);
            assert_eq!(decode_ros1(&b).unwrap(), (s, frame.to_string()));
            assert!(decode_ros1(&b[..b.len() - 1]).is_err());
        }
        // A big-endian CDR message decodes too.
        let mut be = vec![0u8, 0, 0, 0];
        be.extend_from_slice(&5i32.to_be_bytes());
        be.extend_from_slice(&6u32.to_be_bytes());
        be.extend_from_slice(&1u32.to_be_bytes());
        be.push(0);
        while (be.len() - 4) % 8 != 0 {
            be.push(0);
        }
        for k in 0..37 {
            be.extend_from_slice(&(k as f64).to_be_bytes());
        }
        let (d, _) = decode_cdr(&be).unwrap();
        assert_eq!(d.stamp_ns, 5_000_000_006);
        assert_eq!(d.gyro, [13.0, 14.0, 15.0]);
        assert_eq!(d.accel, [25.0, 26.0, 27.0]);
    }
}
