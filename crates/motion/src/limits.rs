//! Bounded reading: every file forcegen reads has a size limit for its kind, checked
//! before it is read when the file says its size and while it streams otherwise (a pipe,
//! a device: `/dev/zero` is refused at the limit, or at its first byte when the kind
//! is text or starts with a magic number).

use std::io::Read;
use std::path::Path;

use crate::error::{Error, Result};

/// The largest CSV file read: 1 GiB (ten million rows of a 1 kHz demonstration
/// with three axes are about 0.9 GB).
pub const MAX_CSV_BYTES: u64 = 1 << 30;
/// The largest MCAP bag read: 2 GiB (the bag is held in memory while it is read).
pub const MAX_BAG_BYTES: u64 = 2 << 30;

/// What a kind of file must look like from its first bytes on.
#[derive(Debug, Clone, Copy)]
pub enum Expect<'a> {
    /// Text: a NUL byte anywhere is an error naming its line and byte offset.
    Text,
    /// Binary with these first bytes: a file that does not start with them is not read
    /// further, and what was read is returned, for the caller's decoder to report.
    Magic(&'a [u8]),
}

/// `limit` as bytes and, from 1 MiB up, in MiB or GiB.
fn bytes(limit: u64) -> String {
    if limit >= 1 << 30 && limit.is_multiple_of(1 << 30) {
        format!("{limit} bytes ({} GiB)", limit >> 30)
    } else if limit >= 1 << 20 && limit.is_multiple_of(1 << 20) {
        format!("{limit} bytes ({} MiB)", limit >> 20)
    } else {
        format!("{limit} bytes")
    }
}

fn too_large(path: &Path, what: &str, limit: u64, size: Option<u64>) -> Error {
    let size = size.map(|s| format!(" ({s} bytes)")).unwrap_or_default();
    Error::Input {
        path: path.to_path_buf(),
        message: format!("the file{size} is larger than the limit of {} for {what}", bytes(limit)),
    }
}

/// Reads the file at `path`, at most `limit` bytes, as `what` (named in messages: "a CSV
/// file").
pub fn read_limited(path: &Path, limit: u64, what: &str, expect: Expect<'_>) -> Result<Vec<u8>> {
    let file = std::fs::File::open(path)
        .map_err(|source| Error::Io { path: path.to_path_buf(), source })?;
    if let Ok(meta) = file.metadata()
        && meta.is_file()
        && meta.len() > limit
    {
        return Err(too_large(path, what, limit, Some(meta.len())));
    }
    read_limited_from(file, path, limit, what, expect)
}

/// [`read_limited`] from any reader; `path` names it in messages.
pub fn read_limited_from<R: Read>(
    mut reader: R,
    path: &Path,
    limit: u64,
    what: &str,
    expect: Expect<'_>,
) -> Result<Vec<u8>> {
    let io = |source| Error::Io { path: path.to_path_buf(), source };
    let mut out = Vec::new();
    let mut chunk = vec![0u8; 64 << 10];
    let mut lines = 1u64;
    loop {
        let got = match reader.read(&mut chunk) {
            Ok(0) => return Ok(out),
            Ok(k) => k,
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => continue,
            Err(e) => return Err(io(e)),
        };
        let new = &chunk[..got];
        match expect {
            Expect::Text => {
                if let Some(i) = new.iter().position(|&b| b == 0) {
                    let line = lines + new[..i].iter().filter(|&&b| b == b'\n').count() as u64;
                    return Err(Error::Input {
                        path: path.to_path_buf(),
                        message: format!(
                            "line {line}: a NUL byte at byte {}: {what} is text, and this \
                             file is not",
                            out.len() + i
                        ),
                    });
                }
                lines += new.iter().filter(|&&b| b == b'\n').count() as u64;
            }
            Expect::Magic(magic) => {
                let before = out.len();
                if before < magic.len() {
                    let n = (magic.len() - before).min(got);
                    if new[..n] != magic[before..before + n] {
                        out.extend_from_slice(&new[..n]);
                        return Ok(out);
                    }
                }
            }
        }
        if out.len() as u64 + got as u64 > limit {
            return Err(too_large(path, what, limit, None));
        }
        out.extend_from_slice(new);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn limits_nul_bytes_and_magic() {
        let p = Path::new("in");
        let e =
            read_limited_from(&b"t,x\n1,2\n"[..], p, 4, "a CSV file", Expect::Text).unwrap_err();
        assert!(e.to_string().contains("limit of 4 bytes for a CSV file"), "{e}");
        let e =
            read_limited_from(&b"t\n1\n\0"[..], p, 100, "a CSV file", Expect::Text).unwrap_err();
        assert!(e.to_string().contains("line 3: a NUL byte at byte 4"), "{e}");
        let ok = read_limited_from(&b"t\n1\n"[..], p, 4, "a CSV file", Expect::Text).unwrap();
        assert_eq!(ok, b"t\n1\n");
        let zeros = std::io::repeat(0);
        let got = read_limited_from(zeros, p, 1 << 40, "a bag", Expect::Magic(b"MAGIC")).unwrap();
        assert_eq!(got, [0; 5]);
        let e = read_limited_from(
            std::io::repeat(b'M').take(1 << 20),
            p,
            1000,
            "a bag",
            Expect::Magic(b"MM"),
        )
        .unwrap_err();
        assert!(e.to_string().contains("limit of 1000 bytes for a bag"), "{e}");
        assert_eq!(bytes(1 << 30), "1073741824 bytes (1 GiB)");
    }
}
