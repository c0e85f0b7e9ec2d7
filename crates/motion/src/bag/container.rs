//! Reading the MCAP container of a bag: its bytes, bounded, the checks of the records the
//! `mcap` reader trusts, and every message in file order.

use std::path::Path;

use crate::error::{Error, Result};

/// An [`Error::Bag`] of `file`, with the topic and time it concerns where known.
pub(super) fn bag_err(
    file: &Path,
    topic: Option<&str>,
    time: Option<f64>,
    message: String,
) -> Error {
    Error::Bag { file: file.to_path_buf(), topic: topic.map(str::to_string), time, message }
}

/// The bag's bytes: at most [`crate::MAX_BAG_BYTES`]; a file that does not start with
/// the MCAP magic is not read past its first bytes (the reader then says so).
pub(super) fn read_bytes(path: &Path) -> Result<Vec<u8>> {
    crate::limits::read_limited(
        path,
        crate::limits::MAX_BAG_BYTES,
        "an MCAP bag",
        crate::limits::Expect::Magic(mcap::MAGIC),
    )
}

/// The most uncompressed bytes a compressed chunk may declare per compressed byte. Data
/// that compresses better than this is a compression bomb (zeros, or a repeated
/// pattern), not a recording: 64 MiB of messages need at least 64 KiB of chunk.
pub const MAX_CHUNK_RATIO: u64 = 1000;

fn mcap_err(path: &Path, bytes: &[u8], read: u64, e: &mcap::McapError) -> Error {
    let hint = if !bytes.starts_with(mcap::MAGIC) {
        " (not an MCAP file: it does not start with the MCAP magic)"
    } else if !bytes.ends_with(mcap::MAGIC) {
        " (the file is truncated: it does not end with the MCAP magic; a recording cut \
         short by a crash or a full disk ends like this)"
    } else {
        ""
    };
    bag_err(path, None, None, format!("after {read} messages: {e}{hint}"))
}

/// The longest record (a message, a chunk's compressed data) read from a bag of `len`
/// bytes: 16 times the file, at least 64 MiB, at most 4 GiB (a ROS 2 message is sized
/// by 32-bit lengths). A longer one is a corrupt length field, not data.
const fn record_length_limit(len: usize) -> usize {
    const MIN: usize = 64 << 20;
    const MAX: usize = 4 << 30;
    let l = len.saturating_mul(16);
    if l < MIN {
        MIN
    } else if l > MAX {
        MAX
    } else {
        l
    }
}

/// Checks what the `mcap` reader (0.26) trusts without checking: that every record
/// inside an uncompressed chunk ends inside that chunk (it subtracts each inner record's
/// length from what remains of the chunk, which overflows, a panic in builds with
/// overflow checks, on a corrupt length), and that an attachment record holds its own
/// fields (it slices the CRC off the end, a panic when the record is too short). Other
/// top-level record lengths are its to check. Returns a description of the first
/// offending record, with its byte offset.
fn check_record_bounds(bytes: &[u8]) -> std::result::Result<(), String> {
    let limit = record_length_limit(bytes.len()) as u64;
    const CHUNK: u8 = 0x06;
    const ATTACHMENT: u8 = 0x09;
    fn u32_at(b: &[u8], at: usize) -> Option<u32> {
        Some(u32::from_le_bytes(b.get(at..at.checked_add(4)?)?.try_into().ok()?))
    }
    fn u64_at(b: &[u8], at: usize) -> Option<u64> {
        Some(u64::from_le_bytes(b.get(at..at.checked_add(8)?)?.try_into().ok()?))
    }
    let magic = mcap::MAGIC.len();
    let mut at = magic;
    // Top-level records: opcode, u64 length, body. A record that does not fit is left to
    // the reader, which reports it.
    while let (Some(&op), Some(len)) = (bytes.get(at), u64_at(bytes, at + 1)) {
        let body_start = at + 9;
        let body_end = usize::try_from(len).ok().and_then(|l| body_start.checked_add(l));
        // The part of the record that is in the file: the reader streams a chunk's
        // records before it has the whole chunk, so a chunk cut short is checked as far as
        // it goes.
        let body =
            &bytes[body_start.min(bytes.len())..body_end.unwrap_or(usize::MAX).min(bytes.len())];
        let complete = body_end.is_some_and(|end| end <= bytes.len());
        if op == ATTACHMENT && complete {
            // log time, create time (u64 each), name and media type (u32 length + bytes
            // each), data length (u64), data, CRC (u32): the reader slices the CRC off the
            // end without checking that the fields before it are there.
            let name_len = u32_at(body, 16).map_or(usize::MAX, |n| n as usize);
            let media_at = 20usize.saturating_add(name_len);
            let media_len = u32_at(body, media_at).map_or(usize::MAX, |n| n as usize);
            let fields = media_at.saturating_add(4).saturating_add(media_len).saturating_add(8);
            if body.len() < fields.saturating_add(4) {
                return Err(format!(
                    "the attachment record at byte {at} is shorter than its own fields"
                ));
            }
        }
        if op == CHUNK {
            // start time, end time, uncompressed size (u64 each), uncompressed CRC (u32),
            // compression (u32 length + bytes), records length (u64), records.
            let Some(name_len) = u32_at(body, 28) else { return Ok(()) };
            let name_end = 32usize.saturating_add(name_len as usize);
            let Some(records_len) = u64_at(body, name_end) else { return Ok(()) };
            // The chunk is decompressed whole: what it declares is bounded by the record
            // limit and, when compressed, by MAX_CHUNK_RATIO times its compressed size.
            if let Some(uncompressed) = u64_at(body, 16) {
                let compression = body
                    .get(32..name_end)
                    .map_or_else(String::new, |n| String::from_utf8_lossy(n).into_owned());
                let of = |what: String| {
                    format!(
                        "the chunk at byte {at} ({}) declares {uncompressed} uncompressed bytes \
                         from {records_len} bytes of records: {what}",
                        if name_len == 0 {
                            "uncompressed".to_string()
                        } else {
                            compression.clone()
                        }
                    )
                };
                if uncompressed > limit {
                    return Err(of(format!(
                        "more than the limit of {limit} bytes per record for a file of {} bytes",
                        bytes.len()
                    )));
                }
                if name_len > 0 && uncompressed > records_len.saturating_mul(MAX_CHUNK_RATIO) {
                    return Err(of(format!(
                        "a ratio above the limit of {MAX_CHUNK_RATIO} to 1 (a compression bomb \
                         or a corrupt size)"
                    )));
                }
            }
            let records_start = name_end.saturating_add(8);
            let records = body.get(records_start..).unwrap_or(&[]);
            // Every inner record (opcode, u64 length, body) must end within the chunk's
            // declared records length; one cut short by the end of the file is the
            // reader's to report.
            let mut inner: u64 = 0;
            while name_len == 0 && inner < records_len {
                let Some(l) = usize::try_from(inner).ok().and_then(|i| u64_at(records, i + 1))
                else {
                    break;
                };
                match inner.checked_add(9).and_then(|e| e.checked_add(l)) {
                    Some(end) if end <= records_len => inner = end,
                    _ => {
                        return Err(format!(
                            "the record at byte {} of the chunk at byte {at} runs past the \
                             end of its chunk",
                            records_start as u64 + inner
                        ));
                    }
                }
            }
        }
        match body_end {
            Some(end) if complete => at = end,
            _ => return Ok(()),
        }
    }
    Ok(())
}

/// Checks that every string the `mcap` reader (0.26) will parse fits in its record: the
/// reader reserves a string's declared length (a u32, up to 4 GiB) before it reads the
/// bytes, so one corrupt length field would ask for gigabytes, which a small robot
/// computer refuses with an abort. Walks the records as the reader yields them, those
/// inside compressed chunks included (same options, so the same limits), and checks each
/// string field of the records that have them. An error of the reader itself ends the
/// walk: the reading pass reports it. Returns a description of the first offending
/// record: its number in read order, its kind and the lengths.
fn check_string_lengths(
    bytes: &[u8],
    options: mcap::sans_io::LinearReaderOptions,
) -> std::result::Result<(), String> {
    use mcap::sans_io::LinearReadEvent;
    let mut reader = mcap::sans_io::LinearReader::new_with_options(options);
    let mut at = 0;
    let mut record = 0u64;
    while let Some(event) = reader.next_event() {
        match event {
            Err(_) => return Ok(()),
            Ok(LinearReadEvent::ReadRequest(need)) => {
                let take = need.min(bytes.len() - at);
                reader.insert(take).copy_from_slice(&bytes[at..at + take]);
                reader.notify_read(take);
                at += take;
            }
            Ok(LinearReadEvent::Record { opcode, data }) => {
                record += 1;
                record_strings_fit(opcode, data).map_err(|(kind, len, left)| {
                    format!(
                        "record {record} (a {kind} record) declares a string of {len} bytes \
                         where {left} bytes of the record remain: a corrupt length field"
                    )
                })?;
            }
        }
    }
    Ok(())
}

/// One field of a record's fixed layout, as far as its strings.
#[derive(Clone, Copy)]
enum Field {
    /// A fixed-size field of this many bytes.
    Fixed(usize),
    /// A u32 length and that many bytes, read into a reserved buffer.
    Str,
    /// A u32 byte length and string key–value pairs within it.
    StrMap,
    /// A u32 byte length and fixed-size entries within it (no strings).
    FixedMap,
}

/// Whether the strings of one record (opcode `op`, body `body`) fit in it; else the
/// record's kind, the declared length and the bytes left. A field that is cut short
/// ends the check: the reader reports it without reserving anything.
fn record_strings_fit(op: u8, body: &[u8]) -> std::result::Result<(), (&'static str, u32, usize)> {
    use Field::{Fixed, FixedMap, Str, StrMap};
    let (kind, layout): (&str, &[Field]) = match op {
        0x01 => ("header", &[Str, Str]),
        0x03 => ("schema", &[Fixed(2), Str, Str]),
        0x04 => ("channel", &[Fixed(4), Str, Str, StrMap]),
        0x06 => ("chunk", &[Fixed(28), Str]),
        0x08 => ("chunk index", &[Fixed(32), FixedMap, Fixed(8), Str]),
        0x09 => ("attachment", &[Fixed(16), Str, Str]),
        0x0A => ("attachment index", &[Fixed(40), Str, Str]),
        0x0C => ("metadata", &[Str, StrMap]),
        0x0D => ("metadata index", &[Fixed(16), Str]),
        _ => return Ok(()),
    };
    let u32_at = |at: usize| -> Option<u32> {
        Some(u32::from_le_bytes(body.get(at..at.checked_add(4)?)?.try_into().ok()?))
    };
    // The position after the string at `at`, or why it does not fit.
    let string = |at: usize| -> std::result::Result<Option<usize>, (&'static str, u32, usize)> {
        let Some(len) = u32_at(at) else { return Ok(None) };
        let left = body.len() - (at + 4);
        if len as usize > left {
            return Err((kind, len, left));
        }
        Ok(Some(at + 4 + len as usize))
    };
    let mut at = 0;
    for field in layout {
        match *field {
            Fixed(n) => at += n,
            Str => match string(at)? {
                Some(next) => at = next,
                None => return Ok(()),
            },
            FixedMap => {
                let Some(map_len) = u32_at(at) else { return Ok(()) };
                at = (at + 4).saturating_add(map_len as usize);
            }
            StrMap => {
                let Some(map_len) = u32_at(at) else { return Ok(()) };
                let start = at + 4;
                let end = start.saturating_add(map_len as usize);
                at = start;
                while at < end {
                    let Some(after_key) = string(at)? else { return Ok(()) };
                    let Some(after_value) = string(after_key)? else { return Ok(()) };
                    at = after_value;
                }
            }
        }
        if at > body.len() {
            return Ok(());
        }
    }
    Ok(())
}

/// Every message of the bag `bytes` (read from `path`, which errors name), in file
/// order, passed to `each(topic, type, encoding, log_time, data)`.
pub(super) fn for_each_message(
    path: &Path,
    bytes: &[u8],
    mut each: impl FnMut(&str, &str, &str, u64, &[u8]) -> Result<()>,
) -> Result<()> {
    check_record_bounds(bytes).map_err(|m| bag_err(path, None, None, m))?;
    // A length field read from a corrupt file must not size an allocation (the reader's
    // own message stream has no bound): records longer than the limit are errors.
    let options = mcap::sans_io::LinearReaderOptions::default()
        .with_validate_chunk_crcs(true)
        .with_record_length_limit(record_length_limit(bytes.len()));
    check_string_lengths(bytes, options.clone()).map_err(|m| bag_err(path, None, None, m))?;
    let messages = mcap::io::MessageReader::new_with_options(bytes, options);
    for (read, m) in (0u64..).zip(messages) {
        let m = m.map_err(|e| mcap_err(path, bytes, read, &e))?;
        let ty = m.channel.schema.as_ref().map_or("", |s| s.name.as_str());
        each(&m.channel.topic, ty, &m.channel.message_encoding, m.log_time, &m.data)?;
    }
    Ok(())
}
