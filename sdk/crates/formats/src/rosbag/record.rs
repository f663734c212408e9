//! ROS1 bag v2.0 records: `u32 header_len, header, u32 data_len, data`, where a header is a
//! run of `u32 len, name=value` fields (wiki.ros.org/Bags/Format/2.0).
//!
//! Used by both the reader (file and decompressed-chunk records) and the writer.

/// Record op codes.
pub(crate) mod op {
    pub const MESSAGE_DATA: u8 = 0x02;
    pub const BAG_HEADER: u8 = 0x03;
    pub const INDEX_DATA: u8 = 0x04;
    pub const CHUNK: u8 = 0x05;
    pub const CHUNK_INFO: u8 = 0x06;
    pub const CONNECTION: u8 = 0x07;
}

/// The file magic of bag format 2.0.
pub(crate) const MAGIC: &[u8] = b"#ROSBAG V2.0\n";

/// Fields of a record header (or of a connection's data block).
#[derive(Debug, Clone, Default)]
pub(crate) struct Fields(pub Vec<(String, Vec<u8>)>);

impl Fields {
    /// Parses `name=value` fields; `Err` names the problem and its offset in `bytes`.
    pub fn parse(bytes: &[u8]) -> Result<Self, (usize, String)> {
        let mut out = Vec::new();
        let mut pos = 0;
        while pos < bytes.len() {
            let Some(len_bytes) = bytes.get(pos..pos + 4) else {
                return Err((pos, "header field length cut short".into()));
            };
            let len = u32::from_le_bytes([len_bytes[0], len_bytes[1], len_bytes[2], len_bytes[3]])
                as usize;
            let start = pos + 4;
            let Some(field) = bytes.get(start..start.saturating_add(len)) else {
                return Err((
                    pos,
                    format!("header field of {len} bytes runs past the header's end"),
                ));
            };
            let Some(eq) = field.iter().position(|&c| c == b'=') else {
                return Err((pos, "header field has no `=`".into()));
            };
            out.push((
                String::from_utf8_lossy(&field[..eq]).into_owned(),
                field[eq + 1..].to_vec(),
            ));
            pos = start + len;
        }
        Ok(Fields(out))
    }

    pub fn get(&self, name: &str) -> Option<&[u8]> {
        self.0
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, v)| v.as_slice())
    }
    pub fn op(&self) -> Option<u8> {
        self.get("op").and_then(|v| (v.len() == 1).then(|| v[0]))
    }
    pub fn u32(&self, name: &str) -> Option<u32> {
        let v = self.get(name)?;
        Some(u32::from_le_bytes(v.try_into().ok()?))
    }
    pub fn u64(&self, name: &str) -> Option<u64> {
        let v = self.get(name)?;
        Some(u64::from_le_bytes(v.try_into().ok()?))
    }
    pub fn string(&self, name: &str) -> Option<String> {
        self.get(name)
            .map(|v| String::from_utf8_lossy(v).into_owned())
    }
}

/// Decodes a ROS `time` (u32 sec, u32 nsec, little-endian) into nanoseconds.
pub(crate) fn ros_time_ns(b: &[u8]) -> i64 {
    let sec = u32::from_le_bytes([b[0], b[1], b[2], b[3]]);
    let nsec = u32::from_le_bytes([b[4], b[5], b[6], b[7]]);
    i64::from(sec) * 1_000_000_000 + i64::from(nsec)
}

/// Encodes nanoseconds as a ROS `time` (negative times are clamped to 0).
pub(crate) fn ros_time_bytes(ns: i64) -> [u8; 8] {
    let ns = ns.max(0);
    let sec = u32::try_from(ns / 1_000_000_000).unwrap_or(u32::MAX);
    let nsec = (ns % 1_000_000_000) as u32;
    let mut b = [0u8; 8];
    b[..4].copy_from_slice(&sec.to_le_bytes());
    b[4..].copy_from_slice(&nsec.to_le_bytes());
    b
}

/// Appends one `name=value` field.
pub(crate) fn push_field(out: &mut Vec<u8>, name: &str, value: &[u8]) {
    let len = (name.len() + 1 + value.len()) as u32;
    out.extend_from_slice(&len.to_le_bytes());
    out.extend_from_slice(name.as_bytes());
    out.push(b'=');
    out.extend_from_slice(value);
}

/// Appends a whole record (header fields already encoded, then data).
pub(crate) fn push_record(out: &mut Vec<u8>, header: &[u8], data: &[u8]) {
    out.extend_from_slice(&(header.len() as u32).to_le_bytes());
    out.extend_from_slice(header);
    out.extend_from_slice(&(data.len() as u32).to_le_bytes());
    out.extend_from_slice(data);
}

/// One record inside an in-memory buffer (a decompressed chunk or the index section).
pub(crate) struct SliceRecord<'a> {
    pub fields: Fields,
    pub data: &'a [u8],
    /// Offset of the record in the buffer.
    pub start: usize,
}

/// Reads the record at `pos` of `buf`; returns it and the position after it.
pub(crate) fn slice_record(
    buf: &[u8],
    pos: usize,
) -> Result<(SliceRecord<'_>, usize), (usize, String)> {
    let u32_at = |at: usize, what: &str| -> Result<usize, (usize, String)> {
        buf.get(at..at + 4)
            .map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as usize)
            .ok_or((at, format!("{what} cut short")))
    };
    let header_len = u32_at(pos, "record header length")?;
    let header = buf
        .get(pos + 4..(pos + 4).saturating_add(header_len))
        .ok_or((
            pos,
            format!("record header of {header_len} bytes runs past the end"),
        ))?;
    let fields = Fields::parse(header).map_err(|(at, why)| (pos + 4 + at, why))?;
    let data_at = pos + 4 + header_len;
    let data_len = u32_at(data_at, "record data length")?;
    let data = buf
        .get(data_at + 4..(data_at + 4).saturating_add(data_len))
        .ok_or((
            data_at,
            format!("record data of {data_len} bytes runs past the end"),
        ))?;
    Ok((
        SliceRecord {
            fields,
            data,
            start: pos,
        },
        data_at + 4 + data_len,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fields_round_trip_and_errors() {
        let mut h = Vec::new();
        push_field(&mut h, "op", &[7]);
        push_field(&mut h, "topic", b"/dvs/events");
        push_field(&mut h, "time", &ros_time_bytes(1_500_000_000_123));
        let f = Fields::parse(&h).unwrap();
        assert_eq!(f.op(), Some(7));
        assert_eq!(f.string("topic").as_deref(), Some("/dvs/events"));
        assert_eq!(f.get("time").map(ros_time_ns), Some(1_500_000_000_123));
        assert!(Fields::parse(&h[..h.len() - 1]).is_err());
        let mut rec = Vec::new();
        push_record(&mut rec, &h, b"data");
        let (r, next) = slice_record(&rec, 0).unwrap();
        assert_eq!((r.data, next), (&b"data"[..], rec.len()));
        assert!(slice_record(&rec[..rec.len() - 2], 0).is_err());
    }
}
