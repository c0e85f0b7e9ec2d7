//! The C ABI of forcegen: `libforcegen.so` and `libforcegen.a`, declared by
//! `include/forcegen.h` (generated from this file by cbindgen; `tests/header.rs` fails
//! when the committed header is out of date) and wrapped for C++17 by
//! `include/forcegen.hpp`.
//!
//! A C or C++ control loop loads a policy file written by `forcegen fit`
//! ([`fg_policy_load`]), makes one step state per loop ([`fg_step_state_new`]) and calls
//! [`fg_policy_step`] once per cycle: the force and `generalize::Status` bits of
//! `TaskPolicy::step`, bit for bit, without allocating.
//!
//! Every entry point catches unwinding: no panic crosses the boundary (a caught one is
//! [`FG_ERR_PANIC`]). Every pointer is checked for NULL ([`FG_ERR_NULL`]); the `*_free`
//! functions take NULL as a no-op. This is the one crate of the workspace that uses
//! `unsafe`, to read and write through the caller's pointers; each block says why it is
//! sound.

use std::ffi::{c_char, c_int};
use std::fmt::{self, Write as _};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::PathBuf;

use generalize::{Error, ModelFileError, StepState, TaskPolicy};

/// Success.
pub const FG_OK: c_int = 0;
/// The policy file cannot be read (missing, unreadable, a directory): the message names
/// the file and the system's reason.
pub const FG_ERR_IO: c_int = 1;
/// The file is not a valid policy file: bad magic bytes, truncated, corrupted (checksum),
/// trailing bytes, a payload that does not decode or whose parts disagree.
pub const FG_ERR_NOT_A_POLICY: c_int = 2;
/// The file is a policy file of a format version this library does not read: refit the
/// policy, or use the library of the `forcegen` version that wrote it.
pub const FG_ERR_VERSION: c_int = 3;
/// A state passed to `fg_policy_step` is NaN or infinite: the message names the channel
/// and axis (`x_n`, `v_p`, ...). Nothing is written to `force` or `status`.
pub const FG_ERR_NON_FINITE_STATE: c_int = 4;
/// The model cannot give a finite force at this state (a finite state so large that its
/// arithmetic overflows), or another failure of the model. Nothing is written to `force`
/// or `status`.
pub const FG_ERR_MODEL: c_int = 5;
/// A pointer argument that must not be NULL is NULL: the message names it.
pub const FG_ERR_NULL: c_int = 6;
/// A caller's buffer is too small for what is written into it (`fg_policy_axis_name`):
/// what fits is written, NUL-terminated.
pub const FG_ERR_BUFFER_TOO_SMALL: c_int = 7;
/// The query is outside the demonstrated data (far, or without support) and the policy's
/// limits say to stop there rather than extrapolate. Nothing is written to `force` or
/// `status`.
pub const FG_ERR_OUTSIDE_DATA: c_int = 8;
/// An argument out of its range: an axis index past the last axis, a step state of a
/// policy with another number of axes (or, from the C++ wrapper, an array whose length is
/// not the number of axes).
pub const FG_ERR_ARGUMENT: c_int = 9;
/// A bug inside the library was caught at the boundary (a Rust panic): nothing was
/// written; please report it with the message.
pub const FG_ERR_PANIC: c_int = 10;

/// Status bits of one axis's force (`fg_policy_step`'s `status`): none raised, the force
/// is inside the demonstrated data, supported by the model and not clamped.
pub const FG_STATUS_INSIDE: u32 = 0;
/// The query is farther than the policy's distance threshold from the nearest point of
/// the demonstrations' average trajectory (an extrapolation).
pub const FG_STATUS_FAR: u32 = 1;
/// The force was clamped to the policy's force limit.
pub const FG_STATUS_CLAMPED: u32 = 2;
/// The model has no active receptive field at the query (LWR, LWPR, DLWR): its output
/// there is a fallback, not a local estimate.
pub const FG_STATUS_NO_SUPPORT: u32 = 4;
/// Some input lies outside its range over the training inputs.
pub const FG_STATUS_OUT_OF_RANGE: u32 = 8;

/// A policy loaded from a file: shared read-only, it may be stepped from several threads
/// at once, each with its own step state.
#[allow(non_camel_case_types)]
pub struct fg_policy {
    policy: TaskPolicy,
}

/// What a control loop keeps between steps of one policy (the Eq. 9 search cursors): one
/// per loop and thread.
#[allow(non_camel_case_types)]
pub struct fg_step_state {
    state: StepState,
}

/// The error code of a library error.
fn code_of(e: &Error) -> c_int {
    match e {
        Error::Io { .. } => FG_ERR_IO,
        Error::ModelFile { reason: ModelFileError::UnsupportedVersion { .. }, .. } => {
            FG_ERR_VERSION
        }
        Error::ModelFile { .. } => FG_ERR_NOT_A_POLICY,
        Error::NonFiniteState { .. } => FG_ERR_NON_FINITE_STATE,
        Error::OutsideData { .. } => FG_ERR_OUTSIDE_DATA,
        Error::DimensionMismatch { .. } | Error::NoSuchAxis { .. } => FG_ERR_ARGUMENT,
        _ => FG_ERR_MODEL,
    }
}

/// A caller's character buffer, written as a NUL-terminated string truncated to its
/// length (at a UTF-8 character boundary). Writing never allocates.
struct CharBuf<'a> {
    /// The whole buffer, NUL included; empty when the caller gave none.
    buf: &'a mut [u8],
    /// Bytes written so far (the NUL goes at this index).
    len: usize,
    /// Whether something did not fit.
    truncated: bool,
}

impl<'a> CharBuf<'a> {
    /// The buffer `ptr[0..len]`; none when `ptr` is NULL or `len` is 0.
    ///
    /// # Safety
    /// A non-NULL `ptr` must be valid for writes of `len` bytes, not read or written by
    /// anything else during `'a`.
    unsafe fn new(ptr: *mut c_char, len: usize) -> Self {
        let buf: &'a mut [u8] = if ptr.is_null() || len == 0 {
            &mut []
        } else {
            // SAFETY: non-NULL, and valid for `len` bytes with no other access by this
            // function's contract; `c_char` and `u8` have the same size and alignment.
            unsafe { std::slice::from_raw_parts_mut(ptr.cast::<u8>(), len) }
        };
        let mut b = Self { buf, len: 0, truncated: false };
        b.terminate();
        b
    }

    fn terminate(&mut self) {
        if let Some(nul) = self.buf.get_mut(self.len) {
            *nul = 0;
        }
    }
}

impl fmt::Write for CharBuf<'_> {
    fn write_str(&mut self, s: &str) -> fmt::Result {
        if self.truncated {
            return Ok(());
        }
        // Room left before the NUL.
        let room = self.buf.len().saturating_sub(1).saturating_sub(self.len);
        let mut take = s.len().min(room);
        if take < s.len() {
            self.truncated = true;
            while !s.is_char_boundary(take) {
                take -= 1;
            }
        }
        if take > 0 {
            self.buf[self.len..self.len + take].copy_from_slice(&s.as_bytes()[..take]);
            self.len += take;
        }
        self.terminate();
        Ok(())
    }
}

impl CharBuf<'_> {
    /// Writes `msg` (truncated) and gives `code`.
    fn fail(&mut self, code: c_int, msg: fmt::Arguments<'_>) -> c_int {
        // `CharBuf` never fails to write.
        let _ = self.write_fmt(msg);
        code
    }
}

/// Runs `body` with the caller's message buffer, turning a panic into [`FG_ERR_PANIC`]
/// with the panic's message.
fn guarded(buf: &mut CharBuf<'_>, body: impl FnOnce(&mut CharBuf<'_>) -> c_int) -> c_int {
    match catch_unwind(AssertUnwindSafe(|| body(&mut *buf))) {
        Ok(code) => code,
        Err(payload) => {
            let what = payload
                .downcast_ref::<&str>()
                .copied()
                .or_else(|| payload.downcast_ref::<String>().map(String::as_str))
                .unwrap_or("a panic without a message");
            // A fresh message: what `body` wrote before panicking is dropped.
            buf.len = 0;
            buf.truncated = false;
            buf.terminate();
            buf.fail(
                FG_ERR_PANIC,
                format_args!("internal error in libforcegen (please report it): {what}"),
            )
        }
    }
}

/// A buffer that is never written (for entry points without a message argument).
fn no_buf() -> CharBuf<'static> {
    CharBuf { buf: &mut [], len: 0, truncated: false }
}

/// The version of the library, e.g. `"0.1.0"`: a static NUL-terminated string, never
/// to be freed.
#[unsafe(no_mangle)]
pub extern "C" fn fg_version() -> *const c_char {
    concat!(env!("CARGO_PKG_VERSION"), "\0").as_ptr().cast()
}

/// Loads the policy file at `path` (written by `forcegen fit` or `TaskPolicy::save`) into
/// `*out`, to be freed with `fg_policy_free`.
///
/// Returns `FG_OK`, or `FG_ERR_IO` (the file cannot be read), `FG_ERR_NOT_A_POLICY`,
/// `FG_ERR_VERSION`, `FG_ERR_NULL` (`path` or `out` NULL) with `*out` set to NULL (when
/// `out` is not NULL) and the message in `err`: NUL-terminated, truncated to `err_len`
/// bytes (`err` may be NULL, for no message).
///
/// # Safety
/// `path` is NULL or a NUL-terminated string; `out` is NULL or valid for one write; `err`
/// is NULL or valid for writes of `err_len` bytes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fg_policy_load(
    path: *const c_char,
    out: *mut *mut fg_policy,
    err: *mut c_char,
    err_len: usize,
) -> c_int {
    // SAFETY: `err` is NULL or valid for `err_len` bytes by the contract.
    let mut buf = unsafe { CharBuf::new(err, err_len) };
    guarded(&mut buf, |buf| {
        if out.is_null() {
            return buf.fail(FG_ERR_NULL, format_args!("fg_policy_load: `out` is NULL"));
        }
        // SAFETY: `out` is not NULL and valid for one write by the contract.
        unsafe { out.write(std::ptr::null_mut()) };
        if path.is_null() {
            return buf.fail(FG_ERR_NULL, format_args!("fg_policy_load: `path` is NULL"));
        }
        // SAFETY: `path` is not NULL and NUL-terminated by the contract.
        let bytes = unsafe { std::ffi::CStr::from_ptr(path) }.to_bytes();
        let Some(path) = path_of(bytes) else {
            return buf.fail(
                FG_ERR_IO,
                format_args!("{}: not a valid path here", String::from_utf8_lossy(bytes)),
            );
        };
        match TaskPolicy::load(&path) {
            Ok(policy) => {
                let p = Box::into_raw(Box::new(fg_policy { policy }));
                // SAFETY: as above; the caller owns the box, freed by `fg_policy_free`.
                unsafe { out.write(p) };
                FG_OK
            }
            Err(e) => buf.fail(code_of(&e), format_args!("{e}")),
        }
    })
}

/// The path of a C string's bytes (any bytes on Unix, UTF-8 elsewhere).
fn path_of(bytes: &[u8]) -> Option<PathBuf> {
    #[cfg(unix)]
    {
        use std::os::unix::ffi::OsStrExt;
        Some(PathBuf::from(std::ffi::OsStr::from_bytes(bytes)))
    }
    #[cfg(not(unix))]
    {
        std::str::from_utf8(bytes).ok().map(PathBuf::from)
    }
}

/// Frees a policy loaded by `fg_policy_load`; NULL is a no-op. Free every step state of
/// the policy before or after it, in any order, but use none after its policy is freed.
///
/// # Safety
/// `p` is NULL or a policy from `fg_policy_load` not freed yet, in use by no other thread.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fg_policy_free(p: *mut fg_policy) {
    if !p.is_null() {
        // SAFETY: a policy from `fg_policy_load` (`Box::into_raw`), freed once, by the
        // contract. Dropping a policy does not panic (it only frees memory).
        drop(unsafe { Box::from_raw(p) });
    }
}

/// The number of axes of the policy (the length of every array `fg_policy_step` reads
/// and writes); 0 when `p` is NULL.
///
/// # Safety
/// `p` is NULL or a live policy from `fg_policy_load`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fg_policy_axes(p: *const fg_policy) -> usize {
    // SAFETY: NULL or a live policy by the contract; `as_ref` checks NULL.
    match unsafe { p.as_ref() } {
        Some(p) => p.policy.axes().len(),
        None => 0,
    }
}

/// Writes the name of axis `i` (0-based, policy order: the order of the arrays of
/// `fg_policy_step`) into `buf` as a NUL-terminated string.
///
/// Returns `FG_OK`, `FG_ERR_NULL` (`p` or `buf` NULL), `FG_ERR_ARGUMENT` (`i` past the
/// last axis; `buf` gets the empty string) or `FG_ERR_BUFFER_TOO_SMALL` (`len` bytes do
/// not hold the name and its NUL: the name is truncated to fit).
///
/// # Safety
/// `p` is NULL or a live policy; `buf` is NULL or valid for writes of `len` bytes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fg_policy_axis_name(
    p: *const fg_policy,
    i: usize,
    buf: *mut c_char,
    len: usize,
) -> c_int {
    // A caught panic is only its code: no message buffer here.
    guarded(&mut no_buf(), |_| {
        // SAFETY: NULL or a live policy by the contract.
        let Some(p) = (unsafe { p.as_ref() }) else { return FG_ERR_NULL };
        if buf.is_null() {
            return FG_ERR_NULL;
        }
        // SAFETY: `buf` is not NULL and valid for `len` bytes by the contract.
        let mut out = unsafe { CharBuf::new(buf, len) };
        let Some(name) = p.policy.axes().get(i) else { return FG_ERR_ARGUMENT };
        let _ = out.write_str(name);
        if out.truncated || len == 0 { FG_ERR_BUFFER_TOO_SMALL } else { FG_OK }
    })
}

/// A fresh step state for policy `p` (its search cursors forgotten), to be freed with
/// `fg_step_state_free`; NULL when `p` is NULL.
///
/// # Safety
/// `p` is NULL or a live policy.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fg_step_state_new(p: *const fg_policy) -> *mut fg_step_state {
    let mut state = std::ptr::null_mut();
    guarded(&mut no_buf(), |_| {
        // SAFETY: NULL or a live policy by the contract.
        if let Some(p) = unsafe { p.as_ref() } {
            state = Box::into_raw(Box::new(fg_step_state { state: p.policy.step_state() }));
        }
        FG_OK
    });
    state
}

/// Forgets the search cursors of `s`, as a fresh state: call it when the motion jumps
/// (a new trajectory, a restart). Returns `FG_OK`, or `FG_ERR_NULL` when `s` is NULL.
///
/// # Safety
/// `s` is NULL or a live step state, in use by no other thread.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fg_step_state_reset(s: *mut fg_step_state) -> c_int {
    // SAFETY: NULL or a live, unshared step state by the contract.
    match unsafe { s.as_mut() } {
        Some(s) => {
            s.state.reset();
            FG_OK
        }
        None => FG_ERR_NULL,
    }
}

/// Frees a step state; NULL is a no-op.
///
/// # Safety
/// `s` is NULL or a step state from `fg_step_state_new` not freed yet, in use by no
/// other thread.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fg_step_state_free(s: *mut fg_step_state) {
    if !s.is_null() {
        // SAFETY: a state from `fg_step_state_new` (`Box::into_raw`), freed once, by the
        // contract.
        drop(unsafe { Box::from_raw(s) });
    }
}

/// One control-loop step: the desired state of every axis (`x` in m, `v` in m/s, `a` in
/// m/s^2, one value per axis in policy order, `fg_policy_axes` values each) gives one
/// force (N) and one set of `FG_STATUS_*` bits per axis, written to `force` and `status`.
/// Exactly the force and status of `TaskPolicy::step` (the same arithmetic, bit for bit);
/// the force is always finite and within the policy's force limit. A successful step does not
/// allocate (an error may, to describe itself).
///
/// Returns `FG_OK`, or `FG_ERR_NULL` (any pointer but `err` NULL),
/// `FG_ERR_NON_FINITE_STATE`, `FG_ERR_MODEL`, `FG_ERR_OUTSIDE_DATA` (a strict policy
/// outside its data), `FG_ERR_ARGUMENT` (`s` made for a policy with another number of
/// axes), with the message in `err` (NUL-terminated, truncated to `err_len` bytes; `err`
/// may be NULL). On an error nothing is written to `force` or `status`: what to command
/// then is the caller's decision.
///
/// # Safety
/// `p` is NULL or a live policy; `s` is NULL or a live step state used by no other thread
/// during the call; `x`, `v`, `a` are NULL or valid for reads of `fg_policy_axes(p)`
/// doubles, `force` and `status` NULL or valid for writes of as many doubles and
/// `uint32_t`; `err` is NULL or valid for writes of `err_len` bytes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fg_policy_step(
    p: *const fg_policy,
    s: *mut fg_step_state,
    x: *const f64,
    v: *const f64,
    a: *const f64,
    force: *mut f64,
    status: *mut u32,
    err: *mut c_char,
    err_len: usize,
) -> c_int {
    // SAFETY: `err` is NULL or valid for `err_len` bytes by the contract.
    let mut buf = unsafe { CharBuf::new(err, err_len) };
    guarded(&mut buf, |buf| {
        let nulls = [
            ("p", p.is_null()),
            ("s", s.is_null()),
            ("x", x.is_null()),
            ("v", v.is_null()),
            ("a", a.is_null()),
            ("force", force.is_null()),
            ("status", status.is_null()),
        ];
        if let Some((name, _)) = nulls.iter().find(|(_, null)| *null) {
            return buf.fail(FG_ERR_NULL, format_args!("fg_policy_step: `{name}` is NULL"));
        }
        // SAFETY: `p` is a live policy and `s` a live step state used by no other thread
        // (both not NULL, checked above), by the contract.
        let (p, s) = unsafe { (&(*p).policy, &mut (*s).state) };
        let n = p.axes().len();
        // SAFETY: not NULL (checked above) and valid for reads of `n` doubles by the
        // contract. The slices are last used by `step`, before anything is written
        // through `force` or `status`, so outputs that overlap inputs are still sound.
        let (x, v, a) = unsafe {
            (
                std::slice::from_raw_parts(x, n),
                std::slice::from_raw_parts(v, n),
                std::slice::from_raw_parts(a, n),
            )
        };
        match p.step(x, v, a, s) {
            Ok(out) => {
                for (i, o) in out.iter().enumerate() {
                    // SAFETY: `force` and `status` are not NULL and valid for `n` writes
                    // by the contract; `out` has one output per axis (`n`, so `i < n`).
                    unsafe {
                        force.add(i).write(o.force);
                        status.add(i).write(u32::from(o.status.bits()));
                    }
                }
                FG_OK
            }
            Err(e) => buf.fail(code_of(&e), format_args!("{e}")),
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use generalize::Status;

    fn written(buf: &[u8]) -> &str {
        let end = buf.iter().position(|&b| b == 0).expect("NUL-terminated");
        std::str::from_utf8(&buf[..end]).expect("UTF-8")
    }

    #[test]
    fn messages_are_truncated_at_a_character_boundary_and_terminated() {
        for (len, want) in [(1, ""), (2, "a"), (4, "a"), (5, "a≥"), (6, "a≥b"), (16, "a≥b")] {
            let mut buf = [0xffu8; 16];
            // SAFETY: `buf` holds 16 bytes, more than `len`.
            let mut out = unsafe { CharBuf::new(buf.as_mut_ptr().cast(), len) };
            let code = out.fail(7, format_args!("{}{}", "a≥", "b"));
            assert_eq!(code, 7);
            assert_eq!(written(&buf[..len]), want, "len {len}");
            assert!(buf[len..].iter().all(|&b| b == 0xff), "wrote past {len}");
        }
        // No buffer: nothing written, the code given.
        // SAFETY: a NULL buffer is never written.
        let mut out = unsafe { CharBuf::new(std::ptr::null_mut(), 10) };
        assert_eq!(out.fail(3, format_args!("x")), 3);
    }

    #[test]
    fn a_panic_is_caught_with_its_message() {
        let mut buf = [0u8; 128];
        // SAFETY: `buf` holds 128 bytes.
        let mut out = unsafe { CharBuf::new(buf.as_mut_ptr().cast(), buf.len()) };
        let code = guarded(&mut out, |b| {
            b.fail(1, format_args!("partial"));
            panic!("boom at {}", 3)
        });
        assert_eq!(code, FG_ERR_PANIC);
        assert!(written(&buf).ends_with("boom at 3"), "{}", written(&buf));
    }

    #[test]
    fn the_status_bits_are_the_library_s() {
        for (bit, status) in [
            (FG_STATUS_INSIDE, Status::INSIDE),
            (FG_STATUS_FAR, Status::FAR),
            (FG_STATUS_CLAMPED, Status::CLAMPED),
            (FG_STATUS_NO_SUPPORT, Status::NO_SUPPORT),
            (FG_STATUS_OUT_OF_RANGE, Status::OUT_OF_RANGE),
        ] {
            assert_eq!(bit, u32::from(status.bits()), "{status}");
        }
        assert_eq!(Status::from_bits(0xff).bits(), 0b1111, "a status bit without its define");
    }

    #[test]
    fn the_version_is_the_package_version() {
        // SAFETY: `fg_version` gives a static NUL-terminated string.
        let v = unsafe { std::ffi::CStr::from_ptr(fg_version()) };
        assert_eq!(v.to_str().unwrap(), env!("CARGO_PKG_VERSION"));
    }
}
