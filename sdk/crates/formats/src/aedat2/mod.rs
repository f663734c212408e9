//! AEDAT 2.0 (jAER): `#`-comment text header, then big-endian records of
//! `i32 address, i32 timestamp (µs)` (UPSTREAM D3, D6, D8).
//!
//! Why a module of its own: the container is trivial, but the meaning of the address word
//! depends on the chip class jAER recorded with (`# AEChip: ...`), the image is stored
//! with jAER's bottom-left origin, and the 32-bit clock wraps. Each of those is one file:
//! [`header`] (lines, magic, chip), [`address`] (address word → top-left pixel), and
//! [`reader`] (records, wrap unwrapping, the shared per-event checks).

pub(crate) mod address;
pub(crate) mod header;
pub(crate) mod reader;
