//! CDR, the wire encoding of ROS 2 messages (OMG CDR, little-endian, as rmw writes it): a
//! 4-byte encapsulation header `00 01 00 00`, then each primitive aligned to its own size,
//! counted from the end of the header; strings as a `u32` length that includes the
//! terminating NUL, the bytes and the NUL; sequences as a `u32` count and the elements.

/// The encapsulation header of little-endian plain CDR (`CDR_LE`).
pub const CDR_LE_HEADER: [u8; 4] = [0x00, 0x01, 0x00, 0x00];

/// Why CDR bytes could not be decoded.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum CdrError {
    /// The message ended before a field did.
    #[error("the message ends at byte {len}, inside a field that needs {needed} bytes at {at}")]
    Short {
        /// Bytes in the message (header included).
        len: usize,
        /// Where the field starts (from the start of the message).
        at: usize,
        /// The field's size.
        needed: usize,
    },
    /// The encapsulation header is not little-endian plain CDR.
    #[error("encapsulation header {found:02x?} is not CDR_LE (00 01 00 00)")]
    Encapsulation {
        /// The first bytes found.
        found: Vec<u8>,
    },
    /// A string is not NUL-terminated UTF-8.
    #[error("string at byte {at} is not NUL-terminated UTF-8")]
    BadString {
        /// Where the string's length starts.
        at: usize,
    },
    /// A sequence claims more elements than the bytes left could hold.
    #[error("sequence at byte {at} claims {count} elements, more than the message holds")]
    BadLength {
        /// Where the count starts.
        at: usize,
        /// The count read.
        count: u32,
    },
}

/// Writes one CDR message: create, write the fields in order, take the bytes.
#[derive(Debug, Clone)]
pub struct CdrWriter {
    buf: Vec<u8>,
}

impl Default for CdrWriter {
    fn default() -> Self {
        Self::new()
    }
}

impl CdrWriter {
    /// A message holding only the encapsulation header.
    #[must_use]
    pub fn new() -> Self {
        let mut buf = Vec::with_capacity(128);
        buf.extend_from_slice(&CDR_LE_HEADER);
        Self { buf }
    }

    /// Empties the message for reuse (keeps the allocation; the header stays).
    pub fn clear(&mut self) {
        self.buf.truncate(CDR_LE_HEADER.len());
    }

    /// The bytes so far, header included.
    #[must_use]
    pub fn as_bytes(&self) -> &[u8] {
        &self.buf
    }

    /// The finished message.
    #[must_use]
    pub fn into_bytes(self) -> Vec<u8> {
        self.buf
    }

    fn align(&mut self, n: usize) {
        let offset = self.buf.len() - CDR_LE_HEADER.len();
        let pad = (n - offset % n) % n;
        self.buf.resize(self.buf.len() + pad, 0);
    }

    /// A `bool` (one byte, 0 or 1).
    pub fn bool(&mut self, v: bool) {
        self.buf.push(u8::from(v));
    }

    /// A `uint8`.
    pub fn u8(&mut self, v: u8) {
        self.buf.push(v);
    }

    /// An `int32`.
    pub fn i32(&mut self, v: i32) {
        self.align(4);
        self.buf.extend_from_slice(&v.to_le_bytes());
    }

    /// A `uint32`.
    pub fn u32(&mut self, v: u32) {
        self.align(4);
        self.buf.extend_from_slice(&v.to_le_bytes());
    }

    /// A `float64`.
    pub fn f64(&mut self, v: f64) {
        self.align(8);
        self.buf.extend_from_slice(&v.to_le_bytes());
    }

    /// A `string`.
    pub fn string(&mut self, s: &str) {
        self.u32(len_u32(s.len() + 1));
        self.buf.extend_from_slice(s.as_bytes());
        self.buf.push(0);
    }

    /// The element count of a sequence that follows.
    pub fn seq_len(&mut self, n: usize) {
        self.u32(len_u32(n));
    }
}

/// A length as CDR's `u32` (a message of 4 GiB is no message of fo's; saturates).
fn len_u32(n: usize) -> u32 {
    u32::try_from(n).unwrap_or(u32::MAX)
}

/// Reads one CDR message field by field.
#[derive(Debug, Clone)]
pub struct CdrReader<'a> {
    buf: &'a [u8],
    at: usize,
}

impl<'a> CdrReader<'a> {
    /// A reader of `buf`, after checking its encapsulation header.
    pub fn new(buf: &'a [u8]) -> Result<Self, CdrError> {
        match buf.get(..4) {
            Some(h) if h == CDR_LE_HEADER => Ok(Self { buf, at: 4 }),
            _ => Err(CdrError::Encapsulation {
                found: buf.iter().take(4).copied().collect(),
            }),
        }
    }

    fn take(&mut self, n: usize, align: usize) -> Result<&'a [u8], CdrError> {
        let offset = self.at - CDR_LE_HEADER.len();
        let start = self.at + (align - offset % align) % align;
        let end = start.checked_add(n).filter(|&e| e <= self.buf.len());
        let Some(end) = end else {
            return Err(CdrError::Short {
                len: self.buf.len(),
                at: start,
                needed: n,
            });
        };
        self.at = end;
        Ok(&self.buf[start..end])
    }

    fn array<const N: usize>(&mut self) -> Result<[u8; N], CdrError> {
        let bytes = self.take(N, N)?;
        let mut out = [0; N];
        out.copy_from_slice(bytes);
        Ok(out)
    }

    /// A `bool`.
    pub fn bool(&mut self) -> Result<bool, CdrError> {
        Ok(self.u8()? != 0)
    }

    /// A `uint8`.
    pub fn u8(&mut self) -> Result<u8, CdrError> {
        Ok(self.array::<1>()?[0])
    }

    /// An `int32`.
    pub fn i32(&mut self) -> Result<i32, CdrError> {
        Ok(i32::from_le_bytes(self.array()?))
    }

    /// A `uint32`.
    pub fn u32(&mut self) -> Result<u32, CdrError> {
        Ok(u32::from_le_bytes(self.array()?))
    }

    /// A `float64`.
    pub fn f64(&mut self) -> Result<f64, CdrError> {
        Ok(f64::from_le_bytes(self.array()?))
    }

    /// A `string`.
    pub fn string(&mut self) -> Result<String, CdrError> {
        let at = self.at;
        let n = self.u32()? as usize;
        if n == 0 {
            return Err(CdrError::BadString { at });
        }
        let bytes = self.take(n, 1)?;
        match bytes.split_last() {
            Some((0, text)) => std::str::from_utf8(text)
                .map(str::to_owned)
                .map_err(|_| CdrError::BadString { at }),
            _ => Err(CdrError::BadString { at }),
        }
    }

    /// The element count of a sequence whose elements take at least `min_size` bytes each,
    /// checked against the bytes left.
    pub fn seq_len(&mut self, min_size: usize) -> Result<usize, CdrError> {
        let at = self.at;
        let count = self.u32()?;
        let left = self.buf.len() - self.at;
        if (count as usize).saturating_mul(min_size.max(1)) > left {
            return Err(CdrError::BadLength { at, count });
        }
        Ok(count as usize)
    }

    /// Bytes not read yet.
    #[must_use]
    pub fn remaining(&self) -> usize {
        self.buf.len() - self.at
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn alignment_counts_from_after_the_header() {
        let mut w = CdrWriter::new();
        w.u8(7);
        w.f64(1.0);
        w.string("ab");
        w.bool(true);
        w.u32(5);
        let b = w.into_bytes();
        let mut want = vec![0, 1, 0, 0, 7, 0, 0, 0, 0, 0, 0, 0];
        want.extend_from_slice(&1.0f64.to_le_bytes());
        // "ab": length 3 (NUL included), then a, b, NUL; the bool; padding to 4; 5.
        want.extend_from_slice(&[3, 0, 0, 0, b'a', b'b', 0, 1, 5, 0, 0, 0]);
        assert_eq!(b, want);
        let mut r = CdrReader::new(&b).unwrap();
        assert_eq!(r.u8().unwrap(), 7);
        assert_eq!(r.f64().unwrap(), 1.0);
        assert_eq!(r.string().unwrap(), "ab");
        assert!(r.bool().unwrap());
        assert_eq!(r.u32().unwrap(), 5);
        assert_eq!(r.remaining(), 0);
    }

    #[test]
    fn bad_bytes_are_typed_errors() {
        assert!(matches!(
            CdrReader::new(&[0, 0, 0, 0]),
            Err(CdrError::Encapsulation { .. })
        ));
        let mut r = CdrReader::new(&[0, 1, 0, 0, 1, 2]).unwrap();
        assert!(matches!(r.f64(), Err(CdrError::Short { .. })));
        let mut r = CdrReader::new(&[0, 1, 0, 0, 2, 0, 0, 0, b'a', b'b']).unwrap();
        assert!(matches!(r.string(), Err(CdrError::BadString { .. })));
        let mut r = CdrReader::new(&[0, 1, 0, 0, 255, 255, 255, 255]).unwrap();
        assert!(matches!(r.seq_len(8), Err(CdrError::BadLength { .. })));
    }
}
