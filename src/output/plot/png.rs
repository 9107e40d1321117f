//! A minimal PNG encoder: 8-bit RGB, no interlace, filter 0 on every row,
//! the image data in a zlib stream (RFC 1950) of one deflate block with the
//! fixed Huffman codes and greedy LZ77 matches (RFC 1951 sections 3.2.5 and
//! 3.2.6), or of stored blocks (section 3.2.4) when that is shorter (PNG
//! specification, ISO/IEC 15948). Figures are mostly runs of one colour,
//! which the matches shrink some hundredfold.

/// The eight bytes every PNG file starts with.
pub const SIGNATURE: [u8; 8] = [0x89, b'P', b'N', b'G', b'\r', b'\n', 0x1a, b'\n'];

/// Largest payload of one stored deflate block.
pub const STORED_BLOCK_MAX: usize = 65_535;

/// CRC-32 (ISO 3309, polynomial 0xEDB88320 reflected), as PNG chunks use.
pub fn crc32(bytes: &[u8]) -> u32 {
    let mut crc = 0xFFFF_FFFFu32;
    for &b in bytes {
        crc ^= u32::from(b);
        for _ in 0..8 {
            let mask = (crc & 1).wrapping_neg();
            crc = (crc >> 1) ^ (0xEDB8_8320 & mask);
        }
    }
    !crc
}

/// Adler-32 checksum of a zlib stream's uncompressed data (RFC 1950).
pub fn adler32(bytes: &[u8]) -> u32 {
    const MOD: u32 = 65_521;
    let (mut a, mut b) = (1u32, 0u32);
    // 5552 bytes is the most that cannot overflow u32 before the modulo.
    for chunk in bytes.chunks(5552) {
        for &x in chunk {
            a += u32::from(x);
            b += a;
        }
        a %= MOD;
        b %= MOD;
    }
    (b << 16) | a
}

/// `data` as a zlib stream of stored deflate blocks: header 0x78 0x01
/// (deflate, 32 KiB window, no dictionary, check bits), blocks of at most
/// [`STORED_BLOCK_MAX`] bytes each preceded by BFINAL/BTYPE=00, LEN and
/// NLEN, then the Adler-32 of `data`, big-endian.
pub fn zlib_stored(data: &[u8]) -> Vec<u8> {
    let blocks = data.len().div_ceil(STORED_BLOCK_MAX).max(1);
    let mut out = Vec::with_capacity(data.len() + 5 * blocks + 6);
    out.extend_from_slice(&[0x78, 0x01]);
    let mut chunks: Vec<&[u8]> = data.chunks(STORED_BLOCK_MAX).collect();
    if chunks.is_empty() {
        chunks.push(&[]);
    }
    let last = chunks.len() - 1;
    for (k, chunk) in chunks.iter().enumerate() {
        out.push(u8::from(k == last));
        let len = chunk.len() as u16;
        out.extend_from_slice(&len.to_le_bytes());
        out.extend_from_slice(&(!len).to_le_bytes());
        out.extend_from_slice(chunk);
    }
    out.extend_from_slice(&adler32(data).to_be_bytes());
    out
}

/// Base match length of length symbols 257..=285 (RFC 1951, 3.2.5).
const LENGTH_BASE: [u16; 29] = [
    3, 4, 5, 6, 7, 8, 9, 10, 11, 13, 15, 17, 19, 23, 27, 31, 35, 43, 51, 59, 67, 83, 99, 115, 131,
    163, 195, 227, 258,
];
/// Extra bits of length symbols 257..=285.
const LENGTH_EXTRA: [u8; 29] = [
    0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2, 2, 3, 3, 3, 3, 4, 4, 4, 4, 5, 5, 5, 5, 0,
];
/// Base distance of distance codes 0..=29.
const DIST_BASE: [u16; 30] = [
    1, 2, 3, 4, 5, 7, 9, 13, 17, 25, 33, 49, 65, 97, 129, 193, 257, 385, 513, 769, 1025, 1537,
    2049, 3073, 4097, 6145, 8193, 12289, 16385, 24577,
];
/// Extra bits of distance codes 0..=29.
const DIST_EXTRA: [u8; 30] = [
    0, 0, 0, 0, 1, 1, 2, 2, 3, 3, 4, 4, 5, 5, 6, 6, 7, 7, 8, 8, 9, 9, 10, 10, 11, 11, 12, 12, 13,
    13,
];
/// Longest match and farthest distance deflate allows.
const MAX_MATCH: usize = 258;
const WINDOW: usize = 32_768;

/// Bits packed least significant first, as deflate streams are.
struct BitWriter {
    out: Vec<u8>,
    acc: u64,
    n: u32,
}

impl BitWriter {
    fn bits(&mut self, value: u32, count: u32) {
        self.acc |= u64::from(value) << self.n;
        self.n += count;
        while self.n >= 8 {
            self.out.push(self.acc as u8);
            self.acc >>= 8;
            self.n -= 8;
        }
    }

    /// A Huffman code: sent most significant bit first.
    fn code(&mut self, code: u32, len: u32) {
        self.bits(code.reverse_bits() >> (32 - len), len);
    }

    fn finish(mut self) -> Vec<u8> {
        if self.n > 0 {
            self.out.push(self.acc as u8);
        }
        self.out
    }

    /// Literal/length symbol `sym` with the fixed code (RFC 1951, 3.2.6).
    fn symbol(&mut self, sym: u16) {
        let s = u32::from(sym);
        match sym {
            0..=143 => self.code(0x30 + s, 8),
            144..=255 => self.code(0x190 + s - 144, 9),
            256..=279 => self.code(s - 256, 7),
            _ => self.code(0xC0 + s - 280, 8),
        }
    }

    fn copy(&mut self, len: usize, dist: usize) {
        let l = LENGTH_BASE
            .iter()
            .rposition(|&b| usize::from(b) <= len)
            .unwrap_or(0);
        self.symbol(257 + l as u16);
        let extra = len - usize::from(LENGTH_BASE[l]);
        self.bits(extra as u32, u32::from(LENGTH_EXTRA[l]));
        let d = DIST_BASE
            .iter()
            .rposition(|&b| usize::from(b) <= dist)
            .unwrap_or(0);
        self.code(d as u32, 5);
        let extra = dist - usize::from(DIST_BASE[d]);
        self.bits(extra as u32, u32::from(DIST_EXTRA[d]));
    }
}

/// `data` as one final deflate block with the fixed Huffman codes: greedy
/// LZ77 with one candidate per 3-byte hash (the latest position).
pub fn deflate_fixed(data: &[u8]) -> Vec<u8> {
    const HASH_BITS: u32 = 15;
    let hash = |i: usize| {
        let v = u32::from(data[i]) << 16 | u32::from(data[i + 1]) << 8 | u32::from(data[i + 2]);
        (v.wrapping_mul(2_654_435_761) >> (32 - HASH_BITS)) as usize
    };
    let mut head = vec![usize::MAX; 1 << HASH_BITS];
    let mut w = BitWriter {
        out: Vec::with_capacity(data.len() / 8 + 16),
        acc: 0,
        n: 0,
    };
    w.bits(1, 1); // BFINAL
    w.bits(1, 2); // BTYPE = 01, fixed Huffman codes
    let mut i = 0;
    while i < data.len() {
        let mut len = 0;
        let mut dist = 0;
        if i + 3 <= data.len() {
            let h = hash(i);
            let cand = head[h];
            head[h] = i;
            if cand != usize::MAX && i - cand <= WINDOW {
                let limit = (data.len() - i).min(MAX_MATCH);
                while len < limit && data[cand + len] == data[i + len] {
                    len += 1;
                }
                dist = i - cand;
            }
        }
        if len >= 3 {
            w.copy(len, dist);
            for j in i + 1..(i + len).min(data.len().saturating_sub(2)) {
                head[hash(j)] = j;
            }
            i += len;
        } else {
            w.symbol(u16::from(data[i]));
            i += 1;
        }
    }
    w.symbol(256);
    w.finish()
}

/// `data` as a zlib stream: the fixed-code block of [`deflate_fixed`], or
/// stored blocks ([`zlib_stored`]) if those are shorter.
pub fn zlib(data: &[u8]) -> Vec<u8> {
    let mut out = vec![0x78, 0x01];
    out.extend(deflate_fixed(data));
    out.extend_from_slice(&adler32(data).to_be_bytes());
    let stored = zlib_stored(data);
    if stored.len() < out.len() {
        stored
    } else {
        out
    }
}

fn chunk(out: &mut Vec<u8>, kind: &[u8; 4], data: &[u8]) {
    out.extend_from_slice(&(data.len() as u32).to_be_bytes());
    let start = out.len();
    out.extend_from_slice(kind);
    out.extend_from_slice(data);
    let crc = crc32(&out[start..]);
    out.extend_from_slice(&crc.to_be_bytes());
}

/// Encodes a `width` x `height` RGB image (`rgb` holds 3 bytes per pixel,
/// rows top to bottom) as a PNG file.
pub fn encode_rgb(width: u32, height: u32, rgb: &[u8]) -> Result<Vec<u8>, String> {
    let row = 3 * width as usize;
    if width == 0 || height == 0 || rgb.len() != row * height as usize {
        return Err(format!(
            "PNG: {} bytes do not make a {width} x {height} RGB image",
            rgb.len()
        ));
    }
    let mut raw = Vec::with_capacity((row + 1) * height as usize);
    for line in rgb.chunks_exact(row) {
        raw.push(0); // filter type 0: the row as it is
        raw.extend_from_slice(line);
    }
    let mut ihdr = Vec::with_capacity(13);
    ihdr.extend_from_slice(&width.to_be_bytes());
    ihdr.extend_from_slice(&height.to_be_bytes());
    // Bit depth 8, colour type 2 (RGB), deflate, filter method 0, no interlace.
    ihdr.extend_from_slice(&[8, 2, 0, 0, 0]);
    let mut out = SIGNATURE.to_vec();
    chunk(&mut out, b"IHDR", &ihdr);
    chunk(&mut out, b"IDAT", &zlib(&raw));
    chunk(&mut out, b"IEND", &[]);
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn checksums_match_published_values() {
        // The standard check value of CRC-32 and the RFC 1950 example.
        assert_eq!(crc32(b"123456789"), 0xCBF4_3926);
        assert_eq!(crc32(b"IEND"), 0xAE42_6082);
        assert_eq!(adler32(b"Wikipedia"), 0x11E6_0398);
        assert_eq!(adler32(b""), 1);
        // Long input: exercises the modulo of every 5552-byte chunk.
        let long = vec![0xFFu8; 100_000];
        let (mut a, mut b) = (1u64, 0u64);
        for &x in &long {
            a = (a + u64::from(x)) % 65_521;
            b = (b + a) % 65_521;
        }
        assert_eq!(adler32(&long), ((b << 16) | a) as u32);
    }

    #[test]
    fn stored_blocks_split_at_65535_bytes() {
        let data = vec![7u8; STORED_BLOCK_MAX + 10];
        let z = zlib_stored(&data);
        // Header, two block headers of 5 bytes, data, Adler-32.
        assert_eq!(z.len(), 2 + 5 + 5 + data.len() + 4);
        assert_eq!(&z[..3], &[0x78, 0x01, 0x00]);
        assert_eq!(u16::from_le_bytes([z[3], z[4]]), 65_535);
        let second = 2 + 5 + STORED_BLOCK_MAX;
        assert_eq!(z[second], 1);
        assert_eq!(u16::from_le_bytes([z[second + 1], z[second + 2]]), 10);
        assert_eq!(
            zlib_stored(&[]),
            [0x78, 0x01, 1, 0, 0, 0xFF, 0xFF, 0, 0, 0, 1]
        );
        assert!(encode_rgb(2, 2, &[0; 11]).is_err());
    }

    #[test]
    fn fixed_codes_of_a_short_input() {
        // "a" then end of block: 1 (BFINAL), 01 (fixed, LSB first: 1, 0),
        // 'a' = 0x30 + 97 = 0x91 in 8 bits MSB first, 256 = 0000000.
        // Bits in stream order: 1 1 0 | 1 0 0 1 0 0 0 1 | 0 0 0 0 0 0 0.
        assert_eq!(deflate_fixed(b"a"), [0x4B, 0x04, 0x00]);
        // A run: literal 'x', then a copy of length 9 at distance 1.
        let run = deflate_fixed(&[b'x'; 10]);
        assert!(run.len() < 10, "{run:?}");
        // xorshift64 bytes have no repeats to find: zlib stores them.
        let mut state = 0x9E37_79B9_7F4A_7C15u64;
        let noise: Vec<u8> = (0..1000)
            .map(|_| {
                state ^= state << 13;
                state ^= state >> 7;
                state ^= state << 17;
                (state >> 32) as u8
            })
            .collect();
        assert_eq!(zlib(&noise), zlib_stored(&noise));
    }
}
