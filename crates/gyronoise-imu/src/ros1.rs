//! ROS 1 bags, format 2.0 (<http://wiki.ros.org/Bags/Format/2.0>): a reader that streams
//! chunk by chunk (uncompressed, bz2 and lz4 chunks) and a writer for tests and
//! benchmarks.
//!
//! A bag is `#ROSBAG V2.0\n` and then records: `header_len u32, header, data_len u32,
//! data`, the header a list of `len u32, name=value` fields with the opcode `op`. The
//! bag header (op 3) points at the index section after the data: connection records
//! (op 7, topic and type) and chunk infos (op 6, message counts per connection). The
//! data are chunks (op 5), each holding connection and message records (op 2: `conn`,
//! `time`, then the serialized message).
//!
//! Written from the format page rather than with the `rosbag` crate: that crate
//! memory-maps the whole bag and has had no release since 2021; a reader of the five
//! record types is 300 lines, streams, and needs only the bz2 and lz4 decoders.

use std::collections::HashMap;
use std::fs::File;
use std::io::{BufReader, BufWriter, Read, Seek, SeekFrom, Write};
use std::path::Path;

use crate::bag::TopicInfo;
use crate::error::{ImuError, Result};
use crate::le::{le_u32, le_u64};
use crate::msg::{decode_ros1, encode_ros1, ImuLog, ImuSample};
use crate::Progress;

const MAGIC: &[u8] = b"#ROSBAG V2.0\n";
const OP_MSG_DATA: u8 = 0x02;
const OP_BAG_HEADER: u8 = 0x03;
const OP_INDEX_DATA: u8 = 0x04;
const OP_CHUNK: u8 = 0x05;
const OP_CHUNK_INFO: u8 = 0x06;
const OP_CONNECTION: u8 = 0x07;
/// Records longer than this are refused as damage (chunks are ~768 KiB by default).
const MAX_RECORD: u32 = 1 << 30;

/// Most a chunk's claimed decompressed size reserves ahead (the buffer grows past it as
/// the data really decompress): a damaged size field must not allocate 4 GiB up front.
const RESERVE_MAX: usize = 64 << 20;

/// The fields of a record header.
struct Fields<'a>(Vec<(&'a [u8], &'a [u8])>);

impl<'a> Fields<'a> {
    fn parse(mut b: &'a [u8]) -> std::result::Result<Fields<'a>, String> {
        let mut v = Vec::new();
        while !b.is_empty() {
            let n = le_u32(b, 0).ok_or("truncated header field")? as usize;
            let f = b.get(4..4 + n).ok_or("header field runs past the header")?;
            let eq = f
                .iter()
                .position(|&c| c == b'=')
                .ok_or("header field without '='")?;
            v.push((&f[..eq], &f[eq + 1..]));
            b = &b[4 + n..];
        }
        Ok(Fields(v))
    }

    fn get(&self, name: &str) -> Option<&'a [u8]> {
        self.0
            .iter()
            .find(|(k, _)| *k == name.as_bytes())
            .map(|(_, v)| *v)
    }

    fn u32(&self, name: &str) -> std::result::Result<u32, String> {
        let v = self.get(name).ok_or_else(|| format!("no field {name}"))?;
        Ok(le_u32(v, 0).ok_or("short field")?)
    }

    fn u64(&self, name: &str) -> std::result::Result<u64, String> {
        let v = self.get(name).ok_or_else(|| format!("no field {name}"))?;
        Ok(le_u64(v, 0).ok_or("short field")?)
    }

    fn str(&self, name: &str) -> String {
        String::from_utf8_lossy(self.get(name).unwrap_or_default()).into_owned()
    }

    fn op(&self) -> std::result::Result<u8, String> {
        self.get("op")
            .and_then(|v| v.first().copied())
            .ok_or_else(|| "record without op".to_string())
    }
}

/// A connection: topic and type.
#[derive(Debug, Clone)]
struct Conn {
    topic: String,
    msg_type: String,
}

fn conn_of(header: &Fields, data: &[u8]) -> std::result::Result<(u32, Conn), String> {
    let id = header.u32("conn")?;
    let d = Fields::parse(data)?;
    Ok((
        id,
        Conn {
            topic: header.str("topic"),
            msg_type: d.str("type"),
        },
    ))
}

/// Reads one record into `header` and `data`; false at the end of the file.
fn read_record<R: Read>(
    r: &mut R,
    header: &mut Vec<u8>,
    data: &mut Vec<u8>,
) -> std::io::Result<bool> {
    let mut len = [0u8; 4];
    match r.read_exact(&mut len) {
        Ok(()) => {}
        Err(e) if e.kind() == std::io::ErrorKind::UnexpectedEof => return Ok(false),
        Err(e) => return Err(e),
    }
    for (i, buf) in [header, data].into_iter().enumerate() {
        if i == 1 {
            r.read_exact(&mut len)?;
        }
        let n = u32::from_le_bytes(len);
        if n > MAX_RECORD {
            return Err(std::io::Error::new(
                std::io::ErrorKind::InvalidData,
                format!("a record of {n} bytes: the bag is damaged"),
            ));
        }
        // Grown as the bytes arrive (not sized from the claimed length): a damaged length
        // then costs the bytes the file really holds, not a zeroed gigabyte.
        buf.clear();
        let got = r.by_ref().take(u64::from(n)).read_to_end(buf)?;
        if got != n as usize {
            return Err(std::io::ErrorKind::UnexpectedEof.into());
        }
    }
    Ok(true)
}

/// Iterates the records of a byte slice (a decompressed chunk).
fn records(mut b: &[u8]) -> impl Iterator<Item = std::result::Result<(&[u8], &[u8]), String>> {
    std::iter::from_fn(move || {
        if b.is_empty() {
            return None;
        }
        let mut take = || -> std::result::Result<&[u8], String> {
            let n = le_u32(b, 0).ok_or("truncated record in chunk")? as usize;
            let s = b.get(4..4 + n).ok_or("record runs past its chunk")?;
            b = &b[4 + n..];
            Ok(s)
        };
        let r = take().and_then(|h| take().map(|d| (h, d)));
        if r.is_err() {
            b = &[];
        }
        Some(r)
    })
}

struct Opened {
    r: BufReader<File>,
    index_pos: u64,
    data_start: u64,
    len: u64,
}

fn open(path: &Path) -> Result<Opened> {
    let io = |source| ImuError::Io {
        path: path.to_path_buf(),
        source,
    };
    let fmt = |reason: String| ImuError::Format {
        path: path.to_path_buf(),
        reason,
    };
    let f = File::open(path).map_err(io)?;
    let len = f.metadata().map_err(io)?.len();
    let mut r = BufReader::with_capacity(1 << 20, f);
    let mut magic = [0u8; 13];
    r.read_exact(&mut magic).map_err(io)?;
    if magic != MAGIC {
        return Err(fmt("not a ROS 1 bag 2.0 (no #ROSBAG V2.0 line)".into()));
    }
    let (mut h, mut d) = (Vec::new(), Vec::new());
    if !read_record(&mut r, &mut h, &mut d).map_err(io)? {
        return Err(fmt("no bag header record".into()));
    }
    let fields = Fields::parse(&h).map_err(fmt)?;
    if fields.op().map_err(fmt)? != OP_BAG_HEADER {
        return Err(fmt("the first record is not the bag header".into()));
    }
    let index_pos = fields.u64("index_pos").map_err(fmt)?;
    let data_start = r.stream_position().map_err(io)?;
    Ok(Opened {
        r,
        index_pos,
        data_start,
        len,
    })
}

/// The topics of a ROS 1 bag: from the index section when the bag is indexed (a few
/// reads), else from a scan of the whole bag.
///
/// # Errors
/// I/O and format errors naming the file.
pub fn topics(path: &Path) -> Result<Vec<TopicInfo>> {
    let io = |source| ImuError::Io {
        path: path.to_path_buf(),
        source,
    };
    let fmt = |reason: String| ImuError::Format {
        path: path.to_path_buf(),
        reason,
    };
    let mut o = open(path)?;
    let mut conns: Vec<(u32, Conn)> = Vec::new();
    let mut counts: HashMap<u32, u64> = HashMap::new();
    let indexed = o.index_pos > 0 && o.index_pos < o.len;
    if indexed {
        o.r.seek(SeekFrom::Start(o.index_pos)).map_err(io)?;
        let (mut h, mut d) = (Vec::new(), Vec::new());
        while read_record(&mut o.r, &mut h, &mut d).map_err(io)? {
            let f = Fields::parse(&h).map_err(fmt)?;
            match f.op().map_err(fmt)? {
                OP_CONNECTION => conns.push(conn_of(&f, &d).map_err(fmt)?),
                OP_CHUNK_INFO => {
                    for pair in d.chunks_exact(8) {
                        let c = le_u32(pair, 0).expect("chunks of 8 bytes");
                        let n = le_u32(pair, 4).expect("chunks of 8 bytes");
                        *counts.entry(c).or_default() += n as u64;
                    }
                }
                _ => {}
            }
        }
    } else {
        scan(
            path,
            &mut o,
            &mut |c, conn| conns.push((c, conn.clone())),
            None,
        )?;
    }
    let mut out: Vec<TopicInfo> = Vec::new();
    for (id, c) in conns {
        let n = if indexed {
            counts.get(&id).copied()
        } else {
            None
        };
        match out.iter_mut().find(|t| t.name == c.topic) {
            Some(t) => t.count = t.count.zip(n).map(|(a, b)| a + b),
            None => out.push(TopicInfo {
                name: c.topic,
                msg_type: c.msg_type,
                count: if indexed { Some(n.unwrap_or(0)) } else { None },
            }),
        }
    }
    Ok(out)
}

type MsgSink<'a> = (&'a str, &'a mut ImuLog, Progress<'a>);

/// Streams the data section: every connection record goes to `on_conn`; with `sink`,
/// the messages on its topic are decoded into its log.
fn scan(
    path: &Path,
    o: &mut Opened,
    on_conn: &mut dyn FnMut(u32, &Conn),
    mut sink: Option<MsgSink<'_>>,
) -> Result<()> {
    let io = |source| ImuError::Io {
        path: path.to_path_buf(),
        source,
    };
    let fmt = |reason: String| ImuError::Format {
        path: path.to_path_buf(),
        reason,
    };
    o.r.seek(SeekFrom::Start(o.data_start)).map_err(io)?;
    let end = if o.index_pos > 0 && o.index_pos <= o.len {
        o.index_pos
    } else {
        o.len
    };
    let mut wanted: Vec<u32> = Vec::new();
    let (mut h, mut d, mut plain) = (Vec::new(), Vec::new(), Vec::new());
    let mut pos = o.data_start;
    let mut on_record =
        |h: &[u8], d: &[u8], wanted: &mut Vec<u32>, sink: &mut Option<MsgSink<'_>>| -> Result<()> {
            let f = Fields::parse(h).map_err(fmt)?;
            match f.op().map_err(fmt)? {
                OP_CONNECTION => {
                    let (id, c) = conn_of(&f, d).map_err(fmt)?;
                    if let Some((topic, _, _)) = sink.as_ref() {
                        if c.topic == *topic
                            && crate::bag::is_imu_type(&c.msg_type)
                            && !wanted.contains(&id)
                        {
                            wanted.push(id);
                        }
                    }
                    on_conn(id, &c);
                }
                OP_MSG_DATA => {
                    if let Some((topic, log, _)) = sink.as_mut() {
                        let id = f.u32("conn").map_err(fmt)?;
                        if wanted.contains(&id) {
                            let (s, frame): (ImuSample, String) =
                                decode_ros1(d).map_err(|reason| ImuError::Message {
                                    path: path.to_path_buf(),
                                    topic: topic.to_string(),
                                    index: log.len() as u64 + 1,
                                    reason,
                                })?;
                            if log.is_empty() {
                                log.frame_id = frame;
                            }
                            log.push(&s);
                        }
                    }
                }
                _ => {}
            }
            Ok(())
        };
    while pos < end {
        if !read_record(&mut o.r, &mut h, &mut d).map_err(io)? {
            break;
        }
        pos += 8 + h.len() as u64 + d.len() as u64;
        let f = Fields::parse(&h).map_err(fmt)?;
        if f.op().map_err(fmt)? == OP_CHUNK {
            let comp = f.str("compression");
            let size = f.u32("size").map_err(fmt)? as usize;
            let body: &[u8] = match comp.as_str() {
                "none" => &d,
                "bz2" => {
                    plain.clear();
                    plain.reserve(size.min(RESERVE_MAX));
                    bzip2::read::BzDecoder::new(&d[..])
                        .read_to_end(&mut plain)
                        .map_err(|e| fmt(format!("bz2 chunk at byte {pos}: {e}")))?;
                    &plain
                }
                "lz4" => {
                    plain.clear();
                    plain.reserve(size.min(RESERVE_MAX));
                    lz4_flex::frame::FrameDecoder::new(&d[..])
                        .read_to_end(&mut plain)
                        .map_err(|e| fmt(format!("lz4 chunk at byte {pos}: {e}")))?;
                    &plain
                }
                other => {
                    return Err(fmt(format!(
                        "chunk compression {other:?} (known: none, bz2, lz4)"
                    )))
                }
            };
            if body.len() != size {
                return Err(fmt(format!(
                    "chunk at byte {pos}: {} bytes after decompression, header says {size}",
                    body.len()
                )));
            }
            for rec in records(body) {
                let (rh, rd) = rec.map_err(fmt)?;
                on_record(rh, rd, &mut wanted, &mut sink)?;
            }
        } else if f.op().map_err(fmt)? != OP_INDEX_DATA {
            on_record(&h, &d, &mut wanted, &mut sink)?;
        }
        if let Some((_, _, p)) = sink.as_mut() {
            p(pos, o.len);
        }
    }
    Ok(())
}

/// Reads the messages of `topic` into `log`.
///
/// # Errors
/// I/O, format and message errors naming the file.
pub fn read(path: &Path, topic: &str, log: &mut ImuLog, progress: Progress<'_>) -> Result<()> {
    let mut o = open(path)?;
    scan(path, &mut o, &mut |_, _| {}, Some((topic, log, progress)))
}

/// Chunk compression of [`write_bag`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Compression {
    /// Uncompressed chunks.
    None,
    /// bzip2 chunks.
    Bz2,
    /// LZ4 frame chunks (as roslz4 writes them).
    Lz4,
}

fn field(out: &mut Vec<u8>, name: &str, value: &[u8]) {
    out.extend_from_slice(&((name.len() + 1 + value.len()) as u32).to_le_bytes());
    out.extend_from_slice(name.as_bytes());
    out.push(b'=');
    out.extend_from_slice(value);
}

fn record(out: &mut Vec<u8>, header: &[u8], data: &[u8]) {
    out.extend_from_slice(&(header.len() as u32).to_le_bytes());
    out.extend_from_slice(header);
    out.extend_from_slice(&(data.len() as u32).to_le_bytes());
    out.extend_from_slice(data);
}

const IMU_MD5: &str = "6a62c6daae103f4ff57a132d6f95cec2";

fn connection_record(out: &mut Vec<u8>, topic: &str) {
    let mut h = Vec::new();
    field(&mut h, "op", &[OP_CONNECTION]);
    field(&mut h, "conn", &0u32.to_le_bytes());
    field(&mut h, "topic", topic.as_bytes());
    let mut d = Vec::new();
    field(&mut d, "topic", topic.as_bytes());
    field(&mut d, "type", b"sensor_msgs/Imu");
    field(&mut d, "md5sum", IMU_MD5.as_bytes());
    field(&mut d, "message_definition", b"Header header\n");
    record(out, &h, &d);
}

fn time_bytes(ns: i64) -> [u8; 8] {
    let mut b = [0u8; 8];
    b[..4].copy_from_slice(&((ns / 1_000_000_000) as u32).to_le_bytes());
    b[4..].copy_from_slice(&((ns % 1_000_000_000) as u32).to_le_bytes());
    b
}

/// Writes a ROS 1 bag (format 2.0, indexed) with one `sensor_msgs/Imu` topic, for tests
/// and benchmarks: chunks of about `chunk_bytes`, each starting with the connection,
/// index data after each chunk, and the connection and chunk infos in the index
/// section. Record time = header stamp.
///
/// # Errors
/// I/O errors.
pub fn write_bag(
    path: &Path,
    topic: &str,
    frame_id: &str,
    samples: impl IntoIterator<Item = ImuSample>,
    compression: Compression,
    chunk_bytes: usize,
) -> std::io::Result<()> {
    let mut w = BufWriter::with_capacity(1 << 20, File::create(path)?);
    w.write_all(MAGIC)?;
    let header_pos = MAGIC.len() as u64;
    let bag_header = |index_pos: u64, chunks: u32| {
        let mut h = Vec::new();
        field(&mut h, "op", &[OP_BAG_HEADER]);
        field(&mut h, "index_pos", &index_pos.to_le_bytes());
        field(&mut h, "conn_count", &1u32.to_le_bytes());
        field(&mut h, "chunk_count", &chunks.to_le_bytes());
        let pad = 4096 - 8 - h.len();
        let mut out = Vec::new();
        record(&mut out, &h, &vec![b' '; pad]);
        out
    };
    w.write_all(&bag_header(0, 0))?;
    let mut pos = header_pos + 4096;
    let mut chunk = Vec::with_capacity(chunk_bytes + 4096);
    let mut index: Vec<(i64, u32)> = Vec::new();
    let mut infos: Vec<(u64, i64, i64, u32)> = Vec::new();
    let mut msg = Vec::new();
    let mut rec_h = Vec::new();
    let flush = |w: &mut BufWriter<File>,
                 chunk: &mut Vec<u8>,
                 index: &mut Vec<(i64, u32)>,
                 pos: &mut u64,
                 infos: &mut Vec<(u64, i64, i64, u32)>|
     -> std::io::Result<()> {
        if index.is_empty() {
            return Ok(());
        }
        let size = chunk.len() as u32;
        let (name, body): (&[u8], Vec<u8>) = match compression {
            Compression::None => (b"none", chunk.clone()),
            Compression::Bz2 => {
                let mut e = bzip2::write::BzEncoder::new(Vec::new(), bzip2::Compression::fast());
                e.write_all(chunk)?;
                (b"bz2", e.finish()?)
            }
            Compression::Lz4 => {
                let mut e = lz4_flex::frame::FrameEncoder::new(Vec::new());
                e.write_all(chunk)?;
                (b"lz4", e.finish().map_err(std::io::Error::other)?)
            }
        };
        let mut h = Vec::new();
        field(&mut h, "op", &[OP_CHUNK]);
        field(&mut h, "compression", name);
        field(&mut h, "size", &size.to_le_bytes());
        let mut out = Vec::new();
        record(&mut out, &h, &body);
        let mut ih = Vec::new();
        field(&mut ih, "op", &[OP_INDEX_DATA]);
        field(&mut ih, "ver", &1u32.to_le_bytes());
        field(&mut ih, "conn", &0u32.to_le_bytes());
        field(&mut ih, "count", &(index.len() as u32).to_le_bytes());
        let mut id = Vec::with_capacity(12 * index.len());
        for (t, off) in index.iter() {
            id.extend_from_slice(&time_bytes(*t));
            id.extend_from_slice(&off.to_le_bytes());
        }
        record(&mut out, &ih, &id);
        infos.push((
            *pos,
            index[0].0,
            index[index.len() - 1].0,
            index.len() as u32,
        ));
        w.write_all(&out)?;
        *pos += out.len() as u64;
        chunk.clear();
        index.clear();
        Ok(())
    };
    for (seq, s) in samples.into_iter().enumerate() {
        if chunk.is_empty() {
            connection_record(&mut chunk, topic);
        }
        encode_ros1(&s, seq as u32, frame_id, &mut msg);
        rec_h.clear();
        field(&mut rec_h, "op", &[OP_MSG_DATA]);
        field(&mut rec_h, "conn", &0u32.to_le_bytes());
        field(&mut rec_h, "time", &time_bytes(s.stamp_ns));
        index.push((s.stamp_ns, chunk.len() as u32));
        record(&mut chunk, &rec_h, &msg);
        if chunk.len() >= chunk_bytes {
            flush(&mut w, &mut chunk, &mut index, &mut pos, &mut infos)?;
        }
    }
    flush(&mut w, &mut chunk, &mut index, &mut pos, &mut infos)?;
    let index_pos = pos;
    let mut out = Vec::new();
    connection_record(&mut out, topic);
    for (chunk_pos, start, end, count) in &infos {
        let mut h = Vec::new();
        field(&mut h, "op", &[OP_CHUNK_INFO]);
        field(&mut h, "ver", &1u32.to_le_bytes());
        field(&mut h, "chunk_pos", &chunk_pos.to_le_bytes());
        field(&mut h, "start_time", &time_bytes(*start));
        field(&mut h, "end_time", &time_bytes(*end));
        field(&mut h, "count", &1u32.to_le_bytes());
        let mut d = Vec::new();
        d.extend_from_slice(&0u32.to_le_bytes());
        d.extend_from_slice(&count.to_le_bytes());
        record(&mut out, &h, &d);
    }
    w.write_all(&out)?;
    let mut f = w.into_inner().map_err(|e| e.into_error())?;
    f.seek(SeekFrom::Start(header_pos))?;
    f.write_all(&bag_header(index_pos, infos.len() as u32))?;
    f.sync_all()
}
