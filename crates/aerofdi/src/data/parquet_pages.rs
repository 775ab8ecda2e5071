//! The page headers of a Parquet file, checked before the `parquet` crate decodes them.
//!
//! The crate allocates a page's declared uncompressed size before it decompresses the page, so
//! a few damaged header bytes make it allocate gigabytes and end the process (a 1.2 kB file
//! declared 1.7 GB; found by fuzzing). The crate keeps its header type private, so this walks
//! each column chunk's pages itself: it reads the three sizes of every page header (Thrift
//! compact protocol, every other field skipped with bounds) and refuses a header that no valid
//! page has: a page larger than its column chunk, a negative size, or an uncompressed size that
//! the chunk's codec cannot produce from the compressed bytes.

use std::fs::File;
use std::io::{Read, Seek, SeekFrom};
use std::path::Path;

use parquet::basic::Compression;
use parquet::file::metadata::ParquetMetaData;

use crate::data::unreadable;
use crate::error::{Error, Result};

/// At most this many bytes out per compressed byte from Snappy: its densest element, a 3-byte
/// copy, produces 64 bytes (21.3 : 1); data page v2 levels are stored 1 : 1.
const SNAPPY_MAX_RATIO: u64 = 22;

/// A page header is first read from this many bytes, then from [`LONGEST_HEADER`].
const HEADER_READ: u64 = 4096;

/// No page header of a readable column is longer (statistics of numbers are a few bytes).
const LONGEST_HEADER: u64 = 1 << 20;

/// Nesting deeper than this in a page header is damage, not data.
const MAX_DEPTH: u32 = 32;

/// Checks every page header of the `columns` (indices in the schema) of every row group; call
/// it after `check_footer`.
pub(crate) fn check_pages(
    path: &Path,
    file: &File,
    meta: &ParquetMetaData,
    columns: &[usize],
) -> Result<()> {
    let damaged = |message: String| unreadable(path, format!("damaged Parquet file: {message}"));
    let file_len = file.metadata().map_err(|e| Error::io(path, e))?.len();
    let mut file = file;
    for (g, group) in meta.row_groups().iter().enumerate() {
        for &c in columns {
            let Some(chunk) = group.columns().get(c) else {
                continue;
            };
            let name = chunk.column_path().string();
            let at =
                |what: String| format!("row group {} (from 1), column `{name}`: {what}", g + 1);
            // The crate's own range of the chunk: it asserts that neither is negative, which
            // `check_footer` has made sure of.
            let (start, len) = chunk.byte_range();
            let end = start.saturating_add(len);
            if end > file_len {
                return Err(damaged(at(format!(
                    "the column chunk spans bytes {start}..{end}, past the end of the \
                     {file_len}-byte file"
                ))));
            }
            let codec = chunk.compression();
            let mut pos = start;
            while pos < end {
                let header = read_header(&mut file, pos, end).map_err(|e| Error::io(path, e))?;
                let header = header
                    .map_err(|what| damaged(at(format!("page header at byte {pos}: {what}"))))?;
                let data_start = pos + header.len;
                let room = end - data_start.min(end);
                if let Some(what) = implausible(codec, &header, room) {
                    return Err(damaged(at(format!("the page at byte {pos} {what}"))));
                }
                let compressed = header.compressed as u64;
                pos = data_start + compressed;
            }
        }
    }
    Ok(())
}

/// What is wrong with the sizes of a page of a `codec` column chunk that has `room` bytes left
/// after the header, if anything.
fn implausible(codec: Compression, page: &PageSizes, room: u64) -> Option<String> {
    let (compressed, uncompressed) = (page.compressed, page.uncompressed);
    if compressed < 0 || uncompressed < 0 || compressed as u64 > room {
        return Some(format!(
            "declares {compressed} compressed and {uncompressed} uncompressed bytes, with \
             {room} bytes left in its column chunk"
        ));
    }
    // An uncompressed page is used as it is read; other codecs are not built in, and the
    // crate refuses them by name.
    let most = match codec {
        Compression::SNAPPY => SNAPPY_MAX_RATIO * compressed as u64,
        _ => return None,
    };
    (uncompressed as u64 > most).then(|| {
        format!(
            "declares {uncompressed} uncompressed bytes from {compressed} {codec} bytes, more \
             than {codec} can produce"
        )
    })
}

/// The sizes of one page header and its length in bytes.
#[derive(Debug, PartialEq)]
struct PageSizes {
    len: u64,
    uncompressed: i32,
    compressed: i32,
}

/// Reads the page header at `pos` (ending before `end`): an I/O error, or the header or what is
/// wrong with it.
fn read_header(
    file: &mut &File,
    pos: u64,
    end: u64,
) -> std::io::Result<std::result::Result<PageSizes, String>> {
    let mut want = HEADER_READ.min(end - pos);
    loop {
        file.seek(SeekFrom::Start(pos))?;
        let mut bytes = Vec::with_capacity(want as usize);
        file.take(want).read_to_end(&mut bytes)?;
        match page_sizes(&bytes) {
            Err(Damage::Truncated) if want < LONGEST_HEADER.min(end - pos) => {
                want = LONGEST_HEADER.min(end - pos);
            }
            Err(Damage::Truncated) => {
                return Ok(Err(format!(
                    "cut off or longer than {} bytes",
                    want.max(bytes.len() as u64)
                )));
            }
            Err(Damage::Invalid(what)) => return Ok(Err(what.to_string())),
            Ok(sizes) => return Ok(Ok(sizes)),
        }
    }
}

/// Why a page header could not be read.
#[derive(Debug, PartialEq)]
enum Damage {
    /// The bytes end inside the header.
    Truncated,
    /// No valid header has these bytes.
    Invalid(&'static str),
}

/// The sizes of the `PageHeader` struct at the start of `bytes` (fields 2 and 3; field 1, the
/// page type, must be there too).
fn page_sizes(bytes: &[u8]) -> std::result::Result<PageSizes, Damage> {
    let mut r = Compact { bytes, pos: 0 };
    let (mut kind, mut uncompressed, mut compressed) = (None, None, None);
    let mut last = 0i16;
    while let Some((ty, id)) = r.field(&mut last)? {
        match (id, ty) {
            (1, I32) => kind = Some(r.i32()?),
            (2, I32) => uncompressed = Some(r.i32()?),
            (3, I32) => compressed = Some(r.i32()?),
            (1..=3, _) => return Err(Damage::Invalid("a page size is not an integer")),
            _ => r.skip(ty, 0)?,
        }
    }
    match (kind, uncompressed, compressed) {
        (Some(_), Some(uncompressed), Some(compressed)) => Ok(PageSizes {
            len: r.pos as u64,
            uncompressed,
            compressed,
        }),
        _ => Err(Damage::Invalid("the page type or a page size is missing")),
    }
}

// Thrift compact protocol type codes.
const BOOL_TRUE: u8 = 1;
const BOOL_FALSE: u8 = 2;
const BYTE: u8 = 3;
const I16: u8 = 4;
const I32: u8 = 5;
const I64: u8 = 6;
const DOUBLE: u8 = 7;
const BINARY: u8 = 8;
const LIST: u8 = 9;
const SET: u8 = 10;
const MAP: u8 = 11;
const STRUCT: u8 = 12;
const UUID: u8 = 13;

/// A reader of the Thrift compact protocol over bytes, bounded: every read checks the length.
struct Compact<'a> {
    bytes: &'a [u8],
    pos: usize,
}

impl Compact<'_> {
    fn byte(&mut self) -> std::result::Result<u8, Damage> {
        let b = *self.bytes.get(self.pos).ok_or(Damage::Truncated)?;
        self.pos += 1;
        Ok(b)
    }

    fn advance(&mut self, n: u64) -> std::result::Result<(), Damage> {
        let left = (self.bytes.len() - self.pos) as u64;
        if n > left {
            return Err(Damage::Truncated);
        }
        self.pos += n as usize;
        Ok(())
    }

    fn varint(&mut self) -> std::result::Result<u64, Damage> {
        let mut value = 0u64;
        for shift in (0..64).step_by(7) {
            let b = self.byte()?;
            value |= u64::from(b & 0x7f) << shift;
            if b & 0x80 == 0 {
                return Ok(value);
            }
        }
        Err(Damage::Invalid(
            "a variable-length integer is longer than 10 bytes",
        ))
    }

    fn zigzag(&mut self) -> std::result::Result<i64, Damage> {
        let n = self.varint()?;
        Ok((n >> 1) as i64 ^ -((n & 1) as i64))
    }

    fn i32(&mut self) -> std::result::Result<i32, Damage> {
        i32::try_from(self.zigzag()?)
            .map_err(|_| Damage::Invalid("a 32-bit integer is out of range"))
    }

    /// The next field's type and id, or `None` at the struct's end; `last` is the previous id.
    fn field(&mut self, last: &mut i16) -> std::result::Result<Option<(u8, i16)>, Damage> {
        let b = self.byte()?;
        if b == 0 {
            return Ok(None);
        }
        let delta = i16::from(b >> 4);
        let id = if delta == 0 {
            i16::try_from(self.zigzag()?)
                .map_err(|_| Damage::Invalid("a field id is out of range"))?
        } else {
            last.checked_add(delta)
                .ok_or(Damage::Invalid("a field id is out of range"))?
        };
        *last = id;
        Ok(Some((b & 0x0f, id)))
    }

    /// Skips a value of type `ty` (a field's: booleans carry their value in the type).
    fn skip(&mut self, ty: u8, depth: u32) -> std::result::Result<(), Damage> {
        match ty {
            BOOL_TRUE | BOOL_FALSE => Ok(()),
            _ => self.skip_value(ty, depth),
        }
    }

    /// Skips a value of type `ty` as stored in a container (booleans are one byte there).
    fn skip_value(&mut self, ty: u8, depth: u32) -> std::result::Result<(), Damage> {
        if depth > MAX_DEPTH {
            return Err(Damage::Invalid("nested deeper than any page header"));
        }
        match ty {
            BOOL_TRUE | BOOL_FALSE | BYTE => self.advance(1),
            I16 | I32 | I64 => self.varint().map(drop),
            DOUBLE => self.advance(8),
            UUID => self.advance(16),
            BINARY => {
                let n = self.varint()?;
                self.advance(n)
            }
            LIST | SET => {
                let b = self.byte()?;
                let n = match u64::from(b >> 4) {
                    15 => self.varint()?,
                    n => n,
                };
                // Every element takes at least one byte: running out ends the loop.
                for _ in 0..n {
                    self.skip_value(b & 0x0f, depth + 1)?;
                }
                Ok(())
            }
            MAP => {
                let n = self.varint()?;
                if n > 0 {
                    let types = self.byte()?;
                    for _ in 0..n {
                        self.skip_value(types >> 4, depth + 1)?;
                        self.skip_value(types & 0x0f, depth + 1)?;
                    }
                }
                Ok(())
            }
            STRUCT => {
                let mut last = 0;
                while let Some((ty, _)) = self.field(&mut last)? {
                    self.skip(ty, depth + 1)?;
                }
                Ok(())
            }
            _ => Err(Damage::Invalid("an unknown Thrift type")),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A compact-protocol i32 field with id delta 1.
    fn i32_field(value: i32) -> Vec<u8> {
        let mut out = vec![0x10 | I32];
        let mut n = ((value << 1) ^ (value >> 31)) as u32 as u64;
        loop {
            let b = (n & 0x7f) as u8;
            n >>= 7;
            if n == 0 {
                out.push(b);
                return out;
            }
            out.push(b | 0x80);
        }
    }

    fn header(kind: i32, uncompressed: i32, compressed: i32, tail: &[u8]) -> Vec<u8> {
        let mut h = [
            i32_field(kind),
            i32_field(uncompressed),
            i32_field(compressed),
        ]
        .concat();
        h.extend_from_slice(tail);
        h.push(0);
        h
    }

    #[test]
    fn sizes_of_a_header_with_nested_fields() {
        // Field 5 (delta 2): a struct with an i32, a binary of 3 bytes and a list of 2 bools.
        let nested = [
            0x20 | STRUCT,
            0x10 | I32,
            0x08,
            0x10 | BINARY,
            3,
            1,
            2,
            3,
            0x10 | LIST,
            0x20 | BOOL_TRUE,
            1,
            0,
            0,
        ];
        let h = header(0, 300, 120, &nested);
        assert_eq!(
            page_sizes(&h),
            Ok(PageSizes {
                len: h.len() as u64,
                uncompressed: 300,
                compressed: 120
            })
        );
        // Every prefix is a truncated header, never an invalid one or a panic.
        for cut in 0..h.len() {
            assert_eq!(
                page_sizes(&h[..cut]),
                Err(Damage::Truncated),
                "cut at {cut}"
            );
        }
    }

    #[test]
    fn damaged_headers_are_refused() {
        // No page type.
        assert!(matches!(page_sizes(&[0]), Err(Damage::Invalid(_))));
        // A size that is not an integer.
        assert!(matches!(
            page_sizes(&[0x10 | I32, 0, 0x10 | DOUBLE]),
            Err(Damage::Invalid(_))
        ));
        // Nesting without end.
        let deep: Vec<u8> = std::iter::repeat_n(0x10 | STRUCT, 100).collect();
        let mut h = i32_field(0);
        h.extend(deep);
        assert!(matches!(page_sizes(&h), Err(Damage::Invalid(_))));
        // A binary that claims more bytes than exist is truncated, not allocated.
        let mut h = i32_field(0);
        h.extend([0x40 | BINARY, 0xff, 0xff, 0xff, 0xff, 0x0f]);
        assert_eq!(page_sizes(&h), Err(Damage::Truncated));
        // An unknown type.
        assert!(matches!(page_sizes(&[0x4e]), Err(Damage::Invalid(_))));
    }

    #[test]
    fn sizes_that_no_page_has() {
        let page = |uncompressed, compressed| PageSizes {
            len: 10,
            uncompressed,
            compressed,
        };
        assert_eq!(
            implausible(Compression::SNAPPY, &page(2200, 100), 100),
            None
        );
        let too_dense = implausible(Compression::SNAPPY, &page(2201, 100), 100).unwrap();
        assert!(
            too_dense.contains("2201 uncompressed bytes from 100"),
            "{too_dense}"
        );
        // Uncompressed pages are not allocated by their declared size.
        assert_eq!(
            implausible(Compression::UNCOMPRESSED, &page(1 << 30, 100), 100),
            None
        );
        assert!(implausible(Compression::SNAPPY, &page(100, 101), 100).is_some());
        assert!(implausible(Compression::SNAPPY, &page(-1, 10), 100).is_some());
        assert!(implausible(Compression::UNCOMPRESSED, &page(10, -1), 100).is_some());
    }

    #[test]
    fn the_pages_of_a_written_file_pass() {
        let dir = std::env::temp_dir().join(format!("aerofdi-pages-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("f.parquet");
        let time: Vec<f64> = (0..5000).map(|k| k as f64 * 0.1).collect();
        let a: Vec<f64> = time
            .iter()
            .map(|t| if *t > 100.0 { t.sin() } else { f64::NAN })
            .collect();
        crate::data::parquet::write(&path, "t", &time, &["a".to_string()], &[a]).unwrap();
        let file = File::open(&path).unwrap();
        let reader =
            parquet::file::reader::SerializedFileReader::new(file.try_clone().unwrap()).unwrap();
        use parquet::file::reader::FileReader;
        check_pages(&path, &file, reader.metadata(), &[0, 1]).unwrap();
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
