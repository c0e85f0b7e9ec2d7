//! [`Table`]: a numeric CSV with named columns (columns are looked up by name, extra
//! columns are ignored), read with errors that name file, line and column, and written
//! with Rust's shortest round-trip formatting (plain decimals, or the exponent form where
//! a plain one would be longer than 100 characters), so a value read back is the same
//! `f64`.

use std::borrow::Cow;
use std::path::{Path, PathBuf};

use crate::error::{Error, Result};
use crate::limits::{Expect, MAX_CSV_BYTES, read_limited, read_limited_from};

/// The 1-based line of the record starting at byte `offset`: line breaks (`\n`, `\r\n`
/// or a lone `\r`) before its first character, after skipping the breaks the reader left
/// in front of it.
fn line_at(bytes: &[u8], offset: u64) -> u64 {
    let mut start = (offset as usize).min(bytes.len());
    while start < bytes.len() && matches!(bytes[start], b'\r' | b'\n') {
        start += 1;
    }
    let before = &bytes[..start];
    let breaks = before
        .iter()
        .enumerate()
        .filter(|&(i, &b)| b == b'\n' || (b == b'\r' && before.get(i + 1) != Some(&b'\n')))
        .count();
    1 + breaks as u64
}

/// A numeric table: named columns of equal length, read from or written to CSV.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    pub(crate) source: PathBuf,
    pub(crate) headers: Vec<String>,
    pub(crate) columns: Vec<Vec<f64>>,
}

impl Table {
    /// A table from headers and columns (all columns the same length).
    pub fn new(headers: Vec<String>, columns: Vec<Vec<f64>>) -> Result<Self> {
        if headers.len() != columns.len() {
            return Err(Error::CountMismatch {
                what: "table columns (one per header)".into(),
                expected: headers.len(),
                found: columns.len(),
            });
        }
        if let Some(first) = columns.first() {
            for (h, c) in headers.iter().zip(&columns) {
                if c.len() != first.len() {
                    return Err(Error::LengthMismatch {
                        what: format!("column `{h}`"),
                        expected: first.len(),
                        found: c.len(),
                    });
                }
            }
        }
        Ok(Self { source: PathBuf::from("<memory>"), headers, columns })
    }

    /// Reads a CSV file. With `has_header = false` the columns are named `0`, `1`, ….
    /// Every cell must parse as a finite number; errors name the file, line and column.
    ///
    /// At most [`crate::MAX_CSV_BYTES`] are read, and a NUL byte ends the reading with an
    /// error (a CSV is text): a device or a file of zeros fails at its first bytes.
    pub fn read(path: &Path, has_header: bool) -> Result<Self> {
        let bytes = read_limited(path, MAX_CSV_BYTES, "a CSV file", Expect::Text)?;
        Self::from_bytes(bytes, path, has_header)
    }

    /// Reads CSV from any reader; `source` names it in error messages. The limits of
    /// [`Table::read`] apply.
    pub fn from_reader<R: std::io::Read>(
        reader: R,
        source: &Path,
        has_header: bool,
    ) -> Result<Self> {
        let bytes = read_limited_from(reader, source, MAX_CSV_BYTES, "a CSV file", Expect::Text)?;
        Self::from_bytes(bytes, source, has_header)
    }

    fn from_bytes(bytes: Vec<u8>, source: &Path, has_header: bool) -> Result<Self> {
        let csv_err = |line: Option<u64>, column: Option<String>, message: String| Error::Csv {
            file: source.to_path_buf(),
            line,
            column: column.map(|c| shown(&c).into_owned()),
            message,
        };
        // The whole input is kept so that error lines are counted from byte offsets: the
        // csv crate's own line count lags by one per record on `\r\n` files.
        let mut rdr = csv::ReaderBuilder::new()
            .has_headers(false)
            .flexible(true)
            .trim(csv::Trim::All)
            .from_reader(bytes.as_slice());
        let mut records = rdr.records();
        let mut headers: Option<Vec<String>> = None;
        let mut columns: Vec<Vec<f64>> = Vec::new();
        if has_header {
            match records.next() {
                None => {
                    return Err(csv_err(None, None, "the file is empty (no header row)".into()));
                }
                Some(r) => {
                    let r = r.map_err(|e| csv_err(Some(1), None, e.to_string()))?;
                    let h: Vec<String> = r.iter().map(str::to_string).collect();
                    for (i, name) in h.iter().enumerate() {
                        if name.is_empty() {
                            return Err(csv_err(
                                Some(1),
                                None,
                                format!("header {} is empty", i + 1),
                            ));
                        }
                        if h[..i].contains(name) {
                            return Err(csv_err(
                                Some(1),
                                Some(name.clone()),
                                "duplicate column name".into(),
                            ));
                        }
                    }
                    columns = vec![Vec::new(); h.len()];
                    headers = Some(h);
                }
            }
        }
        for rec in records {
            let rec = rec.map_err(|e| {
                let line = e.position().map(|p| line_at(&bytes, p.byte()));
                csv_err(line, None, e.to_string())
            })?;
            // Counted only when there is an error: counting is linear in the offset.
            let offset = rec.position().map_or(0, csv::Position::byte);
            let line = || line_at(&bytes, offset);
            if rec.iter().all(str::is_empty) {
                continue;
            }
            let h = headers.get_or_insert_with(|| {
                columns = vec![Vec::new(); rec.len()];
                (0..rec.len()).map(|i| i.to_string()).collect()
            });
            if rec.len() != h.len() {
                return Err(csv_err(
                    Some(line()),
                    None,
                    format!("{} fields, but the header has {}", rec.len(), h.len()),
                ));
            }
            for (j, cell) in rec.iter().enumerate() {
                let v: f64 = cell.parse().map_err(|_| {
                    csv_err(
                        Some(line()),
                        Some(h[j].clone()),
                        format!("`{}` is not a number", shown(cell)),
                    )
                })?;
                if !v.is_finite() {
                    return Err(csv_err(
                        Some(line()),
                        Some(h[j].clone()),
                        format!("`{}` is not finite", shown(cell)),
                    ));
                }
                if v.abs() > crate::MAX_MAGNITUDE {
                    return Err(csv_err(
                        Some(line()),
                        Some(h[j].clone()),
                        format!(
                            "`{}` is beyond ±{:e}, the largest magnitude forcegen \
                             computes with: check the units and the recording",
                            shown(cell),
                            crate::MAX_MAGNITUDE
                        ),
                    ));
                }
                columns[j].push(v);
            }
        }
        Ok(Self { source: source.to_path_buf(), headers: headers.unwrap_or_default(), columns })
    }

    /// The same table, naming `source` in its error messages.
    pub fn with_source(mut self, source: &Path) -> Self {
        self.source = source.to_path_buf();
        self
    }

    /// The file this table was read from (`<memory>` otherwise).
    pub fn source(&self) -> &Path {
        &self.source
    }
    /// Column names.
    pub fn headers(&self) -> &[String] {
        &self.headers
    }
    /// Number of data rows.
    pub fn rows(&self) -> usize {
        self.columns.first().map_or(0, Vec::len)
    }
    /// All columns, in header order.
    pub fn columns(&self) -> &[Vec<f64>] {
        &self.columns
    }
    /// The column called `name`, if present.
    pub fn get(&self, name: &str) -> Option<&[f64]> {
        self.headers.iter().position(|h| h == name).map(|i| self.columns[i].as_slice())
    }
    /// The column called `name`, or an error naming the file and the missing column.
    pub fn column(&self, name: &str) -> Result<&[f64]> {
        self.get(name).ok_or_else(|| Error::Csv {
            file: self.source.clone(),
            line: Some(1),
            column: Some(name.to_string()),
            message: format!(
                "missing column (the header has: {})",
                shown(&self.headers.join(", "))
            ),
        })
    }

    /// The table as CSV text: a header row, then numbers in shortest round-trip form.
    ///
    /// This is the one CSV writer of the workspace, so no output file holds a number that
    /// no reader accepts: a NaN or infinite cell is an [`Error::NonFiniteOutput`] naming
    /// its column and row. Header names that need it are quoted (a comma, a quote, a line
    /// break or surrounding blanks), so the text reads back to the same table.
    pub fn to_csv_string(&self) -> Result<String> {
        for (j, c) in self.columns.iter().enumerate() {
            if let Some(k) = c.iter().position(|v| !v.is_finite()) {
                return Err(Error::NonFiniteOutput {
                    file: self.source.clone(),
                    column: self.headers[j].clone(),
                    row: k + 1,
                    value: c[k],
                });
            }
        }
        let mut s = String::with_capacity(16 * (self.rows() + 1) * self.headers.len().max(1));
        for (j, h) in self.headers.iter().enumerate() {
            if j > 0 {
                s.push(',');
            }
            push_field(&mut s, h);
        }
        s.push('\n');
        for k in 0..self.rows() {
            for (j, c) in self.columns.iter().enumerate() {
                if j > 0 {
                    s.push(',');
                }
                push_number(&mut s, c[k]);
            }
            s.push('\n');
        }
        Ok(s)
    }

    /// Writes the table to `path` atomically (see [`write_atomic`](crate::write_atomic));
    /// nothing is written when a cell is not finite.
    pub fn write(&self, path: &Path) -> Result<()> {
        crate::output::write_atomic(path, self.to_csv_string_for(path)?.as_bytes())
    }

    /// [`Table::to_csv_string`] for the file `path`, whose name a non-finite cell's error
    /// gives; for outputs written together ([`write_all_atomic`](crate::write_all_atomic)).
    pub fn to_csv_string_for(&self, path: &Path) -> Result<String> {
        self.to_csv_string().map_err(|e| match e {
            Error::NonFiniteOutput { column, row, value, .. } => {
                Error::NonFiniteOutput { file: path.to_path_buf(), column, row, value }
            }
            other => other,
        })
    }
}

/// The longest cell or column name an error message shows whole (in characters).
const SHOWN_UP_TO: usize = 64;

/// `text` as an error message shows it: whole up to [`SHOWN_UP_TO`] characters, else its
/// first 48 characters, an ellipsis and its length in bytes.
pub(crate) fn shown(text: &str) -> Cow<'_, str> {
    match text.char_indices().nth(SHOWN_UP_TO) {
        None => Cow::Borrowed(text),
        Some(_) => {
            let cut = text.char_indices().nth(48).map_or(text.len(), |(i, _)| i);
            Cow::Owned(format!("{}… ({} bytes)", &text[..cut], text.len()))
        }
    }
}

/// Appends a header field, quoted when the reader would otherwise split or trim it.
fn push_field(s: &mut String, field: &str) {
    let needs_quotes =
        field.contains([',', '"', '\n', '\r']) || field.trim() != field || field.is_empty();
    if needs_quotes {
        s.push('"');
        s.push_str(&field.replace('"', "\"\""));
        s.push('"');
    } else {
        s.push_str(field);
    }
}

/// Plain forms up to this length are written as they are: every value from 1e-80 to
/// 1e100 with 17 digits, and every value the fixtures hold (at most 93 characters), so
/// those outputs keep their bytes.
const PLAIN_UP_TO: usize = 100;

/// Appends `v` in Rust's shortest round-trip form: plain decimal (`0.00125`, `-3.5`)
/// unless that is longer than 100 characters and the exponent form is
/// shorter (`1e-300`, not 302 characters; `2.5e100`). Both parse back to the same `f64`.
pub fn push_number(s: &mut String, v: f64) {
    use std::fmt::Write as _;
    // Display and LowerExp for f64 print the shortest digits that parse back to the same
    // value.
    let start = s.len();
    let _ = write!(s, "{v}");
    if s.len() - start > PLAIN_UP_TO {
        let exp = format!("{v:e}");
        if exp.len() < s.len() - start && exp.parse::<f64>() == Ok(v) {
            s.truncate(start);
            s.push_str(&exp);
        }
    }
}
