//! Writing output files so that nothing already saved is lost: a regular file is replaced
//! whole or not at all (a temporary file beside it, then a rename), a path that names a
//! device, a FIFO or a socket is never replaced by a regular file, a symlink writes its
//! target, and an existing file keeps its permissions. Several files written together are
//! all staged before any is renamed. Decision 0055.

use std::ffi::OsString;
use std::fs::{self, File, OpenOptions};
use std::io::{self, Write as _};
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicU64, Ordering};

use crate::error::{Error, Result};

/// What a temporary file's name carries after the final name: `.<name><TEMP_MARK><pid>-<n>`.
/// A later write to the same path removes such files whose process is gone (a run killed
/// with SIGKILL cannot remove its own).
pub const TEMP_MARK: &str = ".forcegen-tmp-";

/// The temporary files this process has open, so a signal handler can remove them
/// ([`remove_pending_temporaries`]).
static PENDING: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());
/// Distinguishes temporaries of one process written to the same path at the same time.
static COUNTER: AtomicU64 = AtomicU64::new(0);

/// Writes `bytes` to `path` so that nothing is lost on failure:
///
/// - a regular file (or a new path) is written to a temporary file beside it, synced, and
///   renamed over it: an existing file is either replaced whole, keeping its permissions,
///   or left untouched;
/// - a symlink writes its target (the link itself stays), by the same rules;
/// - a character device or a FIFO (`/dev/null`, `/dev/stdout`, a named pipe) is written in
///   place, as a shell redirection would; a FIFO waits for its reader;
/// - a directory, a block device, a socket or a file that cannot be created beside is an
///   error that says so, and nothing is written.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let target = Target::of(path)?;
    match target {
        Target::Stream(p) => write_in_place(&p, bytes).map_err(|source| io_error(path, source)),
        Target::Regular { path: final_path, existing } => {
            let staged = Staged::write(&final_path, existing.as_ref(), bytes)
                .map_err(|source| io_error(path, source))?;
            staged.commit().map_err(|source| io_error(path, source))
        }
    }
}

/// Writes several files together: every regular file is staged (written to its temporary
/// file) before any is renamed, so a failure while writing any of them leaves every
/// existing file untouched. Streams (devices, FIFOs) are written after the regular files
/// are staged. Only a failure of a rename itself, after every file was written and
/// synced, can leave some files replaced and others not; the error names the file.
pub fn write_all_atomic(files: &[(&Path, &[u8])]) -> Result<()> {
    let mut targets = Vec::with_capacity(files.len());
    for &(path, _) in files {
        targets.push(Target::of(path)?);
    }
    let mut staged = Vec::new();
    for (target, &(path, bytes)) in targets.iter().zip(files) {
        if let Target::Regular { path: final_path, existing } = target {
            // An error drops the files staged so far, which removes their temporaries.
            staged.push((
                path,
                Staged::write(final_path, existing.as_ref(), bytes)
                    .map_err(|source| io_error(path, source))?,
            ));
        }
    }
    for (target, &(path, bytes)) in targets.iter().zip(files) {
        if let Target::Stream(p) = target {
            write_in_place(p, bytes).map_err(|source| io_error(path, source))?;
        }
    }
    for (path, s) in staged {
        s.commit().map_err(|source| io_error(path, source))?;
    }
    Ok(())
}

/// Removes the temporary files this process is writing. For a signal handler of a
/// program that writes with [`write_atomic`]: on SIGINT or SIGTERM it calls this, then
/// exits, and no temporary is left behind. Existing files are never touched by it.
pub fn remove_pending_temporaries() {
    let pending = match PENDING.lock() {
        Ok(mut p) => std::mem::take(&mut *p),
        Err(poisoned) => std::mem::take(&mut *poisoned.into_inner()),
    };
    for p in pending {
        let _ = fs::remove_file(p);
    }
}

fn io_error(path: &Path, source: io::Error) -> Error {
    Error::Io { path: path.to_path_buf(), source }
}

/// Where the bytes for a path go.
enum Target {
    /// A regular file (existing, with its metadata) or a new one, replaced by rename.
    Regular { path: PathBuf, existing: Option<fs::Metadata> },
    /// A character device or a FIFO, written in place.
    Stream(PathBuf),
}

/// How many symlinks are followed before the path is taken to be a loop (Linux's limit).
const MAX_SYMLINKS: usize = 40;

impl Target {
    fn of(path: &Path) -> Result<Target> {
        let fail = |kind, msg: String| io_error(path, io::Error::new(kind, msg));
        if path.file_name().is_none() {
            return Err(fail(io::ErrorKind::InvalidInput, "not a file path".into()));
        }
        let mut current = path.to_path_buf();
        for _ in 0..MAX_SYMLINKS {
            let link = match fs::symlink_metadata(&current) {
                Ok(m) => m,
                Err(e) if e.kind() == io::ErrorKind::NotFound => {
                    return Ok(Target::Regular { path: current, existing: None });
                }
                Err(e) => return Err(io_error(path, e)),
            };
            if !link.file_type().is_symlink() {
                return Target::classify(path, current, link);
            }
            // The link's target by the kernel's own resolution, which also follows the
            // magic links of /proc (`/proc/self/fd/1` names a pipe, not a path).
            match fs::metadata(&current) {
                Ok(m) if m.file_type().is_file() => match fs::canonicalize(&current) {
                    Ok(real) => return Ok(Target::Regular { path: real, existing: Some(m) }),
                    // A link the kernel follows but whose target has no path (a deleted
                    // file held open): written in place, never replaced.
                    Err(_) => return Ok(Target::Stream(current)),
                },
                Ok(m) => return Target::classify(path, current, m),
                Err(e) if e.kind() == io::ErrorKind::NotFound => {
                    // A dangling link: its target is created, one hop at a time.
                    let next = fs::read_link(&current).map_err(|e| io_error(path, e))?;
                    current = match current.parent() {
                        Some(dir) if next.is_relative() => dir.join(next),
                        _ => next,
                    };
                }
                Err(e) => return Err(io_error(path, e)),
            }
        }
        Err(fail(
            io::ErrorKind::InvalidInput,
            format!("more than {MAX_SYMLINKS} symlinks in a row (a loop?)"),
        ))
    }

    fn classify(path: &Path, resolved: PathBuf, m: fs::Metadata) -> Result<Target> {
        let ft = m.file_type();
        if ft.is_file() {
            return Ok(Target::Regular { path: resolved, existing: Some(m) });
        }
        let refuse = |what: &str| {
            io_error(
                path,
                io::Error::new(
                    io::ErrorKind::InvalidInput,
                    format!("is {what}; refusing to write an output over it"),
                ),
            )
        };
        if ft.is_dir() {
            return Err(refuse("a directory"));
        }
        #[cfg(unix)]
        {
            use std::os::unix::fs::FileTypeExt as _;
            if ft.is_char_device() || ft.is_fifo() {
                return Ok(Target::Stream(resolved));
            }
            if ft.is_block_device() {
                return Err(refuse("a block device"));
            }
            if ft.is_socket() {
                return Err(refuse("a socket"));
            }
        }
        Err(refuse("not a regular file"))
    }
}

fn write_in_place(path: &Path, bytes: &[u8]) -> io::Result<()> {
    // No `create`: the path exists and is a stream, and must stay one.
    let mut f = OpenOptions::new().write(true).open(path)?;
    f.write_all(bytes)?;
    f.flush()
}

/// A temporary file written and synced beside its final path, removed on drop unless
/// renamed.
struct Staged {
    tmp: PathBuf,
    final_path: PathBuf,
    committed: bool,
}

impl Staged {
    fn write(
        final_path: &Path,
        existing: Option<&fs::Metadata>,
        bytes: &[u8],
    ) -> io::Result<Staged> {
        let dir =
            final_path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
        let name = final_path.file_name().unwrap_or_default();
        remove_stale_temporaries(dir, name);
        let mut tmp_name = OsString::from(".");
        tmp_name.push(name);
        tmp_name.push(format!(
            "{TEMP_MARK}{}-{}",
            std::process::id(),
            COUNTER.fetch_add(1, Ordering::Relaxed)
        ));
        let tmp = dir.join(tmp_name);
        let file = OpenOptions::new().write(true).create_new(true).open(&tmp).map_err(|e| {
            io::Error::new(
                e.kind(),
                format!(
                    "cannot create the temporary file {} beside it ({e}); an output is \
                     written there and renamed, so its folder must be writable",
                    tmp.display()
                ),
            )
        })?;
        if let Ok(mut p) = PENDING.lock() {
            p.push(tmp.clone());
        }
        let staged = Staged { tmp, final_path: final_path.to_path_buf(), committed: false };
        staged.fill(file, existing, bytes)?;
        Ok(staged)
    }

    fn fill(
        &self,
        mut file: File,
        existing: Option<&fs::Metadata>,
        bytes: &[u8],
    ) -> io::Result<()> {
        #[cfg(test)]
        if FAIL_WRITES.with(|f| f.get()) {
            return Err(io::Error::other("no space left (a test's injected failure)"));
        }
        if let Some(m) = existing {
            file.set_permissions(m.permissions())?;
            #[cfg(unix)]
            {
                use std::os::unix::fs::MetadataExt as _;
                // Only a privileged process may give a file away; for anyone else the
                // owner is already theirs, and the call's refusal changes nothing.
                let _ = std::os::unix::fs::fchown(&file, Some(m.uid()), Some(m.gid()));
            }
        }
        file.write_all(bytes)?;
        file.sync_all()
    }

    fn commit(mut self) -> io::Result<()> {
        fs::rename(&self.tmp, &self.final_path)?;
        self.committed = true;
        forget_pending(&self.tmp);
        Ok(())
    }
}

impl Drop for Staged {
    fn drop(&mut self) {
        if !self.committed {
            let _ = fs::remove_file(&self.tmp);
            forget_pending(&self.tmp);
        }
    }
}

fn forget_pending(tmp: &Path) {
    if let Ok(mut p) = PENDING.lock() {
        p.retain(|q| q != tmp);
    }
}

#[cfg(test)]
thread_local! {
    /// Makes every staged write on this thread fail after its temporary is created, as a
    /// full disk would.
    static FAIL_WRITES: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

/// For tests of the writers above: runs `f` with every staged write on this thread failing.
#[cfg(test)]
pub(crate) fn with_failing_writes<T>(f: impl FnOnce() -> T) -> T {
    FAIL_WRITES.with(|c| c.set(true));
    let out = f();
    FAIL_WRITES.with(|c| c.set(false));
    out
}

/// Removes the temporaries of earlier writes to `dir/name` whose process no longer runs.
/// Where a process's liveness cannot be told (no `/proc`), nothing is removed.
fn remove_stale_temporaries(dir: &Path, name: &std::ffi::OsStr) {
    let proc_root = Path::new("/proc/self");
    if !proc_root.exists() {
        return;
    }
    let mut prefix = OsString::from(".");
    prefix.push(name);
    prefix.push(TEMP_MARK);
    let Some(prefix) = prefix.to_str() else { return };
    let Ok(entries) = fs::read_dir(dir) else { return };
    for entry in entries.flatten() {
        let file_name = entry.file_name();
        let Some(rest) = file_name.to_str().and_then(|n| n.strip_prefix(prefix)) else {
            continue;
        };
        let Some(pid) = rest.split('-').next().and_then(|p| p.parse::<u32>().ok()) else {
            continue;
        };
        let regular = entry.file_type().map(|t| t.is_file()).unwrap_or(false);
        if regular && !Path::new("/proc").join(pid.to_string()).exists() {
            let _ = fs::remove_file(entry.path());
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_new_file_is_written_and_an_existing_one_replaced_whole() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("out.csv");
        write_atomic(&p, b"one").unwrap();
        assert_eq!(fs::read(&p).unwrap(), b"one");
        write_atomic(&p, b"two").unwrap();
        assert_eq!(fs::read(&p).unwrap(), b"two");
        assert_eq!(fs::read_dir(dir.path()).unwrap().count(), 1, "no temporary is left");
    }

    #[cfg(unix)]
    #[test]
    fn permissions_are_kept_and_a_symlink_writes_its_target() {
        use std::os::unix::fs::PermissionsExt as _;
        let dir = tempfile::tempdir().unwrap();
        let real = dir.path().join("real.csv");
        fs::write(&real, b"old").unwrap();
        fs::set_permissions(&real, fs::Permissions::from_mode(0o600)).unwrap();
        let link = dir.path().join("link.csv");
        std::os::unix::fs::symlink("real.csv", &link).unwrap();
        write_atomic(&link, b"new").unwrap();
        assert!(fs::symlink_metadata(&link).unwrap().file_type().is_symlink());
        assert_eq!(fs::read(&real).unwrap(), b"new");
        assert_eq!(fs::metadata(&real).unwrap().permissions().mode() & 0o777, 0o600);
    }

    #[cfg(unix)]
    #[test]
    fn a_dangling_symlink_creates_its_target() {
        let dir = tempfile::tempdir().unwrap();
        let link = dir.path().join("link.csv");
        std::os::unix::fs::symlink("sub/../made.csv", &link).unwrap();
        fs::create_dir(dir.path().join("sub")).unwrap();
        write_atomic(&link, b"x").unwrap();
        assert_eq!(fs::read(dir.path().join("made.csv")).unwrap(), b"x");
        assert!(fs::symlink_metadata(&link).unwrap().file_type().is_symlink());
    }

    #[cfg(unix)]
    #[test]
    fn a_symlink_loop_is_an_error() {
        let dir = tempfile::tempdir().unwrap();
        let a = dir.path().join("a");
        std::os::unix::fs::symlink("b", &a).unwrap();
        std::os::unix::fs::symlink("a", dir.path().join("b")).unwrap();
        assert!(write_atomic(&a, b"x").is_err());
    }

    #[cfg(target_os = "linux")]
    #[test]
    fn dev_null_stays_a_device() {
        use std::os::unix::fs::FileTypeExt as _;
        write_atomic(Path::new("/dev/null"), b"discarded").unwrap();
        assert!(fs::metadata("/dev/null").unwrap().file_type().is_char_device());
    }

    #[test]
    fn a_directory_is_refused() {
        let dir = tempfile::tempdir().unwrap();
        let e = write_atomic(dir.path(), b"x").unwrap_err().to_string();
        assert!(e.contains("is a directory"), "{e}");
    }

    #[test]
    fn a_failure_while_staging_leaves_every_file_untouched() {
        let dir = tempfile::tempdir().unwrap();
        let first = dir.path().join("a.csv");
        fs::write(&first, b"keep a").unwrap();
        let blocked = dir.path().join("no such folder").join("b.csv");
        let e = write_all_atomic(&[(&first, b"new a"), (&blocked, b"new b")]).unwrap_err();
        assert!(e.to_string().contains("b.csv"), "{e}");
        assert_eq!(fs::read(&first).unwrap(), b"keep a");
        assert_eq!(fs::read_dir(dir.path()).unwrap().count(), 1, "no temporary is left");
    }

    #[cfg(target_os = "linux")]
    #[test]
    fn stale_temporaries_of_dead_processes_are_removed_and_live_ones_kept() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("out.csv");
        // No process has a pid above the kernel's limit (at most 2^22).
        let dead = dir.path().join(format!(".out.csv{TEMP_MARK}4294967295-0"));
        let live = dir.path().join(format!(".out.csv{TEMP_MARK}{}-999", std::process::id()));
        fs::write(&dead, b"left by a killed run").unwrap();
        fs::write(&live, b"a concurrent write").unwrap();
        write_atomic(&p, b"x").unwrap();
        assert!(!dead.exists());
        assert!(live.exists());
    }
}
