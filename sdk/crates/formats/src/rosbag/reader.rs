//! Streaming events from one topic of a ROS1 bag v2.0.
//!
//! Reads the index, selects the connections of one topic, then walks only the chunks that
//! hold them, in file order, decompressing one chunk at a time and decoding one message at a
//! time. Timestamps are nanoseconds: ROS time for `dvs_msgs/EventArray`; for
//! `event_camera_msgs/EventPacket` the sensor clock (EVT 3.0 µs × 1000, or `mono`'s
//! `time_base + dt`), as event_camera_codecs reports it.

use super::chunk::read_chunk;
use super::index::{BagConnection, BagIndex};
use super::messages::{EventMessageType, MessageDecoder};
use super::record::{op, slice_record};
use crate::check::{EventCheck, Pending};
use crate::error::Ctx;
use crate::{Format, FormatError, OpenOptions};
use eventlab_core::{EventChunk, EventSource, StreamInfo, TimeUnit};
use std::fs::File;
use std::path::Path;

/// Streams the events of one topic of a bag. `t` is in nanoseconds.
pub struct BagEventReader {
    file: File,
    check: EventCheck,
    info: StreamInfo,
    connection_ids: Vec<u32>,
    topic: String,
    kind: EventMessageType,
    chunks: Vec<u64>,
    next_chunk: usize,
    chunk: Vec<u8>,
    chunk_pos: u64,
    cursor: usize,
    decoder: MessageDecoder,
    pending: Pending,
    sensor_fixed: bool,
    messages: u64,
    first_stamp: Option<i64>,
}

impl BagEventReader {
    /// Opens `path` and selects `opts.topic`, or the first connection whose type is a
    /// supported event message.
    pub fn open(path: &Path, opts: &OpenOptions) -> Result<Self, FormatError> {
        let ctx = Ctx::new(path, Format::RosBag);
        let mut file = File::open(path).map_err(|e| ctx.io(e))?;
        let index = BagIndex::read(&mut file, &ctx)?;
        let listing = || -> String {
            if index.connections.is_empty() {
                return "(none)".into();
            }
            let v: Vec<String> = index
                .connections
                .values()
                .map(|c| format!("{} ({})", c.topic, c.msg_type))
                .collect();
            v.join(", ")
        };
        let chosen: Vec<&BagConnection> = match &opts.topic {
            Some(t) => index
                .connections
                .values()
                .filter(|c| &c.topic == t)
                .collect(),
            None => index
                .connections
                .values()
                .find(|c| EventMessageType::from_type_name(&c.msg_type).is_some())
                .map(|first| {
                    index
                        .connections
                        .values()
                        .filter(|c| c.topic == first.topic)
                        .collect()
                })
                .unwrap_or_default(),
        };
        let Some(first) = chosen.first() else {
            let wanted = match &opts.topic {
                Some(t) => format!("no topic named {t:?}"),
                None => {
                    "no topic of type dvs_msgs/EventArray or event_camera_msgs/EventPacket".into()
                }
            };
            return Err(FormatError::TopicNotFound {
                path: path.to_path_buf(),
                wanted,
                available: listing(),
            });
        };
        let Some(kind) = EventMessageType::from_type_name(&first.msg_type) else {
            return Err(ctx.unsupported(format!(
                "topic {} has type {}, not an event message (dvs_msgs/EventArray or \
                 event_camera_msgs/EventPacket); topics: {}",
                first.topic,
                first.msg_type,
                listing()
            )));
        };
        let topic = first.topic.clone();
        let connection_ids: Vec<u32> = chosen.iter().map(|c| c.id).collect();
        let chunks = index
            .chunks
            .iter()
            .filter(|c| {
                c.connections
                    .as_ref()
                    .is_none_or(|ids| ids.iter().any(|i| connection_ids.contains(i)))
            })
            .map(|c| c.pos)
            .collect();
        let mut reader = Self {
            file,
            check: EventCheck::new(ctx, opts.time_order, TimeUnit::Ns, opts.sensor),
            info: StreamInfo {
                time_unit: TimeUnit::Ns,
                sensor: opts.sensor,
                n_events: None,
                t_range: None,
            },
            connection_ids,
            topic,
            kind,
            chunks,
            next_chunk: 0,
            chunk: Vec::new(),
            chunk_pos: 0,
            cursor: 0,
            decoder: MessageDecoder::default(),
            pending: Pending::default(),
            sensor_fixed: opts.sensor.is_some(),
            messages: 0,
            first_stamp: None,
        };
        // Decode the first message now so that info() knows the sensor size.
        reader.next_message()?;
        Ok(reader)
    }

    /// The topic being read.
    pub fn topic(&self) -> &str {
        &self.topic
    }
    /// The message type being decoded.
    pub fn message_type(&self) -> EventMessageType {
        self.kind
    }
    /// `header.stamp` (ROS time, ns) of the first message of the topic. For EventPacket
    /// topics, whose events carry the sensor clock, ROS time of an event is about
    /// `stamp + (t - t_first_event)`.
    pub fn first_message_stamp_ns(&self) -> Option<i64> {
        self.first_stamp
    }
    /// Messages decoded so far.
    pub fn messages_read(&self) -> u64 {
        self.messages
    }

    /// Decodes the next message of the selected connections into the queue.
    /// Returns `false` at the end of the bag.
    fn next_message(&mut self) -> Result<bool, FormatError> {
        loop {
            while self.cursor < self.chunk.len() {
                let (rec, after) =
                    slice_record(&self.chunk, self.cursor).map_err(|(at, why)| {
                        self.check.ctx.corrupt(
                            self.chunk_pos,
                            format!("byte {at} of the decompressed chunk: {why}"),
                        )
                    })?;
                let start = rec.start;
                self.cursor = after;
                if rec.fields.op() != Some(op::MESSAGE_DATA) {
                    continue;
                }
                let conn = rec.fields.u32("conn").unwrap_or(u32::MAX);
                if !self.connection_ids.contains(&conn) {
                    self.check.stats.skipped_records += 1;
                    continue;
                }
                let chunk_pos = self.chunk_pos;
                let locate = move |p: usize| {
                    format!(
                        "message record at byte {start} of the decompressed chunk at {chunk_pos}, \
                         message byte {p}"
                    )
                };
                self.pending.reset();
                let meta = self.decoder.decode(
                    self.kind,
                    rec.data,
                    chunk_pos,
                    &locate,
                    &mut self.check,
                    &mut self.pending.buf,
                )?;
                self.messages += 1;
                self.first_stamp.get_or_insert(meta.stamp);
                if !self.sensor_fixed {
                    if let Some(s) = meta.sensor {
                        self.info.sensor = Some(s);
                        self.check.set_sensor(Some(s));
                        self.sensor_fixed = true;
                    }
                }
                return Ok(true);
            }
            let Some(&pos) = self.chunks.get(self.next_chunk) else {
                self.chunk.clear();
                self.cursor = 0;
                return Ok(false);
            };
            self.next_chunk += 1;
            self.chunk = read_chunk(&mut self.file, pos, &self.check.ctx)?;
            self.chunk_pos = pos;
            self.cursor = 0;
        }
    }
}

impl EventSource for BagEventReader {
    type Error = FormatError;
    fn info(&self) -> &StreamInfo {
        &self.info
    }
    fn next_chunk(&mut self, out: &mut EventChunk, max: usize) -> Result<bool, FormatError> {
        out.clear();
        let max = max.max(1);
        while out.len() < max {
            if self.pending.remaining() == 0 && !self.next_message()? {
                break;
            }
            self.pending.drain_into(out, max);
        }
        Ok(!out.is_empty())
    }
}

crate::check::impl_format_reader!(BagEventReader);
