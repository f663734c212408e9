//! Writing ROS1 bags v2.0 for the SLAM methods (Ultimate SLAM, PL-EVIO, ...), which take
//! `dvs_msgs/EventArray` on `/dvs/events`, `sensor_msgs/Imu` on `/dvs/imu` and
//! `sensor_msgs/Image` on `/dvs/image_raw`.
//!
//! Layout (wiki.ros.org/Bags/Format/2.0), as rosbag itself writes it: the magic; a bag
//! header record padded to 4096 bytes and rewritten at the end with the index position;
//! chunks (each followed by one index-data record per connection in it, offsets relative
//! to the uncompressed chunk); then the connection records and one chunk-info record per
//! chunk. Each connection record is also written inside the first chunk that uses it.
//! The file is built under a temporary name and renamed into place by
//! [`BagWriter::finish`]; a writer dropped before that leaves nothing behind.

use super::msgdefs::*;
use super::record::{op, push_field, push_record, ros_time_bytes};
use crate::error::Ctx;
use crate::{Format, FormatError};
use eventlab_core::atomic::TempPath;
use eventlab_core::{EventChunk, EventSource, SensorSize, TimeUnit};
use std::collections::BTreeMap;
use std::fs::File;
use std::io::{BufWriter, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

/// Chunk compression of a written bag.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum BagCompression {
    /// Uncompressed (readable by every ROS1 tool; the default).
    #[default]
    None,
    /// LZ4 frame (roslz4).
    Lz4,
    /// bzip2.
    Bz2,
}

/// Writer settings.
#[derive(Debug, Clone, Copy)]
pub struct BagWriterOptions {
    /// Uncompressed bytes per chunk before it is flushed (rosbag's default: 768 KiB).
    pub chunk_threshold: usize,
    /// Chunk compression.
    pub compression: BagCompression,
}

impl Default for BagWriterOptions {
    fn default() -> Self {
        Self {
            chunk_threshold: 768 * 1024,
            compression: BagCompression::None,
        }
    }
}

/// The message types the writer produces.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RosMessageKind {
    /// `dvs_msgs/EventArray`.
    EventArray,
    /// `sensor_msgs/Imu`.
    Imu,
    /// `sensor_msgs/Image` (written as `mono8`).
    ImageMono8,
}

impl RosMessageKind {
    fn type_md5_def(self) -> (&'static str, &'static str, &'static str) {
        match self {
            RosMessageKind::EventArray => (EVENT_ARRAY_TYPE, EVENT_ARRAY_MD5, EVENT_ARRAY_DEF),
            RosMessageKind::Imu => (IMU_TYPE, IMU_MD5, IMU_DEF),
            RosMessageKind::ImageMono8 => (IMAGE_TYPE, IMAGE_MD5, IMAGE_DEF),
        }
    }
}

/// A topic added to a [`BagWriter`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct BagTopic {
    id: u32,
    kind: RosMessageKind,
}

/// One IMU sample for `sensor_msgs/Imu`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ImuSample {
    /// Time stamp, ns.
    pub stamp_ns: i64,
    /// Orientation quaternion (x, y, z, w); `None` writes the ROS "no orientation"
    /// convention (`orientation_covariance[0] = -1`).
    pub orientation: Option<[f64; 4]>,
    /// Angular velocity (rad/s), x y z.
    pub angular_velocity: [f64; 3],
    /// Linear acceleration (m/s²), x y z.
    pub linear_acceleration: [f64; 3],
}

/// What a finished bag holds.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct BagSummary {
    /// Messages written.
    pub messages: u64,
    /// Chunks written.
    pub chunks: u64,
    /// Events written in EventArray messages.
    pub events: u64,
    /// File size in bytes.
    pub bytes: u64,
}

struct ConnectionInfo {
    topic: String,
    kind: RosMessageKind,
    frame_id: String,
    seq: u32,
    in_file: bool,
}

struct ChunkInfo {
    pos: u64,
    start: i64,
    end: i64,
    counts: BTreeMap<u32, u32>,
}

/// Writes a ROS1 bag v2.0; see the module docs.
pub struct BagWriter {
    dest: PathBuf,
    tmp: TempPath,
    out: BufWriter<File>,
    ctx: Ctx,
    opts: BagWriterOptions,
    pos: u64,
    connections: Vec<ConnectionInfo>,
    chunk: Vec<u8>,
    chunk_times: Option<(i64, i64)>,
    chunk_index: BTreeMap<u32, Vec<(i64, u32)>>,
    chunk_infos: Vec<ChunkInfo>,
    message: Vec<u8>,
    messages: u64,
    events: u64,
}

const BAG_HEADER_LEN: usize = 4096;

impl BagWriter {
    /// Starts a bag that [`BagWriter::finish`] will publish at `path`.
    pub fn create(path: &Path, opts: BagWriterOptions) -> Result<Self, FormatError> {
        let ctx = Ctx::new(path, Format::RosBag);
        let tmp = TempPath::beside(path).map_err(|e| FormatError::Io {
            path: path.to_path_buf(),
            source: e.source,
        })?;
        let file = File::create(tmp.path()).map_err(|e| ctx.io(e))?;
        let mut w = Self {
            dest: path.to_path_buf(),
            tmp,
            out: BufWriter::with_capacity(1 << 20, file),
            ctx,
            opts,
            pos: 0,
            connections: Vec::new(),
            chunk: Vec::new(),
            chunk_times: None,
            chunk_index: BTreeMap::new(),
            chunk_infos: Vec::new(),
            message: Vec::new(),
            messages: 0,
            events: 0,
        };
        w.emit(super::record::MAGIC)?;
        let header = w.bag_header(0, 0, 0);
        w.emit(&header)?;
        Ok(w)
    }

    fn bag_header(&self, index_pos: u64, conn_count: u32, chunk_count: u32) -> Vec<u8> {
        let mut h = Vec::new();
        push_field(&mut h, "op", &[op::BAG_HEADER]);
        push_field(&mut h, "index_pos", &index_pos.to_le_bytes());
        push_field(&mut h, "conn_count", &conn_count.to_le_bytes());
        push_field(&mut h, "chunk_count", &chunk_count.to_le_bytes());
        let padding = BAG_HEADER_LEN - 8 - h.len();
        let mut rec = Vec::with_capacity(BAG_HEADER_LEN);
        push_record(&mut rec, &h, &vec![b' '; padding]);
        rec
    }

    fn emit(&mut self, bytes: &[u8]) -> Result<(), FormatError> {
        self.out.write_all(bytes).map_err(|e| self.ctx.io(e))?;
        self.pos += bytes.len() as u64;
        Ok(())
    }

    fn invalid(&self, problem: impl Into<String>) -> FormatError {
        FormatError::InvalidArgument {
            path: self.dest.clone(),
            problem: problem.into(),
        }
    }

    /// Adds a topic; `frame_id` goes into every message header.
    pub fn add_topic(
        &mut self,
        topic: &str,
        kind: RosMessageKind,
        frame_id: &str,
    ) -> Result<BagTopic, FormatError> {
        if topic.is_empty() || self.connections.iter().any(|c| c.topic == topic) {
            return Err(self.invalid(format!("topic {topic:?} is empty or already added")));
        }
        let id = self.connections.len() as u32;
        self.connections.push(ConnectionInfo {
            topic: topic.to_string(),
            kind,
            frame_id: frame_id.to_string(),
            seq: 0,
            in_file: false,
        });
        Ok(BagTopic { id, kind })
    }

    fn connection_record(&self, id: u32) -> Vec<u8> {
        let c = &self.connections[id as usize];
        let (ty, md5, def) = c.kind.type_md5_def();
        let mut h = Vec::new();
        push_field(&mut h, "op", &[op::CONNECTION]);
        push_field(&mut h, "conn", &id.to_le_bytes());
        push_field(&mut h, "topic", c.topic.as_bytes());
        let mut d = Vec::new();
        push_field(&mut d, "topic", c.topic.as_bytes());
        push_field(&mut d, "type", ty.as_bytes());
        push_field(&mut d, "md5sum", md5.as_bytes());
        push_field(&mut d, "message_definition", def.as_bytes());
        let mut rec = Vec::new();
        push_record(&mut rec, &h, &d);
        rec
    }

    /// Starts a message: writes the `std_msgs/Header` into the scratch buffer.
    fn begin(
        &mut self,
        topic: BagTopic,
        kind: RosMessageKind,
        stamp_ns: i64,
    ) -> Result<(), FormatError> {
        if topic.kind != kind || topic.id as usize >= self.connections.len() {
            return Err(self.invalid(format!(
                "topic handle is for {:?}, not {kind:?}",
                topic.kind
            )));
        }
        if stamp_ns < 0 || stamp_ns / 1_000_000_000 > i64::from(u32::MAX) {
            return Err(self.invalid(format!("time stamp {stamp_ns} ns does not fit a ROS time")));
        }
        let c = &mut self.connections[topic.id as usize];
        self.message.clear();
        self.message.extend_from_slice(&c.seq.to_le_bytes());
        c.seq = c.seq.wrapping_add(1);
        self.message.extend_from_slice(&ros_time_bytes(stamp_ns));
        self.message
            .extend_from_slice(&(c.frame_id.len() as u32).to_le_bytes());
        self.message.extend_from_slice(c.frame_id.as_bytes());
        Ok(())
    }

    /// Appends the scratch message as a message-data record of `topic` at `time_ns`.
    fn commit(&mut self, topic: BagTopic, time_ns: i64) -> Result<(), FormatError> {
        if !self.connections[topic.id as usize].in_file {
            let rec = self.connection_record(topic.id);
            self.chunk.extend_from_slice(&rec);
            self.connections[topic.id as usize].in_file = true;
        }
        let offset = u32::try_from(self.chunk.len())
            .map_err(|_| self.invalid("chunk exceeds 4 GiB: lower chunk_threshold"))?;
        let mut h = Vec::with_capacity(40);
        push_field(&mut h, "op", &[op::MESSAGE_DATA]);
        push_field(&mut h, "conn", &topic.id.to_le_bytes());
        push_field(&mut h, "time", &ros_time_bytes(time_ns));
        let msg = std::mem::take(&mut self.message);
        push_record(&mut self.chunk, &h, &msg);
        self.message = msg;
        self.chunk_index
            .entry(topic.id)
            .or_default()
            .push((time_ns, offset));
        self.chunk_times = Some(match self.chunk_times {
            None => (time_ns, time_ns),
            Some((a, b)) => (a.min(time_ns), b.max(time_ns)),
        });
        self.messages += 1;
        if self.chunk.len() >= self.opts.chunk_threshold {
            self.flush_chunk()?;
        }
        Ok(())
    }

    /// Writes one `dvs_msgs/EventArray` holding `events` (timestamps in `unit`); the
    /// header stamp and record time are the last event's time (as the DVS driver does).
    pub fn write_event_array(
        &mut self,
        topic: BagTopic,
        sensor: SensorSize,
        events: &EventChunk,
        unit: TimeUnit,
    ) -> Result<(), FormatError> {
        if events.is_empty() || !events.is_consistent() {
            return Err(
                self.invalid("an EventArray needs at least one event and equal-length columns")
            );
        }
        let last = unit.convert(events.t[events.len() - 1], TimeUnit::Ns);
        self.begin(topic, RosMessageKind::EventArray, last)?;
        self.message
            .extend_from_slice(&u32::from(sensor.height).to_le_bytes());
        self.message
            .extend_from_slice(&u32::from(sensor.width).to_le_bytes());
        self.message
            .extend_from_slice(&(events.len() as u32).to_le_bytes());
        self.message.reserve(events.len() * 13);
        for i in 0..events.len() {
            let t = unit.convert(events.t[i], TimeUnit::Ns);
            if t < 0 || t / 1_000_000_000 > i64::from(u32::MAX) {
                return Err(self.invalid(format!("event time {t} ns does not fit a ROS time")));
            }
            self.message.extend_from_slice(&events.x[i].to_le_bytes());
            self.message.extend_from_slice(&events.y[i].to_le_bytes());
            self.message.extend_from_slice(&ros_time_bytes(t));
            self.message.push(u8::from(events.p[i] != 0));
        }
        self.events += events.len() as u64;
        self.commit(topic, last)
    }

    /// Writes one `sensor_msgs/Imu`.
    pub fn write_imu(&mut self, topic: BagTopic, sample: &ImuSample) -> Result<(), FormatError> {
        self.begin(topic, RosMessageKind::Imu, sample.stamp_ns)?;
        let mut f = |v: f64| self.message.extend_from_slice(&v.to_le_bytes());
        let (q, q_cov0) = match sample.orientation {
            Some(q) => (q, 0.0),
            None => ([0.0, 0.0, 0.0, 1.0], -1.0),
        };
        q.iter().for_each(|&v| f(v));
        f(q_cov0);
        (0..8).for_each(|_| f(0.0));
        sample.angular_velocity.iter().for_each(|&v| f(v));
        (0..9).for_each(|_| f(0.0));
        sample.linear_acceleration.iter().for_each(|&v| f(v));
        (0..9).for_each(|_| f(0.0));
        self.commit(topic, sample.stamp_ns)
    }

    /// Writes one `sensor_msgs/Image` with encoding `mono8` (`pixels` row-major).
    pub fn write_image_mono8(
        &mut self,
        topic: BagTopic,
        stamp_ns: i64,
        width: u32,
        height: u32,
        pixels: &[u8],
    ) -> Result<(), FormatError> {
        if pixels.len() as u64 != u64::from(width) * u64::from(height) {
            return Err(self.invalid(format!(
                "{} pixels given for a {width}x{height} image",
                pixels.len()
            )));
        }
        self.begin(topic, RosMessageKind::ImageMono8, stamp_ns)?;
        let m = &mut self.message;
        m.extend_from_slice(&height.to_le_bytes());
        m.extend_from_slice(&width.to_le_bytes());
        m.extend_from_slice(&5u32.to_le_bytes());
        m.extend_from_slice(b"mono8");
        m.push(0);
        m.extend_from_slice(&width.to_le_bytes());
        m.extend_from_slice(&(pixels.len() as u32).to_le_bytes());
        m.extend_from_slice(pixels);
        self.commit(topic, stamp_ns)
    }

    fn flush_chunk(&mut self) -> Result<(), FormatError> {
        let Some((start, end)) = self.chunk_times.take() else {
            return Ok(());
        };
        let chunk_pos = self.pos;
        let (name, data): (&str, Vec<u8>) = match self.opts.compression {
            BagCompression::None => ("none", std::mem::take(&mut self.chunk)),
            BagCompression::Lz4 => {
                let mut enc = lz4_flex::frame::FrameEncoder::new(Vec::new());
                enc.write_all(&self.chunk).map_err(|e| self.ctx.io(e))?;
                (
                    "lz4",
                    enc.finish()
                        .map_err(|e| self.ctx.io(std::io::Error::other(e)))?,
                )
            }
            BagCompression::Bz2 => {
                let mut enc = bzip2::write::BzEncoder::new(Vec::new(), bzip2::Compression::best());
                enc.write_all(&self.chunk).map_err(|e| self.ctx.io(e))?;
                ("bz2", enc.finish().map_err(|e| self.ctx.io(e))?)
            }
        };
        let size = if self.opts.compression == BagCompression::None {
            data.len()
        } else {
            self.chunk.len()
        };
        let mut h = Vec::new();
        push_field(&mut h, "op", &[op::CHUNK]);
        push_field(&mut h, "compression", name.as_bytes());
        push_field(&mut h, "size", &(size as u32).to_le_bytes());
        let mut rec = Vec::with_capacity(data.len() + h.len() + 8);
        push_record(&mut rec, &h, &data);
        self.emit(&rec)?;
        let mut counts = BTreeMap::new();
        for (conn, entries) in std::mem::take(&mut self.chunk_index) {
            let mut h = Vec::new();
            push_field(&mut h, "op", &[op::INDEX_DATA]);
            push_field(&mut h, "ver", &1u32.to_le_bytes());
            push_field(&mut h, "conn", &conn.to_le_bytes());
            push_field(&mut h, "count", &(entries.len() as u32).to_le_bytes());
            let mut d = Vec::with_capacity(entries.len() * 12);
            for (t, off) in &entries {
                d.extend_from_slice(&ros_time_bytes(*t));
                d.extend_from_slice(&off.to_le_bytes());
            }
            let mut rec = Vec::new();
            push_record(&mut rec, &h, &d);
            self.emit(&rec)?;
            counts.insert(conn, entries.len() as u32);
        }
        self.chunk_infos.push(ChunkInfo {
            pos: chunk_pos,
            start,
            end,
            counts,
        });
        self.chunk.clear();
        Ok(())
    }

    /// Flushes the last chunk, writes the index and publishes the bag at its path.
    pub fn finish(mut self) -> Result<BagSummary, FormatError> {
        self.flush_chunk()?;
        let index_pos = self.pos;
        for id in 0..self.connections.len() as u32 {
            let rec = self.connection_record(id);
            self.emit(&rec)?;
        }
        for i in 0..self.chunk_infos.len() {
            let c = &self.chunk_infos[i];
            let mut h = Vec::new();
            push_field(&mut h, "op", &[op::CHUNK_INFO]);
            push_field(&mut h, "ver", &1u32.to_le_bytes());
            push_field(&mut h, "chunk_pos", &c.pos.to_le_bytes());
            push_field(&mut h, "start_time", &ros_time_bytes(c.start));
            push_field(&mut h, "end_time", &ros_time_bytes(c.end));
            push_field(&mut h, "count", &(c.counts.len() as u32).to_le_bytes());
            let mut d = Vec::new();
            for (conn, n) in &c.counts {
                d.extend_from_slice(&conn.to_le_bytes());
                d.extend_from_slice(&n.to_le_bytes());
            }
            let mut rec = Vec::new();
            push_record(&mut rec, &h, &d);
            self.emit(&rec)?;
        }
        let header = self.bag_header(
            index_pos,
            self.connections.len() as u32,
            self.chunk_infos.len() as u32,
        );
        let bytes = self.pos;
        let io = |e| FormatError::Io {
            path: self.dest.clone(),
            source: e,
        };
        self.out
            .seek(SeekFrom::Start(super::record::MAGIC.len() as u64))
            .map_err(io)?;
        self.out.write_all(&header).map_err(io)?;
        self.out.flush().map_err(io)?;
        let summary = BagSummary {
            messages: self.messages,
            chunks: self.chunk_infos.len() as u64,
            events: self.events,
            bytes,
        };
        drop(self.out);
        self.tmp.persist().map_err(|e| FormatError::Io {
            path: self.dest.clone(),
            source: e.source,
        })?;
        Ok(summary)
    }
}

/// How [`write_events_bag`] groups events into `EventArray` messages.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EventBatching {
    /// At most this many events per message.
    Count(usize),
    /// One message per time slice of this many nanoseconds (slices aligned to the first
    /// event's time; empty slices produce no message).
    SliceNs(i64),
}

/// Settings of [`write_events_bag`].
#[derive(Debug, Clone)]
pub struct EventBagOptions {
    /// Topic name (default `/dvs/events`, what the SLAM methods subscribe to).
    pub topic: String,
    /// `header.frame_id` (default empty).
    pub frame_id: String,
    /// Message batching (default: one message per 1 ms, like the DVS driver's default rate).
    pub batching: EventBatching,
    /// Sensor size written into each message; required if the source does not know it.
    pub sensor: Option<SensorSize>,
    /// Writer settings.
    pub writer: BagWriterOptions,
}

impl Default for EventBagOptions {
    fn default() -> Self {
        Self {
            topic: "/dvs/events".into(),
            frame_id: String::new(),
            batching: EventBatching::SliceNs(1_000_000),
            sensor: None,
            writer: BagWriterOptions::default(),
        }
    }
}

/// Writes every event of `source` as `dvs_msgs/EventArray` messages into a new bag at
/// `path` (atomically). A source error becomes [`FormatError::Source`]; nothing is left at
/// `path` when anything fails.
pub fn write_events_bag<S: EventSource + ?Sized>(
    source: &mut S,
    path: &Path,
    opts: &EventBagOptions,
) -> Result<BagSummary, FormatError> {
    let invalid = |problem: String| FormatError::InvalidArgument {
        path: path.to_path_buf(),
        problem,
    };
    let Some(sensor) = opts.sensor.or(source.info().sensor) else {
        return Err(invalid(
            "the event source has no sensor size; set EventBagOptions::sensor".into(),
        ));
    };
    let unit = source.info().time_unit;
    match opts.batching {
        EventBatching::Count(0) => {
            return Err(invalid("EventBatching::Count needs at least 1".into()))
        }
        EventBatching::SliceNs(s) if s <= 0 => {
            return Err(invalid("EventBatching::SliceNs needs > 0".into()))
        }
        _ => {}
    }
    let mut writer = BagWriter::create(path, opts.writer)?;
    let topic = writer.add_topic(&opts.topic, RosMessageKind::EventArray, &opts.frame_id)?;
    let mut batch = EventChunk::default();
    let mut buf = EventChunk::default();
    let mut slice_end: Option<i64> = None;
    let source_err = |e: S::Error| FormatError::Source {
        path: path.to_path_buf(),
        source: Box::new(e),
    };
    while source.next_chunk(&mut buf, 65_536).map_err(source_err)? {
        for i in 0..buf.len() {
            let t_ns = unit.convert(buf.t[i], TimeUnit::Ns);
            let full = match opts.batching {
                EventBatching::Count(n) => batch.len() >= n,
                EventBatching::SliceNs(width) => {
                    let end = *slice_end.get_or_insert(t_ns + width);
                    if t_ns >= end {
                        let skipped = (t_ns - end) / width + 1;
                        slice_end = Some(end + skipped * width);
                        true
                    } else {
                        false
                    }
                }
            };
            if full && !batch.is_empty() {
                writer.write_event_array(topic, sensor, &batch, unit)?;
                batch.clear();
            }
            batch.push(buf.t[i], buf.x[i], buf.y[i], buf.p[i]);
        }
    }
    if !batch.is_empty() {
        writer.write_event_array(topic, sensor, &batch, unit)?;
    }
    writer.finish()
}
