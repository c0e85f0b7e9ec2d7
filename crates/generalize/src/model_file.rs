//! The versioned policy file: a fixed header (magic, format version, method tag, payload
//! length and checksum) and the postcard payload of a [`TaskPolicy`], checked on load as a
//! deserialized policy is.

use std::path::Path;

use crate::error::{Error, ModelFileError, Result};
use crate::method::Method;
use crate::policy::{Payload, TaskPolicy};

/// The first bytes of a policy file.
pub const MAGIC: [u8; 8] = *b"FGPOLICY";
/// The policy file format version this build writes and reads (2: run-time limits and
/// demonstrated force ranges recorded, method options per method; 3: LWPR's `init_d`
/// recorded with its options; 4: per-axis distance thresholds calibrated from the
/// demonstrations, and a distance threshold in the limits that may be left to them).
pub const FORMAT_VERSION: u16 = 4;
/// The largest policy file read: 1 GiB.
pub const MAX_POLICY_BYTES: u64 = 1 << 30;
/// Header: magic (8), version (2, LE), method tag (1), payload length (8, LE),
/// payload checksum (8, LE; FNV-1a 64).
const HEADER: usize = 8 + 2 + 1 + 8 + 8;

fn fnv1a(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

impl TaskPolicy {
    /// The model file bytes: magic, format version, method tag, payload length and
    /// checksum, then the postcard payload.
    pub fn to_bytes(&self) -> Vec<u8> {
        let payload = postcard::to_allocvec(&self.p).expect("a fitted policy always serializes");
        let mut out = Vec::with_capacity(HEADER + payload.len());
        out.extend_from_slice(&MAGIC);
        out.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
        out.push(self.method().tag());
        out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
        out.extend_from_slice(&fnv1a(&payload).to_le_bytes());
        out.extend_from_slice(&payload);
        out
    }

    /// Reads model file bytes; anything but a valid file of this format version is an
    /// error, never a panic.
    pub fn from_bytes(b: &[u8]) -> Result<Self> {
        decode(b).map_err(|reason| Error::ModelFile { path: None, reason })
    }

    /// Saves the model file: written to a temporary file beside `path`, then renamed, so a
    /// failed save leaves an existing file untouched (see [`motion::write_atomic`] for
    /// symlinks, devices and FIFOs). The bytes are decoded again before anything is
    /// written: a policy that would not load is an error, and no file is touched.
    pub fn save(&self, path: &Path) -> Result<()> {
        let bytes = self.to_bytes();
        decode(&bytes).map_err(|reason| Error::ModelFile {
            path: Some(path.to_path_buf()),
            reason: ModelFileError::Unloadable(reason.to_string()),
        })?;
        motion::write_atomic(path, &bytes).map_err(|e| match e {
            motion::Error::Io { path, source } => Error::Io { path, source },
            other => Error::Motion(other),
        })
    }

    /// Loads a model file: at most [`MAX_POLICY_BYTES`], and a file that does not start
    /// with [`MAGIC`] is not read past its first bytes.
    pub fn load(path: &Path) -> Result<Self> {
        let bytes = motion::read_limited(
            path,
            MAX_POLICY_BYTES,
            "a policy file",
            motion::Expect::Magic(&MAGIC),
        )
        .map_err(|e| match e {
            motion::Error::Io { path, source } => Error::Io { path, source },
            other => Error::Motion(other),
        })?;
        decode(&bytes).map_err(|reason| Error::ModelFile { path: Some(path.to_path_buf()), reason })
    }
}

fn decode(b: &[u8]) -> std::result::Result<TaskPolicy, ModelFileError> {
    if b.len() < MAGIC.len() || b[..MAGIC.len()] != MAGIC {
        return Err(if b.len() < MAGIC.len() && MAGIC.starts_with(b) {
            ModelFileError::Truncated { needed: HEADER, found: b.len() }
        } else {
            ModelFileError::BadMagic
        });
    }
    if b.len() < HEADER {
        return Err(ModelFileError::Truncated { needed: HEADER, found: b.len() });
    }
    let version = u16::from_le_bytes([b[8], b[9]]);
    if version != FORMAT_VERSION {
        return Err(ModelFileError::UnsupportedVersion {
            found: version,
            supported: FORMAT_VERSION,
        });
    }
    let tag = b[10];
    let method = Method::from_tag(tag).ok_or(ModelFileError::BadMethod(tag))?;
    let word = |at: usize| {
        let mut w = [0u8; 8];
        w.copy_from_slice(&b[at..at + 8]);
        u64::from_le_bytes(w)
    };
    let (len, sum) = (word(11), word(19));
    let body = &b[HEADER..];
    if (body.len() as u64) < len {
        return Err(ModelFileError::Truncated {
            needed: HEADER.saturating_add(len.min(usize::MAX as u64) as usize),
            found: b.len(),
        });
    }
    let len = len as usize;
    if body.len() > len {
        return Err(ModelFileError::TrailingBytes(body.len() - len));
    }
    if fnv1a(body) != sum {
        return Err(ModelFileError::Checksum);
    }
    // Decoding the payload as plain data first keeps "does not decode" apart from "decodes
    // but is inconsistent"; `TaskPolicy`'s own deserialization runs the same check.
    regress::take_refusal();
    let p: Payload = postcard::from_bytes(body).map_err(|e| match regress::take_refusal() {
        // A part decoded but its check refused it: the check says which part and why.
        Some(reason) => ModelFileError::Inconsistent(reason),
        None => ModelFileError::Decode(e.to_string()),
    })?;
    if p.training.method.method() != method {
        return Err(ModelFileError::BadMethod(tag));
    }
    TaskPolicy::try_from(p).map_err(ModelFileError::Inconsistent)
}
