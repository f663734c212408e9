//! The decoders of the HDF5 filters eventlab undoes itself: shuffle, deflate and LZF.
//!
//! They mirror what libhdf5 (shuffle, deflate) and the h5py/PyTables LZF plugin do when
//! reading, so a raw chunk decoded here is byte-identical to the same chunk read through
//! libhdf5; the tests check exactly that. Each decoder works on whole buffers of known
//! output size, which is what a chunk is.

use std::cell::RefCell;

/// Undoes HDF5's shuffle filter: `src` holds byte plane 0 of all elements, then plane 1,
/// and so on; `dst` receives the elements. Trailing bytes (when the length is not a
/// multiple of the element size) are copied unchanged, as libhdf5 does.
pub(crate) fn unshuffle(src: &[u8], dst: &mut [u8], elem_size: usize) {
    debug_assert_eq!(src.len(), dst.len());
    match elem_size {
        0 | 1 => dst.copy_from_slice(src),
        2 => unshuffle_fixed::<2>(src, dst),
        4 => unshuffle_fixed::<4>(src, dst),
        8 => unshuffle_fixed::<8>(src, dst),
        _ => unshuffle_any(src, dst, elem_size),
    }
}

/// Values per tile of [`unshuffle_fixed`]: one cache line of each byte plane.
const UNSHUFFLE_TILE: usize = 64;

/// [`unshuffle`] for a compile-time element size, one tile of [`UNSHUFFLE_TILE`] values at
/// a time: the tile's bytes are first copied out of each of the `N` planes (one cache line
/// each), then interleaved from that small buffer with sequential stores.
///
/// Why tiles: the planes lie exactly one plane length apart, and with the standard chunk
/// (2^18 values) that is a multiple of 4 KiB, so reading all `N` planes element by element
/// maps every stream to the same L1 cache set and each line is evicted before its next
/// byte is used. Measured on a 50-million-event gzip file: 0.9-1.25 s CPU for the whole
/// read with the element-wise loop (unshuffle 69% of it), against ~0.5 s tiled.
///
/// On x86-64 whole groups of 16 values go through SSE2 instead (`unshuffle_x86`), and the
/// tiles only finish the rest.
fn unshuffle_fixed<const N: usize>(src: &[u8], dst: &mut [u8]) {
    #[cfg(target_arch = "x86_64")]
    let done = crate::unshuffle_x86::unshuffle_lanes::<N>(src, dst);
    #[cfg(not(target_arch = "x86_64"))]
    let done = 0;
    unshuffle_tiled::<N>(src, dst, done);
}

/// The values from `from` on of [`unshuffle_fixed`], by tiles (the portable path; on
/// x86-64 it only finishes what the SSE2 path leaves), and the trailing bytes.
fn unshuffle_tiled<const N: usize>(src: &[u8], dst: &mut [u8], from: usize) {
    let n = src.len() / N;
    let body = n * N;
    let planes: [&[u8]; N] = std::array::from_fn(|b| &src[b * n..(b + 1) * n]);
    let from = from.min(n);
    let tiled = from + (n - from) / UNSHUFFLE_TILE * UNSHUFFLE_TILE;
    let mut tile = [[0u8; UNSHUFFLE_TILE]; N];
    for (t, out) in dst[from * N..tiled * N]
        .chunks_exact_mut(UNSHUFFLE_TILE * N)
        .enumerate()
    {
        let start = from + t * UNSHUFFLE_TILE;
        for (row, plane) in tile.iter_mut().zip(&planes) {
            row.copy_from_slice(&plane[start..start + UNSHUFFLE_TILE]);
        }
        for (i, value) in out.chunks_exact_mut(N).enumerate() {
            // Gathered in a register, stored once (not N one-byte stores).
            let bytes: [u8; N] = std::array::from_fn(|b| tile[b][i]);
            value.copy_from_slice(&bytes);
        }
    }
    for (i, value) in dst[tiled * N..body].chunks_exact_mut(N).enumerate() {
        for (o, plane) in value.iter_mut().zip(&planes) {
            *o = plane[tiled + i];
        }
    }
    dst[body..].copy_from_slice(&src[body..]);
}

fn unshuffle_any(src: &[u8], dst: &mut [u8], elem_size: usize) {
    let n = src.len() / elem_size;
    let body = n * elem_size;
    for b in 0..elem_size {
        let plane = &src[b * n..(b + 1) * n];
        for (i, &byte) in plane.iter().enumerate() {
            dst[i * elem_size + b] = byte;
        }
    }
    dst[body..].copy_from_slice(&src[body..]);
}

/// Applies HDF5's shuffle filter (the inverse of [`unshuffle`]).
pub(crate) fn shuffle(src: &[u8], dst: &mut [u8], elem_size: usize) {
    debug_assert_eq!(src.len(), dst.len());
    if elem_size <= 1 {
        dst.copy_from_slice(src);
        return;
    }
    let n = src.len() / elem_size;
    let body = n * elem_size;
    for b in 0..elem_size {
        let plane = &mut dst[b * n..(b + 1) * n];
        for (i, out) in plane.iter_mut().enumerate() {
            *out = src[i * elem_size + b];
        }
    }
    dst[body..].copy_from_slice(&src[body..]);
}

thread_local! {
    static INFLATER: RefCell<flate2::Decompress> = RefCell::new(flate2::Decompress::new(true));
}

/// Inflates a zlib stream (HDF5's deflate filter) into exactly `dst.len()` bytes.
pub(crate) fn inflate(src: &[u8], dst: &mut [u8]) -> Result<(), String> {
    INFLATER.with(|cell| {
        let mut d = cell.borrow_mut();
        d.reset(true);
        let status = d
            .decompress(src, dst, flate2::FlushDecompress::Finish)
            .map_err(|e| format!("deflate stream is corrupt: {e}"))?;
        let produced = d.total_out() as usize;
        match status {
            flate2::Status::StreamEnd if produced == dst.len() => Ok(()),
            flate2::Status::StreamEnd => Err(format!(
                "deflate stream decoded to {produced} bytes, expected {}",
                dst.len()
            )),
            _ => Err(format!(
                "deflate stream ended early or is longer than the chunk ({produced} of {} bytes decoded)",
                dst.len()
            )),
        }
    })
}

/// Deflates `src` as a zlib stream at `level` (what libhdf5's deflate filter stores).
pub(crate) fn deflate(src: &[u8], level: u32) -> Result<Vec<u8>, String> {
    use std::io::Write;
    let mut enc = flate2::write::ZlibEncoder::new(
        Vec::with_capacity(src.len() / 2 + 1024),
        flate2::Compression::new(level),
    );
    enc.write_all(src)
        .map_err(|e| format!("deflate failed: {e}"))?;
    enc.finish().map_err(|e| format!("deflate failed: {e}"))
}

/// Decompresses an LZF block (liblzf format, as stored by HDF5 filter 32000) into exactly
/// `dst.len()` bytes.
pub(crate) fn lzf_decompress(src: &[u8], dst: &mut [u8]) -> Result<(), String> {
    let mut ip = 0usize;
    let mut op = 0usize;
    while ip < src.len() {
        let ctrl = src[ip] as usize;
        ip += 1;
        if ctrl < 32 {
            // Literal run of ctrl + 1 bytes.
            let run = ctrl + 1;
            if ip + run > src.len() {
                return Err(format!(
                    "LZF literal at input byte {} runs past the end of the chunk",
                    ip - 1
                ));
            }
            if op + run > dst.len() {
                return Err(format!("LZF data decodes to more than {} bytes", dst.len()));
            }
            dst[op..op + run].copy_from_slice(&src[ip..ip + run]);
            ip += run;
            op += run;
        } else {
            // Back reference: length (ctrl >> 5) + 2, extended by one byte when 7.
            let mut len = ctrl >> 5;
            if len == 7 {
                let Some(&ext) = src.get(ip) else {
                    return Err(format!(
                        "LZF back reference at input byte {} is cut off",
                        ip - 1
                    ));
                };
                len += ext as usize;
                ip += 1;
            }
            let Some(&low) = src.get(ip) else {
                return Err(format!(
                    "LZF back reference at input byte {} is cut off",
                    ip - 1
                ));
            };
            ip += 1;
            let distance = ((ctrl & 0x1f) << 8) + low as usize + 1;
            let len = len + 2;
            if distance > op {
                return Err(format!(
                    "LZF back reference at input byte {} points before the start",
                    ip - 2
                ));
            }
            if op + len > dst.len() {
                return Err(format!("LZF data decodes to more than {} bytes", dst.len()));
            }
            let from = op - distance;
            if distance >= len {
                dst.copy_within(from..from + len, op);
            } else {
                // Overlapping copy: repeats the last `distance` bytes, byte by byte.
                for k in 0..len {
                    dst[op + k] = dst[from + k];
                }
            }
            op += len;
        }
    }
    if op != dst.len() {
        return Err(format!(
            "LZF data decodes to {op} bytes, expected {}",
            dst.len()
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shuffle_round_trips_with_tail() {
        let src: Vec<u8> = (0..35u8).collect();
        let mut s = vec![0u8; 35];
        let mut back = vec![0u8; 35];
        shuffle(&src, &mut s, 4);
        // Byte plane 0 first: elements 0..8 start at 0, 4, 8, ...
        assert_eq!(&s[..8], &[0, 4, 8, 12, 16, 20, 24, 28]);
        assert_eq!(&s[32..], &[32, 33, 34]);
        unshuffle(&s, &mut back, 4);
        assert_eq!(back, src);
        for size in [2usize, 3, 8] {
            let mut s = vec![0u8; 35];
            shuffle(&src, &mut s, size);
            unshuffle(&s, &mut back, size);
            assert_eq!(back, src, "element size {size}");
        }
    }

    /// Several whole tiles, a partial tile and a tail of bytes that are no whole element,
    /// against the definition: byte `b` of value `i` lies at `b * n + i`.
    #[test]
    fn unshuffle_matches_the_definition_across_tiles() {
        for (size, n) in [2usize, 4, 8]
            .into_iter()
            .flat_map(|s| [0, 1, 15, 16, 17, 33, 3 * UNSHUFFLE_TILE + 5].map(|n| (s, n)))
        {
            let len = n * size + size - 1;
            let src: Vec<u8> = (0..len).map(|i| (i * 31 % 251) as u8).collect();
            let mut want = vec![0u8; len];
            for i in 0..n {
                for b in 0..size {
                    want[i * size + b] = src[b * n + i];
                }
            }
            want[n * size..].copy_from_slice(&src[n * size..]);
            let mut got = vec![0u8; len];
            unshuffle(&src, &mut got, size);
            assert_eq!(got, want, "element size {size}, {n} values");
            // The portable tiled path alone (on x86-64 the SSE2 path does most of it).
            let mut tiled = vec![0u8; len];
            match size {
                2 => unshuffle_tiled::<2>(&src, &mut tiled, 0),
                4 => unshuffle_tiled::<4>(&src, &mut tiled, 0),
                _ => unshuffle_tiled::<8>(&src, &mut tiled, 0),
            }
            assert_eq!(tiled, want, "tiled, element size {size}, {n} values");
        }
    }

    #[test]
    fn deflate_round_trips_and_rejects_garbage() {
        let src: Vec<u8> = (0..100_000u32)
            .flat_map(|i| (i / 7).to_le_bytes())
            .collect();
        let z = deflate(&src, 4).unwrap();
        assert!(z.len() < src.len() / 4);
        let mut out = vec![0u8; src.len()];
        inflate(&z, &mut out).unwrap();
        assert_eq!(out, src);
        let mut short = vec![0u8; src.len() - 1];
        assert!(inflate(&z, &mut short).is_err());
        assert!(inflate(&[1, 2, 3, 4], &mut out).is_err());
    }

    #[test]
    fn lzf_decodes_hand_made_stream() {
        // "abc" literal, then a back reference of length 6 at distance 3: "abcabcabc".
        let stream = [2u8, b'a', b'b', b'c', (4 << 5) as u8, 2];
        let mut out = vec![0u8; 9];
        lzf_decompress(&stream, &mut out).unwrap();
        assert_eq!(&out, b"abcabcabc");
        let mut wrong = vec![0u8; 10];
        assert!(lzf_decompress(&stream, &mut wrong).is_err());
        assert!(lzf_decompress(&[0x40, 5], &mut out).is_err());
    }
}
