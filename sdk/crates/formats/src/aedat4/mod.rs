//! AEDAT 4.0 (iniVation DV): header flatbuffer, XML stream descriptions, event packets.

pub(crate) mod flatbuf;
pub(crate) mod reader;
pub(crate) mod xml;
