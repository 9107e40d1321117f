//! Independent readers for the figures talus writes: a PNG decoder for
//! zlib streams of stored and fixed-Huffman deflate blocks (signature,
//! chunk CRCs, Adler-32, filter-0 rows) and a small XML well-formedness parser for SVG. Written here,
//! from the PNG and XML specifications, so that the tests do not trust
//! the encoder they check.

#![allow(dead_code)]

/// A decoded 8-bit RGB PNG.
pub struct Png {
    pub width: usize,
    pub height: usize,
    /// 3 bytes per pixel, rows top to bottom.
    pub rgb: Vec<u8>,
}

fn crc32(bytes: &[u8]) -> u32 {
    // Bitwise CRC-32 (ISO 3309), table-free.
    let mut c = !0u32;
    for &b in bytes {
        c ^= b as u32;
        for _ in 0..8 {
            c = if c & 1 == 1 {
                (c >> 1) ^ 0xEDB8_8320
            } else {
                c >> 1
            };
        }
    }
    !c
}

fn adler32(bytes: &[u8]) -> u32 {
    let (mut a, mut b) = (1u64, 0u64);
    for &x in bytes {
        a = (a + x as u64) % 65_521;
        b = (b + a) % 65_521;
    }
    ((b << 16) | a) as u32
}

fn be32(b: &[u8]) -> u32 {
    u32::from_be_bytes([b[0], b[1], b[2], b[3]])
}

/// Reads a deflate stream least significant bit first.
struct Bits<'a> {
    data: &'a [u8],
    pos: usize,
}

impl Bits<'_> {
    fn bit(&mut self) -> Result<u32, String> {
        let byte = *self
            .data
            .get(self.pos / 8)
            .ok_or("deflate stream ends early")?;
        let b = (byte >> (self.pos % 8)) & 1;
        self.pos += 1;
        Ok(b as u32)
    }

    /// `n` bits as a number, first bit least significant (extra bits).
    fn number(&mut self, n: u32) -> Result<u32, String> {
        let mut v = 0;
        for k in 0..n {
            v |= self.bit()? << k;
        }
        Ok(v)
    }

    /// `n` bits of a Huffman code, first bit most significant.
    fn code(&mut self, n: u32) -> Result<u32, String> {
        let mut v = 0;
        for _ in 0..n {
            v = v << 1 | self.bit()?;
        }
        Ok(v)
    }

    /// A literal/length symbol of the fixed code (RFC 1951, 3.2.6).
    fn fixed_symbol(&mut self) -> Result<u32, String> {
        let c7 = self.code(7)?;
        if c7 <= 0b001_0111 {
            return Ok(256 + c7);
        }
        let c8 = c7 << 1 | self.bit()?;
        match c8 {
            0x30..=0xBF => Ok(c8 - 0x30),
            0xC0..=0xC7 => Ok(280 + c8 - 0xC0),
            _ => Ok(144 + (c8 << 1 | self.bit()?) - 0x190),
        }
    }
}

/// Length of length symbol `sym` (257..=285), reading its extra bits.
fn length(bits: &mut Bits, sym: u32) -> Result<usize, String> {
    let s = (sym - 257) as usize;
    match s {
        0..=7 => Ok(3 + s),
        28 => Ok(258),
        8..=27 => {
            let extra = (s / 4 - 1) as u32;
            let base = 3 + (4 << extra) + (s % 4) * (1 << extra);
            Ok(base + bits.number(extra)? as usize)
        }
        _ => Err(format!("bad length symbol {sym}")),
    }
}

/// Distance of distance code `d` (0..=29), reading its extra bits.
fn distance(bits: &mut Bits, d: u32) -> Result<usize, String> {
    let d = d as usize;
    match d {
        0..=3 => Ok(1 + d),
        4..=29 => {
            let extra = (d / 2 - 1) as u32;
            let base = 1 + (2 << extra) + (d % 2) * (1 << extra);
            Ok(base + bits.number(extra)? as usize)
        }
        _ => Err(format!("bad distance code {d}")),
    }
}

/// Inflates a zlib stream of stored and fixed-Huffman blocks (the two
/// kinds talus writes) and checks its Adler-32.
pub fn inflate(z: &[u8]) -> Result<Vec<u8>, String> {
    if z.len() < 6 || (u16::from(z[0]) << 8 | u16::from(z[1])) % 31 != 0 || z[0] & 0x0F != 8 {
        return Err("bad zlib header".into());
    }
    let mut bits = Bits {
        data: &z[2..],
        pos: 0,
    };
    let mut out: Vec<u8> = Vec::new();
    loop {
        let last = bits.bit()? == 1;
        match bits.number(2)? {
            0 => {
                let at = bits.pos.div_ceil(8);
                let b = &bits.data[at..];
                let len = u16::from_le_bytes([b[0], b[1]]);
                let nlen = u16::from_le_bytes([b[2], b[3]]);
                if len != !nlen {
                    return Err("LEN and NLEN disagree".into());
                }
                out.extend_from_slice(b.get(4..4 + len as usize).ok_or("truncated stored block")?);
                bits.pos = 8 * (at + 4 + len as usize);
            }
            1 => loop {
                let sym = bits.fixed_symbol()?;
                match sym {
                    0..=255 => out.push(sym as u8),
                    256 => break,
                    _ => {
                        let len = length(&mut bits, sym)?;
                        let d = bits.code(5)?;
                        let dist = distance(&mut bits, d)?;
                        if dist > out.len() {
                            return Err(format!("distance {dist} before the start"));
                        }
                        for _ in 0..len {
                            out.push(out[out.len() - dist]);
                        }
                    }
                }
            },
            t => return Err(format!("block type {t} (talus writes 0 and 1 only)")),
        }
        if last {
            break;
        }
    }
    let at = 2 + bits.pos.div_ceil(8);
    let check = z.get(at..at + 4).ok_or("no Adler-32")?;
    if be32(check) != adler32(&out) {
        return Err("Adler-32 mismatch".into());
    }
    if at + 4 != z.len() {
        return Err("bytes after the zlib stream".into());
    }
    Ok(out)
}

/// Decodes `bytes`, checking the signature, every chunk's CRC, IHDR
/// (8-bit RGB, no interlace), the zlib stream and the row filters.
pub fn decode(bytes: &[u8]) -> Result<Png, String> {
    if bytes.get(..8) != Some(&[0x89, b'P', b'N', b'G', 13, 10, 26, 10][..]) {
        return Err("bad PNG signature".into());
    }
    let mut at = 8;
    let (mut ihdr, mut idat, mut ended) = (None, Vec::new(), false);
    while at < bytes.len() {
        let len = be32(&bytes[at..]) as usize;
        let kind = &bytes[at + 4..at + 8];
        let data = bytes.get(at + 8..at + 8 + len).ok_or("truncated chunk")?;
        let crc = be32(bytes.get(at + 8 + len..at + 12 + len).ok_or("no CRC")?);
        if crc != crc32(&bytes[at + 4..at + 8 + len]) {
            return Err(format!("CRC mismatch in {}", String::from_utf8_lossy(kind)));
        }
        match kind {
            b"IHDR" => ihdr = Some(data.to_vec()),
            b"IDAT" => idat.extend_from_slice(data),
            b"IEND" => ended = true,
            _ => {}
        }
        at += 12 + len;
    }
    let ihdr = ihdr.ok_or("no IHDR")?;
    if !ended {
        return Err("no IEND".into());
    }
    let (width, height) = (be32(&ihdr[0..]) as usize, be32(&ihdr[4..]) as usize);
    if ihdr[8..13] != [8, 2, 0, 0, 0] {
        return Err(format!(
            "not 8-bit RGB without interlace: {:?}",
            &ihdr[8..13]
        ));
    }
    let raw = inflate(&idat)?;
    if raw.len() != height * (3 * width + 1) {
        return Err(format!(
            "{} bytes of rows for {width} x {height}",
            raw.len()
        ));
    }
    let mut rgb = Vec::with_capacity(3 * width * height);
    for row in raw.chunks_exact(3 * width + 1) {
        if row[0] != 0 {
            return Err(format!("row filter {} (only 0 expected)", row[0]));
        }
        rgb.extend_from_slice(&row[1..]);
    }
    Ok(Png { width, height, rgb })
}

/// An XML element: name, attributes, children.
#[derive(Debug, Clone)]
pub struct Element {
    pub name: String,
    pub attrs: Vec<(String, String)>,
    pub children: Vec<Element>,
    pub text: String,
}

impl Element {
    pub fn attr(&self, key: &str) -> Option<&str> {
        self.attrs
            .iter()
            .find(|(k, _)| k == key)
            .map(|(_, v)| v.as_str())
    }

    /// Every element of the tree, depth first.
    pub fn walk(&self) -> Vec<&Element> {
        let mut out = vec![self];
        for c in &self.children {
            out.extend(c.walk());
        }
        out
    }
}

fn unescape(s: &str) -> Result<String, String> {
    let mut out = String::new();
    let mut rest = s;
    while let Some(i) = rest.find('&') {
        out.push_str(&rest[..i]);
        let end = rest[i..].find(';').ok_or("unterminated entity")? + i;
        out.push(match &rest[i + 1..end] {
            "amp" => '&',
            "lt" => '<',
            "gt" => '>',
            "quot" => '"',
            "apos" => '\'',
            e => return Err(format!("unknown entity &{e};")),
        });
        rest = &rest[end + 1..];
    }
    out.push_str(rest);
    Ok(out)
}

/// Parses an XML document (declaration, elements, attributes in quotes,
/// text, the five predefined entities); fails on anything ill-formed.
pub fn parse_xml(doc: &str) -> Result<Element, String> {
    let mut s = doc.trim_start();
    if let Some(rest) = s.strip_prefix("<?xml") {
        s = rest[rest.find("?>").ok_or("unterminated declaration")? + 2..].trim_start();
    }
    let (root, rest) = element(s)?;
    if !rest.trim().is_empty() {
        return Err("content after the root element".into());
    }
    Ok(root)
}

fn name_end(s: &str) -> usize {
    s.find(|c: char| !(c.is_alphanumeric() || "-_:.".contains(c)))
        .unwrap_or(s.len())
}

fn element(s: &str) -> Result<(Element, &str), String> {
    let s = s.strip_prefix('<').ok_or("expected '<'")?;
    let n = name_end(s);
    if n == 0 {
        return Err("empty element name".into());
    }
    let mut e = Element {
        name: s[..n].to_string(),
        attrs: Vec::new(),
        children: Vec::new(),
        text: String::new(),
    };
    let mut s = &s[n..];
    loop {
        s = s.trim_start();
        if let Some(rest) = s.strip_prefix("/>") {
            return Ok((e, rest));
        }
        if let Some(rest) = s.strip_prefix('>') {
            s = rest;
            break;
        }
        let k = name_end(s);
        if k == 0 {
            return Err(format!("bad attribute in <{}>", e.name));
        }
        let key = s[..k].to_string();
        let rest = s[k..]
            .trim_start()
            .strip_prefix('=')
            .ok_or("expected '='")?;
        let rest = rest.trim_start();
        let q = rest
            .chars()
            .next()
            .filter(|c| *c == '"' || *c == '\'')
            .ok_or("unquoted attribute")?;
        let end = rest[1..].find(q).ok_or("unterminated attribute")? + 1;
        let value = &rest[1..end];
        if value.contains('<') {
            return Err("'<' in an attribute".into());
        }
        if e.attrs.iter().any(|(a, _)| *a == key) {
            return Err(format!("attribute {key} twice"));
        }
        e.attrs.push((key, unescape(value)?));
        s = &rest[end + 1..];
    }
    loop {
        let lt = s.find('<').ok_or(format!("<{}> is not closed", e.name))?;
        e.text.push_str(&unescape(&s[..lt])?);
        s = &s[lt..];
        if let Some(rest) = s.strip_prefix("</") {
            let n = name_end(rest);
            if rest[..n] != e.name {
                return Err(format!("</{}> closes <{}>", &rest[..n], e.name));
            }
            let rest = rest[n..]
                .trim_start()
                .strip_prefix('>')
                .ok_or("expected '>'")?;
            return Ok((e, rest));
        }
        let (child, rest) = element(s)?;
        e.children.push(child);
        s = rest;
    }
}
