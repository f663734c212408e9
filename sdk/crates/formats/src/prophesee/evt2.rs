//! EVT 2.0: 32-bit little-endian words, type in bits 31..28 (Prophesee docs; UPSTREAM D6).
//!
//! CD_OFF (0x0) / CD_ON (0x1): ts_lsb bits 27..22, x bits 21..11, y bits 10..0.
//! EVT_TIME_HIGH (0x8): bits 27..0 = ts >> 6. EXT_TRIGGER (0xA), OTHERS (0xE) and
//! CONTINUED (0xF) carry no CD event and are skipped. Any other type is corrupt data.
//! t (µs) = (time_high << 6) | ts_lsb; time_high is 28 bits and is unwrapped when it drops
//! by more than half its range (a recording longer than 4.8 h).

use crate::check::EventCheck;
use crate::FormatError;
use eventlab_core::EventChunk;

const TIME_HIGH_RANGE: i64 = 1 << 28;

/// Decoder state carried from one block of words to the next.
#[derive(Debug, Default, Clone)]
pub struct Evt2Decoder {
    /// Unwrapped time_high (ts >> 6); `None` before the first TIME_HIGH word.
    time_high: Option<i64>,
}

impl Evt2Decoder {
    /// Decodes `bytes` (a multiple of 4) whose first byte lies at file offset `base`.
    pub(crate) fn decode(
        &mut self,
        bytes: &[u8],
        base: u64,
        check: &mut EventCheck,
        out: &mut EventChunk,
    ) -> Result<(), FormatError> {
        for (i, w) in bytes.chunks_exact(4).enumerate() {
            let word = u32::from_le_bytes([w[0], w[1], w[2], w[3]]);
            let offset = base + 4 * i as u64;
            match word >> 28 {
                kind @ (0x0 | 0x1) => {
                    let Some(high) = self.time_high else {
                        check.stats.events_without_time += 1;
                        continue;
                    };
                    let t = (high << 6) | i64::from((word >> 22) & 0x3F);
                    let x = ((word >> 11) & 0x7FF) as u16;
                    let y = (word & 0x7FF) as u16;
                    check.accept(out, t, x, y, kind as u8, offset)?;
                }
                0x8 => {
                    let raw = i64::from(word & 0x0FFF_FFFF);
                    self.time_high = Some(match self.time_high {
                        None => raw,
                        Some(prev) => {
                            let mut epoch = prev - prev.rem_euclid(TIME_HIGH_RANGE);
                            if raw + TIME_HIGH_RANGE / 2 < prev.rem_euclid(TIME_HIGH_RANGE) {
                                epoch += TIME_HIGH_RANGE;
                            }
                            epoch + raw
                        }
                    });
                }
                0xA | 0xE | 0xF => check.stats.skipped_records += 1,
                kind => {
                    return Err(check.ctx.corrupt(
                        offset,
                        format!(
                        "word {word:#010x} has event type {kind:#x}, which EVT 2.0 does not define"
                    ),
                    ))
                }
            }
        }
        Ok(())
    }
}
