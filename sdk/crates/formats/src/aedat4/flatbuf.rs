//! The few flatbuffers reads AEDAT 4.0 needs: a root table, scalar fields, vectors and
//! strings, every access bounds-checked.
//!
//! Why by hand: the generated code of the `flatbuffers` crate would need the DV schemas
//! compiled in; the layout itself is small (flatbuffers.dev "internals"): a table starts
//! with an i32 offset back to its vtable; the vtable lists u16 field offsets; vectors and
//! strings are reached through a u32 offset and start with a u32 length.

/// A problem with the buffer: (position in the buffer, description).
pub(crate) type FbError = (usize, String);

fn u16_at(buf: &[u8], at: usize) -> Result<u16, FbError> {
    buf.get(at..at + 2)
        .map(|b| u16::from_le_bytes([b[0], b[1]]))
        .ok_or((at, "flatbuffer read past its end (u16)".into()))
}
pub(crate) fn u32_at(buf: &[u8], at: usize) -> Result<u32, FbError> {
    buf.get(at..at + 4)
        .map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
        .ok_or((at, "flatbuffer read past its end (u32)".into()))
}
fn i64_at(buf: &[u8], at: usize) -> Result<i64, FbError> {
    buf.get(at..at + 8)
        .map(|b| i64::from_le_bytes([b[0], b[1], b[2], b[3], b[4], b[5], b[6], b[7]]))
        .ok_or((at, "flatbuffer read past its end (i64)".into()))
}

/// A table inside a flatbuffer.
#[derive(Clone, Copy)]
pub(crate) struct Table<'a> {
    buf: &'a [u8],
    pos: usize,
    vtable: usize,
    vtable_len: usize,
}

impl<'a> Table<'a> {
    /// The root table of `buf` (which starts with the u32 root offset).
    pub fn root(buf: &'a [u8]) -> Result<Self, FbError> {
        let pos = u32_at(buf, 0)? as usize;
        Self::at(buf, pos)
    }

    fn at(buf: &'a [u8], pos: usize) -> Result<Self, FbError> {
        let back = u32_at(buf, pos)? as i32;
        let vtable = usize::try_from(pos as i64 - i64::from(back)).map_err(|_| {
            (
                pos,
                "table's vtable offset points before the buffer".to_string(),
            )
        })?;
        let vtable_len = usize::from(u16_at(buf, vtable)?);
        if vtable_len < 4 || vtable + vtable_len > buf.len() {
            return Err((
                vtable,
                format!("vtable of {vtable_len} bytes does not fit the buffer"),
            ));
        }
        Ok(Self {
            buf,
            pos,
            vtable,
            vtable_len,
        })
    }

    /// Absolute position of field `index`, `None` when absent (default value).
    fn field(&self, index: usize) -> Result<Option<usize>, FbError> {
        let slot = 4 + 2 * index;
        if slot + 2 > self.vtable_len {
            return Ok(None);
        }
        let off = usize::from(u16_at(self.buf, self.vtable + slot)?);
        Ok((off != 0).then_some(self.pos + off))
    }

    /// An `int`/enum field.
    pub fn i32(&self, index: usize, default: i32) -> Result<i32, FbError> {
        match self.field(index)? {
            Some(at) => Ok(u32_at(self.buf, at)? as i32),
            None => Ok(default),
        }
    }

    /// A `long` field.
    pub fn i64(&self, index: usize, default: i64) -> Result<i64, FbError> {
        match self.field(index)? {
            Some(at) => i64_at(self.buf, at),
            None => Ok(default),
        }
    }

    /// A vector field: (position of the first element, element count), bounds-checked
    /// against `elem_size`.
    pub fn vector(
        &self,
        index: usize,
        elem_size: usize,
    ) -> Result<Option<(usize, usize)>, FbError> {
        let Some(at) = self.field(index)? else {
            return Ok(None);
        };
        let start = at + u32_at(self.buf, at)? as usize;
        let n = u32_at(self.buf, start)? as usize;
        let first = start + 4;
        let end = n.checked_mul(elem_size).and_then(|b| b.checked_add(first));
        match end {
            Some(e) if e <= self.buf.len() => Ok(Some((first, n))),
            _ => Err((
                start,
                format!("vector of {n} x {elem_size} bytes runs past the buffer"),
            )),
        }
    }

    /// A string field.
    pub fn string(&self, index: usize) -> Result<Option<&'a str>, FbError> {
        let Some((first, n)) = self.vector(index, 1)? else {
            return Ok(None);
        };
        std::str::from_utf8(&self.buf[first..first + n])
            .map(Some)
            .map_err(|e| (first, format!("string field is not UTF-8: {e}")))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A hand-assembled buffer: root table with an i32 (field 0), an i64 (field 1) and a
    /// string (field 2).
    fn sample() -> Vec<u8> {
        let mut b = vec![0u8; 4];
        // vtable at 4: len 10, table len 24, offsets 4, 8, 16
        for v in [10u16, 24, 4, 8, 16] {
            b.extend_from_slice(&v.to_le_bytes());
        }
        b.extend_from_slice(&[0, 0]); // pad to 16
        let table = b.len();
        b[0..4].copy_from_slice(&(table as u32).to_le_bytes());
        b.extend_from_slice(&((table - 4) as i32).to_le_bytes()); // soffset to vtable
        b.extend_from_slice(&7i32.to_le_bytes()); // field 0 at +4
        b.extend_from_slice(&(-5i64).to_le_bytes()); // field 1 at +8
        let str_field = b.len(); // field 2 at +16
        b.extend_from_slice(&8u32.to_le_bytes());
        b.extend_from_slice(&[0; 4]);
        let s = b.len();
        assert_eq!(s - str_field, 8);
        b.extend_from_slice(&2u32.to_le_bytes());
        b.extend_from_slice(b"hi\0\0");
        b
    }

    #[test]
    fn reads_fields_and_defaults() {
        let b = sample();
        let t = Table::root(&b).unwrap();
        assert_eq!(t.i32(0, 0).unwrap(), 7);
        assert_eq!(t.i64(1, 0).unwrap(), -5);
        assert_eq!(t.string(2).unwrap(), Some("hi"));
        assert_eq!(t.i32(5, 42).unwrap(), 42, "absent field gives the default");
    }

    #[test]
    fn truncated_buffer_is_an_error_not_a_panic() {
        let b = sample();
        for cut in 0..b.len() - 2 {
            let short = &b[..cut];
            let r = Table::root(short).and_then(|t| {
                t.i32(0, 0)?;
                t.i64(1, 0)?;
                t.string(2)?;
                Ok(())
            });
            assert!(r.is_err(), "cut at {cut} should fail");
        }
    }
}
