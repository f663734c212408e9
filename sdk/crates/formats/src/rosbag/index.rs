//! The bag's table of contents: connections (topic, type) and chunk positions.
//!
//! An indexed bag (the normal case) ends with connection and chunk-info records after
//! `index_pos`; reading them costs a few kilobytes and tells which chunks hold the wanted
//! topic, so chunks of images or IMU data are never decompressed. A bag whose recording was
//! cut (`index_pos` = 0) is scanned chunk by chunk instead.

use super::chunk::read_chunk;
use super::record::{op, slice_record, Fields, MAGIC};
use crate::error::Ctx;
use crate::{Format, FormatError};
use std::collections::BTreeMap;
use std::fs::File;
use std::io::{Read, Seek, SeekFrom};
use std::path::Path;

/// One connection (a topic published with one type) of a bag.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct BagConnection {
    /// Connection id.
    pub id: u32,
    /// Topic name.
    pub topic: String,
    /// Message type (`pkg/Msg`).
    pub msg_type: String,
    /// The type's MD5 sum as stored.
    pub md5sum: String,
    /// Messages on this connection, from the chunk infos (`None` for an unindexed bag).
    pub message_count: Option<u64>,
}

/// One chunk: where it is and which connections have messages in it.
#[derive(Debug, Clone)]
pub(crate) struct ChunkEntry {
    pub pos: u64,
    /// Connection ids in the chunk; `None` when unknown (unindexed bag).
    pub connections: Option<Vec<u32>>,
}

/// Connections and chunks of a bag.
#[derive(Debug, Clone)]
pub(crate) struct BagIndex {
    pub connections: BTreeMap<u32, BagConnection>,
    pub chunks: Vec<ChunkEntry>,
}

/// Reads the record header at the current position of `file`: (fields, data_len, data_pos).
pub(crate) fn read_record_header(
    file: &mut File,
    pos: u64,
    ctx: &Ctx,
) -> Result<(Fields, u32, u64), FormatError> {
    let mut len = [0u8; 4];
    file.read_exact(&mut len)
        .map_err(|e| ctx.read_err(e, pos, "a record header length"))?;
    let header_len = u32::from_le_bytes(len);
    if header_len > 1 << 20 {
        return Err(ctx.corrupt(
            pos,
            format!("record header length {header_len} is implausible (> 1 MiB)"),
        ));
    }
    let mut header = vec![0u8; header_len as usize];
    file.read_exact(&mut header)
        .map_err(|e| ctx.read_err(e, pos, "a record header"))?;
    let fields = Fields::parse(&header)
        .map_err(|(at, why)| ctx.corrupt(pos + 4 + at as u64, format!("record header: {why}")))?;
    file.read_exact(&mut len)
        .map_err(|e| ctx.read_err(e, pos, "a record data length"))?;
    let data_len = u32::from_le_bytes(len);
    Ok((fields, data_len, pos + 8 + u64::from(header_len)))
}

impl BagIndex {
    /// Reads the index of the bag open in `file`.
    pub fn read(file: &mut File, ctx: &Ctx) -> Result<Self, FormatError> {
        let file_len = file.metadata().map_err(|e| ctx.io(e))?.len();
        let mut magic = [0u8; 13];
        file.read_exact(&mut magic)
            .map_err(|e| ctx.read_err(e, 0, "the bag magic"))?;
        if magic != MAGIC {
            return Err(ctx.corrupt(
                0,
                format!(
                    "expected magic `#ROSBAG V2.0`, found {:?}",
                    String::from_utf8_lossy(&magic)
                ),
            ));
        }
        let (fields, data_len, data_pos) = read_record_header(file, 13, ctx)?;
        if fields.op() != Some(op::BAG_HEADER) {
            return Err(ctx.corrupt(13, "the first record is not a bag header (op 0x03)"));
        }
        let index_pos = fields
            .u64("index_pos")
            .ok_or_else(|| ctx.corrupt(13, "bag header has no 8-byte index_pos field"))?;
        let first_record = data_pos + u64::from(data_len);
        if index_pos == 0 {
            return Self::scan(file, first_record, file_len, ctx);
        }
        if index_pos < first_record || index_pos > file_len {
            return Err(ctx.corrupt(
                13,
                format!("index_pos {index_pos} lies outside the file ({file_len} bytes): truncated bag?"),
            ));
        }
        file.seek(SeekFrom::Start(index_pos))
            .map_err(|e| ctx.io(e))?;
        let mut tail = Vec::new();
        file.read_to_end(&mut tail).map_err(|e| ctx.io(e))?;
        let mut index = BagIndex {
            connections: BTreeMap::new(),
            chunks: Vec::new(),
        };
        let mut pos = 0;
        let mut counts: BTreeMap<u32, u64> = BTreeMap::new();
        while pos < tail.len() {
            let at = index_pos + pos as u64;
            let (rec, next) = slice_record(&tail, pos).map_err(|(p, why)| {
                ctx.truncated(index_pos + p as u64, format!("an index record ({why})"))
            })?;
            match rec.fields.op() {
                Some(op::CONNECTION) => {
                    let c = parse_connection(&rec.fields, rec.data, at, ctx)?;
                    index.connections.insert(c.id, c);
                }
                Some(op::CHUNK_INFO) => {
                    let chunk_pos = rec
                        .fields
                        .u64("chunk_pos")
                        .ok_or_else(|| ctx.corrupt(at, "chunk info without chunk_pos"))?;
                    let mut conns = Vec::new();
                    for pair in rec.data.chunks_exact(8) {
                        let id = u32::from_le_bytes([pair[0], pair[1], pair[2], pair[3]]);
                        let n = u32::from_le_bytes([pair[4], pair[5], pair[6], pair[7]]);
                        conns.push(id);
                        *counts.entry(id).or_default() += u64::from(n);
                    }
                    index.chunks.push(ChunkEntry {
                        pos: chunk_pos,
                        connections: Some(conns),
                    });
                }
                _ => {}
            }
            pos = next;
        }
        for (id, n) in counts {
            if let Some(c) = index.connections.get_mut(&id) {
                c.message_count = Some(n);
            }
        }
        index.chunks.sort_by_key(|c| c.pos);
        Ok(index)
    }

    /// Builds the index of an unindexed bag by reading every record from `start`.
    fn scan(file: &mut File, start: u64, file_len: u64, ctx: &Ctx) -> Result<Self, FormatError> {
        let mut index = BagIndex {
            connections: BTreeMap::new(),
            chunks: Vec::new(),
        };
        let mut pos = start;
        while pos < file_len {
            file.seek(SeekFrom::Start(pos)).map_err(|e| ctx.io(e))?;
            let (fields, data_len, data_pos) = read_record_header(file, pos, ctx)?;
            let next = data_pos + u64::from(data_len);
            if next > file_len {
                break; // a record cut by the end of the recording: stop before it
            }
            match fields.op() {
                Some(op::CHUNK) => {
                    let chunk = read_chunk(file, pos, ctx)?;
                    let mut p = 0;
                    while p < chunk.len() {
                        let (rec, after) = slice_record(&chunk, p).map_err(|(at, why)| {
                            ctx.corrupt(pos, format!("decompressed chunk byte {at}: {why}"))
                        })?;
                        if rec.fields.op() == Some(op::CONNECTION) {
                            let c = parse_connection(&rec.fields, rec.data, pos, ctx)?;
                            index.connections.entry(c.id).or_insert(c);
                        }
                        p = after;
                    }
                    index.chunks.push(ChunkEntry {
                        pos,
                        connections: None,
                    });
                }
                Some(op::CONNECTION) if data_len <= 1 << 20 => {
                    file.seek(SeekFrom::Start(data_pos))
                        .map_err(|e| ctx.io(e))?;
                    let mut data = vec![0u8; data_len as usize];
                    file.read_exact(&mut data)
                        .map_err(|e| ctx.read_err(e, pos, "a connection record"))?;
                    let c = parse_connection(&fields, &data, pos, ctx)?;
                    index.connections.entry(c.id).or_insert(c);
                }
                _ => {}
            }
            pos = next;
        }
        Ok(index)
    }
}

fn parse_connection(
    fields: &Fields,
    data: &[u8],
    at: u64,
    ctx: &Ctx,
) -> Result<BagConnection, FormatError> {
    let id = fields
        .u32("conn")
        .ok_or_else(|| ctx.corrupt(at, "connection record without conn id"))?;
    let topic = fields
        .string("topic")
        .ok_or_else(|| ctx.corrupt(at, "connection record without topic"))?;
    let inner = Fields::parse(data)
        .map_err(|(p, why)| ctx.corrupt(at, format!("connection header byte {p}: {why}")))?;
    Ok(BagConnection {
        id,
        topic,
        msg_type: inner.string("type").unwrap_or_default(),
        md5sum: inner.string("md5sum").unwrap_or_default(),
        message_count: None,
    })
}

/// Lists the connections of a bag (topic, type, message count).
pub fn bag_connections(path: &Path) -> Result<Vec<BagConnection>, FormatError> {
    let ctx = Ctx::new(path, Format::RosBag);
    let mut file = File::open(path).map_err(|e| ctx.io(e))?;
    Ok(BagIndex::read(&mut file, &ctx)?
        .connections
        .into_values()
        .collect())
}
