//! EVT 3.0: 16-bit little-endian words, type in bits 15..12, a stateful decoder
//! (Prophesee docs; UPSTREAM D6).
//!
//! ADDR_Y (0x0) sets y; ADDR_X (0x2) emits one event at x with polarity bit 11;
//! VECT_BASE_X (0x3) sets the base x and polarity; VECT_12 (0x4) / VECT_8 (0x5) emit one
//! event per set bit at base+i and advance the base by 12 / 8; TIME_LOW (0x6) and
//! TIME_HIGH (0x8) give the low and high 12 bits of a 24-bit µs clock. CONTINUED_4 (0x7),
//! EXT_TRIGGER (0xA), OTHERS (0xE) and CONTINUED_12 (0xF) carry no CD event. Types 0x1,
//! 0x9, 0xB, 0xC and 0xD are not defined and mean corrupt data.
//!
//! Each time word sets only its own 12 bits (as OpenEB's decoder does): events between a
//! TIME_HIGH and the next TIME_LOW keep the previous low bits.
//!
//! The 24-bit clock wraps every 16.777216 s: a TIME_HIGH that drops by more than half its
//! range starts a new epoch. Events before the first TIME_HIGH have no known time and are
//! dropped (counted in [`crate::DecodeStats::events_without_time`]).
//!
//! The same decoder serves RAW files and `event_camera_msgs/EventPacket` payloads, whose
//! packets are consecutive slices of one EVT 3.0 stream (state carries across packets).

use crate::check::EventCheck;
use crate::FormatError;
use eventlab_core::EventChunk;

const WRAP: i64 = 1 << 24;

/// Decoder state carried from one block (or bag message) to the next.
#[derive(Debug, Default, Clone)]
pub struct Evt3Decoder {
    y: u16,
    base_x: u16,
    polarity: u8,
    /// Last TIME_HIGH value (12 bits), `None` before the first.
    time_high: Option<u16>,
    /// Unwrapped µs time of the last TIME_HIGH (epoch included), low bits zero.
    high_base: i64,
    time_low: i64,
}

impl Evt3Decoder {
    /// Decodes `bytes` (an even length) whose first byte lies at `base`; each event's
    /// time is `µs * scale`. `big_endian` swaps each 16-bit word.
    pub(crate) fn decode(
        &mut self,
        bytes: &[u8],
        base: u64,
        scale: i64,
        big_endian: bool,
        check: &mut EventCheck,
        out: &mut EventChunk,
    ) -> Result<(), FormatError> {
        for (i, w) in bytes.chunks_exact(2).enumerate() {
            let word = if big_endian {
                u16::from_be_bytes([w[0], w[1]])
            } else {
                u16::from_le_bytes([w[0], w[1]])
            };
            let offset = base + 2 * i as u64;
            let payload = word & 0x0FFF;
            match word >> 12 {
                0x0 => self.y = payload & 0x7FF,
                0x2 => {
                    let p = ((payload >> 11) & 1) as u8;
                    self.emit(payload & 0x7FF, p, offset, scale, check, out)?;
                }
                0x3 => {
                    self.base_x = payload & 0x7FF;
                    self.polarity = ((payload >> 11) & 1) as u8;
                }
                0x4 => self.vector(payload, 12, offset, scale, check, out)?,
                0x5 => self.vector(payload & 0xFF, 8, offset, scale, check, out)?,
                0x6 => self.time_low = i64::from(payload),
                0x8 => {
                    let high = payload;
                    if let Some(prev) = self.time_high {
                        let step = i64::from(high) - i64::from(prev);
                        if step < -(1 << 11) {
                            self.high_base += WRAP;
                        }
                    }
                    self.high_base =
                        self.high_base - self.high_base.rem_euclid(WRAP) + (i64::from(high) << 12);
                    self.time_high = Some(high);
                }
                0x7 | 0xA | 0xE | 0xF => check.stats.skipped_records += 1,
                kind => {
                    return Err(check.ctx.corrupt(
                        offset,
                        format!(
                        "word {word:#06x} has event type {kind:#x}, which EVT 3.0 does not define"
                    ),
                    ))
                }
            }
        }
        Ok(())
    }

    #[inline]
    fn emit(
        &mut self,
        x: u16,
        p: u8,
        offset: u64,
        scale: i64,
        check: &mut EventCheck,
        out: &mut EventChunk,
    ) -> Result<(), FormatError> {
        if self.time_high.is_none() {
            check.stats.events_without_time += 1;
            return Ok(());
        }
        let t = (self.high_base + self.time_low) * scale;
        check.accept(out, t, x, self.y, p, offset)
    }

    fn vector(
        &mut self,
        mask: u16,
        width: u16,
        offset: u64,
        scale: i64,
        check: &mut EventCheck,
        out: &mut EventChunk,
    ) -> Result<(), FormatError> {
        let mut bits = mask;
        while bits != 0 {
            let i = bits.trailing_zeros() as u16;
            self.emit(
                self.base_x.wrapping_add(i),
                self.polarity,
                offset,
                scale,
                check,
                out,
            )?;
            bits &= bits - 1;
        }
        self.base_x = self.base_x.wrapping_add(width);
        Ok(())
    }
}
