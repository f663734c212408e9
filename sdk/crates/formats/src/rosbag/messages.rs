//! Decoding the event messages of ROS1 (little-endian ROS serialization).
//!
//! - `dvs_msgs/EventArray`: `Header header, uint32 height, uint32 width, Event[] events`
//!   with `Event = uint16 x, uint16 y, time ts, bool polarity` (13 bytes each).
//! - `event_camera_msgs/EventPacket`: `Header header, uint32 height, uint32 width,
//!   uint64 seq, uint64 time_base, string encoding, bool is_bigendian, uint8[] events`.
//!   `evt3` payloads are slices of one EVT 3.0 stream (sensor clock, µs → ns here);
//!   `mono` payloads are 64-bit words: bit 63 polarity, 62..48 y, 47..32 x, 31..0 dt in ns
//!   after `time_base` (event_camera_msgs README).

use super::super::prophesee::evt3::Evt3Decoder;
use crate::check::EventCheck;
use crate::FormatError;
use eventlab_core::{EventChunk, SensorSize};

/// The event message types this crate decodes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EventMessageType {
    /// `dvs_msgs/EventArray`.
    DvsEventArray,
    /// `event_camera_msgs/EventPacket`.
    EventPacket,
}

impl EventMessageType {
    /// Recognises a connection's `type` (ROS1 `pkg/Msg`, also the ROS2-style `pkg/msg/Msg`).
    pub fn from_type_name(name: &str) -> Option<Self> {
        match name {
            "dvs_msgs/EventArray" | "dvs_msgs/msg/EventArray" => Some(Self::DvsEventArray),
            "event_camera_msgs/EventPacket" | "event_camera_msgs/msg/EventPacket" => {
                Some(Self::EventPacket)
            }
            _ => None,
        }
    }
}

/// A read position in one serialized message; errors carry the position.
pub(crate) struct Cursor<'a> {
    buf: &'a [u8],
    pub pos: usize,
}

impl<'a> Cursor<'a> {
    pub fn new(buf: &'a [u8]) -> Self {
        Self { buf, pos: 0 }
    }
    pub fn bytes(&mut self, n: usize, what: &str) -> Result<&'a [u8], (usize, String)> {
        let end = self
            .pos
            .checked_add(n)
            .filter(|&e| e <= self.buf.len())
            .ok_or_else(|| {
                (
                    self.pos,
                    format!(
                        "{what} needs {n} bytes, the message has {} left",
                        self.buf.len() - self.pos
                    ),
                )
            })?;
        let s = &self.buf[self.pos..end];
        self.pos = end;
        Ok(s)
    }
    pub fn u32(&mut self, what: &str) -> Result<u32, (usize, String)> {
        let b = self.bytes(4, what)?;
        Ok(u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
    }
    pub fn u64(&mut self, what: &str) -> Result<u64, (usize, String)> {
        let b = self.bytes(8, what)?;
        Ok(u64::from_le_bytes(b.try_into().unwrap_or([0; 8])))
    }
    pub fn u8(&mut self, what: &str) -> Result<u8, (usize, String)> {
        Ok(self.bytes(1, what)?[0])
    }
    pub fn string(&mut self, what: &str) -> Result<&'a [u8], (usize, String)> {
        let n = self.u32(what)? as usize;
        self.bytes(n, what)
    }
    /// Skips a `std_msgs/Header` and returns its stamp in ns.
    pub fn header(&mut self) -> Result<i64, (usize, String)> {
        self.u32("header.seq")?;
        let stamp = self.bytes(8, "header.stamp")?;
        self.string("header.frame_id")?;
        Ok(super::record::ros_time_ns(stamp))
    }
}

fn sensor_of(width: u32, height: u32) -> Option<SensorSize> {
    let (w, h) = (u16::try_from(width).ok()?, u16::try_from(height).ok()?);
    (w > 0 && h > 0).then_some(SensorSize::new(w, h))
}

/// Moves an error raised with an offset inside an EVT 3.0 payload to the chunk's file
/// offset, naming the position inside the message in the text.
fn relocate(
    e: FormatError,
    chunk_offset: u64,
    payload_at: usize,
    locate: &dyn Fn(usize) -> String,
) -> FormatError {
    match e {
        FormatError::Corrupt {
            path,
            format,
            offset,
            problem,
        } => FormatError::Corrupt {
            path,
            format,
            offset: chunk_offset,
            problem: format!("{}: {problem}", locate(payload_at + offset as usize)),
        },
        FormatError::BackwardsTime {
            path,
            format,
            index,
            previous,
            t,
            unit,
            ..
        } => FormatError::BackwardsTime {
            path,
            format,
            offset: chunk_offset,
            index,
            previous,
            t,
            unit,
        },
        FormatError::OutsideSensor {
            path,
            format,
            index,
            x,
            y,
            width,
            height,
            ..
        } => FormatError::OutsideSensor {
            path,
            format,
            offset: chunk_offset,
            index,
            x,
            y,
            width,
            height,
        },
        other => other,
    }
}

/// Per-topic decoding state (the EVT 3.0 decoder lives across messages).
#[derive(Debug, Default)]
pub(crate) struct MessageDecoder {
    evt3: Evt3Decoder,
}

/// What one message said besides its events.
pub(crate) struct MessageMeta {
    pub sensor: Option<SensorSize>,
    /// `header.stamp` in ns.
    pub stamp: i64,
}

impl MessageDecoder {
    /// Decodes one message into `out`. `offset` is the file offset reported for its
    /// events (the chunk's), `locate` renders an in-message position for errors.
    pub fn decode(
        &mut self,
        kind: EventMessageType,
        msg: &[u8],
        offset: u64,
        locate: &dyn Fn(usize) -> String,
        check: &mut EventCheck,
        out: &mut EventChunk,
    ) -> Result<MessageMeta, FormatError> {
        let ctx = check.ctx.clone();
        let bad =
            |(at, why): (usize, String)| ctx.corrupt(offset, format!("{}: {why}", locate(at)));
        let mut c = Cursor::new(msg);
        match kind {
            EventMessageType::DvsEventArray => {
                let parsed = (|| {
                    let stamp = c.header()?;
                    let height = c.u32("height")?;
                    let width = c.u32("width")?;
                    let n = c.u32("events length")? as usize;
                    let at = c.pos;
                    let body = c.bytes(n.saturating_mul(13), "events")?;
                    Ok((stamp, width, height, at, body))
                })();
                let (stamp, width, height, at, body) = parsed.map_err(bad)?;
                if c.pos != msg.len() {
                    return Err(bad((
                        c.pos,
                        format!("{} bytes after the events array", msg.len() - c.pos),
                    )));
                }
                let sensor = sensor_of(width, height);
                for e in body.chunks_exact(13) {
                    let x = u16::from_le_bytes([e[0], e[1]]);
                    let y = u16::from_le_bytes([e[2], e[3]]);
                    let t = super::record::ros_time_ns(&e[4..12]);
                    if e[12] > 1 {
                        let i = (e.as_ptr() as usize - body.as_ptr() as usize) + at + 12;
                        return Err(bad((i, format!("polarity byte {} is not a bool", e[12]))));
                    }
                    check.accept(out, t, x, y, e[12], offset)?;
                }
                Ok(MessageMeta { sensor, stamp })
            }
            EventMessageType::EventPacket => {
                let parsed = (|| {
                    let stamp = c.header()?;
                    let height = c.u32("height")?;
                    let width = c.u32("width")?;
                    c.u64("seq")?;
                    let time_base = c.u64("time_base")?;
                    let encoding = c.string("encoding")?;
                    let big_endian = c.u8("is_bigendian")? != 0;
                    let payload = c.string("events")?;
                    Ok((
                        stamp, width, height, time_base, encoding, big_endian, payload,
                    ))
                })();
                let (stamp, width, height, time_base, encoding, big_endian, payload) =
                    parsed.map_err(bad)?;
                let sensor = sensor_of(width, height);
                match encoding {
                    b"evt3" => {
                        if payload.len() % 2 != 0 {
                            return Err(bad((
                                c.pos,
                                "evt3 payload has an odd number of bytes".into(),
                            )));
                        }
                        // Offsets inside the payload are reported relative to the message.
                        let payload_at = c.pos - payload.len();
                        self.evt3
                            .decode(payload, 0, 1000, big_endian, check, out)
                            .map_err(|e| relocate(e, offset, payload_at, locate))?;
                    }
                    b"mono" => {
                        if payload.len() % 8 != 0 {
                            return Err(bad((
                                c.pos,
                                "mono payload is not a multiple of 8 bytes".into(),
                            )));
                        }
                        let base = i64::try_from(time_base).map_err(|_| {
                            bad((c.pos, format!("time_base {time_base} exceeds i64")))
                        })?;
                        for w in payload.chunks_exact(8) {
                            let a: [u8; 8] = w.try_into().unwrap_or([0; 8]);
                            let v = if big_endian {
                                u64::from_be_bytes(a)
                            } else {
                                u64::from_le_bytes(a)
                            };
                            let p = (v >> 63) as u8;
                            let y = ((v >> 48) & 0x7FFF) as u16;
                            let x = ((v >> 32) & 0xFFFF) as u16;
                            let dt = i64::from(v as u32);
                            check.accept(out, base + dt, x, y, p, offset)?;
                        }
                    }
                    other => {
                        return Err(ctx.unsupported(format!(
                            "EventPacket encoding {:?} (evt3 and mono are decoded)",
                            String::from_utf8_lossy(other)
                        )))
                    }
                }
                Ok(MessageMeta { sensor, stamp })
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error::Ctx;
    use crate::{Format, TimeOrder};
    use eventlab_core::TimeUnit;
    use std::path::Path;

    fn header(out: &mut Vec<u8>) {
        out.extend_from_slice(&7u32.to_le_bytes());
        out.extend_from_slice(&super::super::record::ros_time_bytes(1_000_000_123));
        out.extend_from_slice(&3u32.to_le_bytes());
        out.extend_from_slice(b"cam");
    }

    fn packet(encoding: &str, big_endian: bool, payload: &[u8]) -> Vec<u8> {
        let mut m = Vec::new();
        header(&mut m);
        m.extend_from_slice(&480u32.to_le_bytes());
        m.extend_from_slice(&640u32.to_le_bytes());
        m.extend_from_slice(&9u64.to_le_bytes());
        m.extend_from_slice(&5_000u64.to_le_bytes()); // time_base
        m.extend_from_slice(&(encoding.len() as u32).to_le_bytes());
        m.extend_from_slice(encoding.as_bytes());
        m.push(u8::from(big_endian));
        m.extend_from_slice(&(payload.len() as u32).to_le_bytes());
        m.extend_from_slice(payload);
        m
    }

    fn decode(
        kind: EventMessageType,
        msg: &[u8],
    ) -> Result<(EventChunk, MessageMeta), FormatError> {
        let mut check = EventCheck::new(
            Ctx::new(Path::new("t.bag"), Format::RosBag),
            TimeOrder::Reject,
            TimeUnit::Ns,
            None,
        );
        let mut out = EventChunk::default();
        let meta = MessageDecoder::default().decode(
            kind,
            msg,
            100,
            &|p| format!("at {p}"),
            &mut check,
            &mut out,
        )?;
        Ok((out, meta))
    }

    fn mono_word(p: u64, y: u64, x: u64, dt: u64) -> u64 {
        (p << 63) | (y << 48) | (x << 32) | dt
    }

    #[test]
    fn mono_event_packet_both_endiannesses() {
        let words = [mono_word(1, 479, 639, 0), mono_word(0, 2, 3, 70)];
        for big in [false, true] {
            let payload: Vec<u8> = words
                .iter()
                .flat_map(|w| {
                    if big {
                        w.to_be_bytes()
                    } else {
                        w.to_le_bytes()
                    }
                })
                .collect();
            let (c, meta) = decode(
                EventMessageType::EventPacket,
                &packet("mono", big, &payload),
            )
            .unwrap();
            assert_eq!(meta.sensor, Some(SensorSize::new(640, 480)));
            assert_eq!(
                (c.t, c.x, c.y, c.p),
                (vec![5_000, 5_070], vec![639, 3], vec![479, 2], vec![1, 0])
            );
        }
        let err = decode(
            EventMessageType::EventPacket,
            &packet("mono", false, &[0; 7]),
        )
        .err()
        .unwrap();
        assert!(err.to_string().contains("multiple of 8"), "{err}");
        let err = decode(
            EventMessageType::EventPacket,
            &packet("libcaer_cmp", false, &[]),
        )
        .err()
        .unwrap();
        assert!(matches!(err, FormatError::Unsupported { .. }), "{err}");
    }

    #[test]
    fn event_array_decodes_and_rejects_bad_lengths() {
        let mut m = Vec::new();
        header(&mut m);
        m.extend_from_slice(&180u32.to_le_bytes());
        m.extend_from_slice(&240u32.to_le_bytes());
        m.extend_from_slice(&2u32.to_le_bytes());
        for (x, y, t, p) in [
            (1u16, 2u16, 1_500_000_000_000_000_001i64, 1u8),
            (3, 4, 1_500_000_000_000_000_002, 0),
        ] {
            m.extend_from_slice(&x.to_le_bytes());
            m.extend_from_slice(&y.to_le_bytes());
            m.extend_from_slice(&super::super::record::ros_time_bytes(t));
            m.push(p);
        }
        let (c, meta) = decode(EventMessageType::DvsEventArray, &m).unwrap();
        assert_eq!(meta.sensor, Some(SensorSize::new(240, 180)));
        assert_eq!(
            c.t,
            vec![1_500_000_000_000_000_001, 1_500_000_000_000_000_002]
        );
        assert_eq!((c.x, c.y, c.p), (vec![1, 3], vec![2, 4], vec![1, 0]));
        for cut in [m.len() - 1, 30, 10] {
            let err = decode(EventMessageType::DvsEventArray, &m[..cut])
                .err()
                .unwrap();
            assert!(
                matches!(err, FormatError::Corrupt { offset: 100, .. }),
                "{err}"
            );
        }
        let mut bad = m.clone();
        let last = bad.len() - 1;
        bad[last] = 2;
        assert!(decode(EventMessageType::DvsEventArray, &bad)
            .err()
            .unwrap()
            .to_string()
            .contains("not a bool"));
        let mut long = m;
        long.push(0);
        assert!(decode(EventMessageType::DvsEventArray, &long)
            .err()
            .unwrap()
            .to_string()
            .contains("bytes after"));
    }
}
