//! Writing output files safely: nothing the user had is lost, clobbered or replaced by
//! the wrong kind of file.
//!
//! Every file the library and the command write (tables, figures, reports, simulated
//! runs) goes through [`SafeFile`] (or [`write_file`] for bytes in memory):
//!
//! - a **regular file** (or a new one) is written to a temporary file created with
//!   `O_EXCL` under an unpredictable name in the target's own folder (the `tempfile`
//!   crate), flushed to disk, given the existing file's permission bits (and owner, when
//!   allowed), and renamed over the target only when complete: an error or an interrupt
//!   leaves the old file as it was;
//! - a **symbolic link** is followed: its final target is written as above and the link
//!   itself stays;
//! - a **non-regular target** (a device such as `/dev/null`, a FIFO, a socket, anything
//!   under `/dev/` or `/proc/`, such as `/dev/stdout`) is written directly, never
//!   replaced; `/dev/stdout` and `/dev/stderr` (and `/dev/fd/1`, `/dev/fd/2`) write to
//!   the process' own standard streams, so an append redirection keeps appending.
//!
//! [`check_output`] is meant to run before a long computation: the folder exists and is
//! writable, the target is not a folder and is not one of the inputs (same device and
//! inode, also through links). Live temporary files are kept in a registry that a signal
//! handler empties on SIGINT/SIGTERM ([`install_signal_cleanup`], which only a program's
//! `main` should call: a library embedded in another program leaves its signals alone).

use crate::error::{Error, Param, Result};
use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicPtr, Ordering};

/// Where the bytes of one output go.
#[derive(Debug, Clone, PartialEq, Eq)]
enum Target {
    /// A regular file (existing or not) at this path, links resolved.
    Regular(PathBuf),
    /// The process' standard output or error stream (fd 1 or 2).
    Stream(i32),
    /// A device, FIFO or other non-regular file, opened and written in place.
    Direct(PathBuf),
}

/// The folder a path's file lives in (`.` for a bare name).
fn folder_of(p: &Path) -> PathBuf {
    match p.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// An I/O error naming the user's path, with the OS error alone (no added context that
/// would name a temporary file).
fn io_err(path: &Path, source: std::io::Error) -> Error {
    let source = match source.raw_os_error() {
        Some(code) => std::io::Error::from_raw_os_error(code),
        None => source,
    };
    Error::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// Follows symbolic links (also dangling ones, whose target will be created) to the
/// path that is finally written; at most 40 links, as the kernel allows.
fn resolve_links(path: &Path) -> Result<PathBuf> {
    let mut p = path.to_path_buf();
    for _ in 0..40 {
        match std::fs::symlink_metadata(&p) {
            Ok(m) if m.file_type().is_symlink() => {
                let link = std::fs::read_link(&p).map_err(|e| io_err(path, e))?;
                p = if link.is_absolute() {
                    link
                } else {
                    folder_of(&p).join(link)
                };
            }
            _ => return Ok(p),
        }
    }
    Err(io_err(
        path,
        std::io::Error::other("too many levels of symbolic links"),
    ))
}

fn classify(flag: Param, path: &Path) -> Result<Target> {
    let text = path.as_os_str();
    if text == "/dev/stdout" || text == "/dev/fd/1" || text == "/proc/self/fd/1" {
        return Ok(Target::Stream(1));
    }
    if text == "/dev/stderr" || text == "/dev/fd/2" || text == "/proc/self/fd/2" {
        return Ok(Target::Stream(2));
    }
    if path.file_name().is_none() || text.as_encoded_bytes().ends_with(b"/") {
        return Err(Error::invalid(
            flag,
            path.display(),
            "the output must be a file name, not a folder",
        ));
    }
    // Pseudo-file systems: whatever they resolve to is written in place (a /dev/fd/N
    // may point at a pipe or at the file a shell redirection opened).
    if path.starts_with("/dev") || path.starts_with("/proc") {
        return Ok(Target::Direct(path.to_path_buf()));
    }
    let real = resolve_links(path)?;
    match std::fs::metadata(&real) {
        Ok(m) if m.is_dir() => Err(Error::invalid(
            flag,
            path.display(),
            "the output is a folder; give a file name",
        )),
        Ok(m) if m.is_file() => Ok(Target::Regular(real)),
        Ok(_) => Ok(Target::Direct(real)),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(Target::Regular(real)),
        Err(e) => Err(io_err(path, e)),
    }
}

/// Identity of an existing file: (device, inode).
#[cfg(unix)]
fn identity(p: &Path) -> Option<(u64, u64)> {
    use std::os::unix::fs::MetadataExt;
    std::fs::metadata(p).ok().map(|m| (m.dev(), m.ino()))
}

#[cfg(not(unix))]
fn identity(p: &Path) -> Option<PathBuf> {
    std::fs::canonicalize(p).ok()
}

/// Whether two paths name the same file: the same device and inode when both exist
/// (also through links and hard links), else the same path once symbolic links are
/// followed (two outputs not yet created). The one same-file test of the library and
/// the command line.
pub fn same_file(a: &Path, b: &Path) -> bool {
    if a == b {
        return true;
    }
    match (identity(a), identity(b)) {
        (Some(x), Some(y)) => x == y,
        (None, None) => matches!((resolve_links(a), resolve_links(b)), (Ok(x), Ok(y)) if x == y),
        _ => false,
    }
}

/// Checks, before any work is done, that `path` can be written as an output named by
/// `flag`: the folder exists and is writable, the path is not a folder, and it is not
/// one of `inputs` (`-` and missing inputs are skipped).
///
/// # Errors
/// [`Error::InvalidParameter`] naming `flag` for a missing or read-only folder or a
/// folder as output; [`Error::OutputIsInput`] when the output is an input.
pub fn check_output(flag: Param, path: &Path, inputs: &[&Path]) -> Result<()> {
    let target = classify(flag, path)?;
    let Target::Regular(real) = &target else {
        return Ok(());
    };
    let dir = folder_of(real);
    match std::fs::metadata(&dir) {
        Ok(m) if m.is_dir() => {}
        Ok(_) => {
            return Err(Error::invalid(
                flag,
                path.display(),
                &format!("{} is not a folder", dir.display()),
            ))
        }
        Err(_) => {
            return Err(Error::invalid(
                flag,
                path.display(),
                &format!("the folder {} does not exist", dir.display()),
            ))
        }
    }
    if !writable_dir(&dir) {
        return Err(Error::invalid(
            flag,
            path.display(),
            &format!("the folder {} is not writable", dir.display()),
        ));
    }
    if identity(real).is_some() {
        for input in inputs {
            if input.as_os_str() != "-" && same_file(real, input) {
                return Err(Error::OutputIsInput {
                    output: path.to_path_buf(),
                    input: input.to_path_buf(),
                });
            }
        }
    }
    Ok(())
}

#[cfg(unix)]
fn writable_dir(dir: &Path) -> bool {
    use std::os::unix::ffi::OsStrExt;
    let Ok(c) = std::ffi::CString::new(dir.as_os_str().as_bytes()) else {
        return false;
    };
    // SAFETY: `c` is a valid NUL-terminated path; access(2) only reads it.
    unsafe { libc::access(c.as_ptr(), libc::W_OK | libc::X_OK) == 0 }
}

#[cfg(not(unix))]
fn writable_dir(dir: &Path) -> bool {
    std::fs::metadata(dir).is_ok_and(|m| !m.permissions().readonly())
}

/// Bytes free for an unprivileged user on the file system holding `folder`
/// (`statvfs(3)`: available blocks times the fragment size); `None` when unknown.
pub fn free_bytes(folder: &Path) -> Option<u64> {
    #[cfg(unix)]
    {
        use std::os::unix::ffi::OsStrExt;
        let c = std::ffi::CString::new(folder.as_os_str().as_bytes()).ok()?;
        // SAFETY: statvfs fills the zeroed struct it is given; `c` is NUL-terminated.
        unsafe {
            let mut st: libc::statvfs = std::mem::zeroed();
            if libc::statvfs(c.as_ptr(), &mut st) != 0 {
                return None;
            }
            Some((st.f_bavail as u64).saturating_mul(st.f_frsize as u64))
        }
    }
    #[cfg(not(unix))]
    {
        let _ = folder;
        None
    }
}

/// Refuses, before anything is written, an output of `bytes` that cannot fit in the
/// free space of `folder`'s file system (the request is named by `flag`). Unknown free
/// space (or a folder that does not exist yet) is not an error.
///
/// # Errors
/// [`Error::InvalidParameter`] naming `flag`.
pub fn check_free_space(flag: Param, folder: &Path, bytes: u64) -> Result<()> {
    match free_bytes(folder) {
        Some(free) if bytes > free => Err(Error::invalid(
            flag,
            format!("({bytes} bytes of output)"),
            &format!(
                "only {free} bytes are free on the file system of {}",
                folder.display()
            ),
        )),
        _ => Ok(()),
    }
}

enum Sink {
    Temp {
        // Declared first so it is dropped first: the registry slot is freed before the
        // NamedTempFile removes its file, so a signal cannot unlink a reused name.
        slot: Slot,
        file: tempfile::NamedTempFile<File>,
        target: PathBuf,
    },
    Stream(i32),
    Direct(File),
}

/// One output file being written (see the module documentation). Nothing reaches a
/// regular target until [`commit`](Self::commit); dropping an uncommitted `SafeFile`
/// removes its temporary file.
pub struct SafeFile {
    user_path: PathBuf,
    sink: Sink,
}

impl std::fmt::Debug for SafeFile {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SafeFile")
            .field("path", &self.user_path)
            .finish_non_exhaustive()
    }
}

impl SafeFile {
    /// Starts writing `path`.
    ///
    /// # Errors
    /// [`Error::Io`] naming `path` (never the temporary file) when the target cannot be
    /// opened or the temporary file cannot be created; [`Error::InvalidParameter`]
    /// naming [`Param::Output`] for a folder.
    pub fn create(path: &Path) -> Result<SafeFile> {
        let io = |e| io_err(path, e);
        let sink = match classify(Param::Output, path)? {
            Target::Stream(fd) => Sink::Stream(fd),
            Target::Direct(p) => Sink::Direct(
                std::fs::OpenOptions::new()
                    .write(true)
                    .open(&p)
                    .map_err(io)?,
            ),
            Target::Regular(real) => {
                let dir = folder_of(&real);
                let name = real.file_name().expect("checked by classify");
                let mut prefix = std::ffi::OsString::from(".");
                prefix.push(name);
                prefix.push(".");
                let mut b = tempfile::Builder::new();
                b.prefix(&prefix).suffix(".tmp");
                // O_EXCL under a random name; new files get the usual 0666 less the umask,
                // as `>` would give. (`make_in` leaves the OS error as it is, so messages
                // name the user's path, not the temporary one.)
                let file = b
                    .make_in(&dir, |p| {
                        let mut o = std::fs::OpenOptions::new();
                        o.write(true).create_new(true);
                        #[cfg(unix)]
                        std::os::unix::fs::OpenOptionsExt::mode(&mut o, 0o666);
                        o.open(p)
                    })
                    .map_err(io)?;
                let slot = Slot(register(file.path()));
                #[cfg(unix)]
                if let Ok(m) = std::fs::metadata(&real) {
                    use std::os::unix::fs::MetadataExt;
                    // Keep owner (when allowed: as root) and mode of the file replaced.
                    let _ = std::os::unix::fs::fchown(file.as_file(), Some(m.uid()), Some(m.gid()));
                    file.as_file()
                        .set_permissions(m.permissions())
                        .map_err(io)?;
                }
                Sink::Temp {
                    file,
                    target: real,
                    slot,
                }
            }
        };
        Ok(SafeFile {
            user_path: path.to_path_buf(),
            sink,
        })
    }

    /// The path as the user gave it.
    pub fn path(&self) -> &Path {
        &self.user_path
    }

    /// Flushes to disk and puts the file in place (renames the temporary file over the
    /// target; direct targets are only flushed).
    ///
    /// # Errors
    /// [`Error::Io`] naming the user's path.
    pub fn commit(self) -> Result<()> {
        let path = self.user_path;
        let io = |e| io_err(&path, e);
        match self.sink {
            Sink::Stream(fd) => {
                if fd == 1 {
                    std::io::stdout().flush().map_err(io)
                } else {
                    std::io::stderr().flush().map_err(io)
                }
            }
            Sink::Direct(mut f) => f.flush().map_err(io),
            Sink::Temp { file, target, slot } => {
                file.as_file().sync_all().map_err(io)?;
                let r = file.persist(&target).map(|_| ()).map_err(|e| io(e.error));
                drop(slot);
                r?;
                sync_folder(&folder_of(&target)).map_err(io)
            }
        }
    }
}

/// Flushes a folder's entries to disk (fsync(2) of the folder), so that a rename into
/// it survives a power cut, not only the process (the file's own data was synced before
/// the rename). POSIX only; elsewhere the rename is as durable as the OS makes it. A file
/// system that cannot sync a folder (EINVAL, as some network and FUSE ones answer) is not
/// an error: the file is in place, as durable as that file system allows.
fn sync_folder(dir: &Path) -> std::io::Result<()> {
    #[cfg(unix)]
    {
        match File::open(dir)?.sync_all() {
            Err(e) if e.raw_os_error() == Some(libc::EINVAL) => Ok(()),
            r => r,
        }
    }
    #[cfg(not(unix))]
    {
        let _ = dir;
        Ok(())
    }
}

/// A registry slot, freed when dropped.
struct Slot(Option<usize>);

impl Drop for Slot {
    fn drop(&mut self) {
        unregister(self.0.take());
    }
}

impl Write for SafeFile {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        match &mut self.sink {
            Sink::Temp { file, .. } => file.as_file_mut().write(buf),
            Sink::Stream(1) => std::io::stdout().write(buf),
            Sink::Stream(_) => std::io::stderr().write(buf),
            Sink::Direct(f) => f.write(buf),
        }
    }

    fn write_all(&mut self, buf: &[u8]) -> std::io::Result<()> {
        match &mut self.sink {
            Sink::Temp { file, .. } => file.as_file_mut().write_all(buf),
            Sink::Stream(1) => std::io::stdout().lock().write_all(buf),
            Sink::Stream(_) => std::io::stderr().lock().write_all(buf),
            Sink::Direct(f) => f.write_all(buf),
        }
    }

    fn flush(&mut self) -> std::io::Result<()> {
        match &mut self.sink {
            Sink::Temp { file, .. } => file.as_file_mut().flush(),
            Sink::Stream(1) => std::io::stdout().flush(),
            Sink::Stream(_) => std::io::stderr().flush(),
            Sink::Direct(f) => f.flush(),
        }
    }
}

/// Writes `bytes` to `path` through a [`SafeFile`].
///
/// # Errors
/// As [`SafeFile::create`] and [`SafeFile::commit`]; every error names `path`.
///
/// # Examples
/// ```
/// let dir = tempfile::tempdir().unwrap();
/// let p = dir.path().join("t.csv");
/// gyronoise::output::write_file(&p, b"tau,adev\n").unwrap();
/// assert_eq!(std::fs::read(&p).unwrap(), b"tau,adev\n");
/// ```
pub fn write_file(path: &Path, bytes: &[u8]) -> Result<()> {
    let mut f = SafeFile::create(path)?;
    f.write_all(bytes).map_err(|e| io_err(path, e))?;
    f.commit()
}

// The registry of live temporary files: fixed slots the signal handler can read without
// locks or allocation (a path is leaked once registered, so the handler never reads freed
// memory; a few hundred bytes per output file).
const SLOTS: usize = 256;
#[allow(clippy::declare_interior_mutable_const)]
const EMPTY: AtomicPtr<libc::c_char> = AtomicPtr::new(std::ptr::null_mut());
static LIVE: [AtomicPtr<libc::c_char>; SLOTS] = [EMPTY; SLOTS];

fn register(p: &Path) -> Option<usize> {
    #[cfg(unix)]
    {
        use std::os::unix::ffi::OsStrExt;
        let c = std::ffi::CString::new(p.as_os_str().as_bytes()).ok()?;
        let raw = c.into_raw();
        for (i, slot) in LIVE.iter().enumerate() {
            if slot
                .compare_exchange(
                    std::ptr::null_mut(),
                    raw,
                    Ordering::AcqRel,
                    Ordering::Relaxed,
                )
                .is_ok()
            {
                return Some(i);
            }
        }
        // SAFETY: `raw` came from `into_raw` above and was not stored anywhere.
        drop(unsafe { std::ffi::CString::from_raw(raw) });
        None
    }
    #[cfg(not(unix))]
    {
        let _ = p;
        None
    }
}

fn unregister(slot: Option<usize>) {
    if let Some(i) = slot {
        // Leaked on purpose: a signal handler may be reading it right now.
        LIVE[i].store(std::ptr::null_mut(), Ordering::Release);
    }
}

/// The number of temporary files currently registered (for tests).
pub fn live_temporaries() -> usize {
    LIVE.iter()
        .filter(|s| !s.load(Ordering::Acquire).is_null())
        .count()
}

/// Unlinks every registered temporary file. Async-signal-safe: atomic loads and
/// unlink(2) of leaked, NUL-terminated paths, no allocation, no lock.
#[cfg(unix)]
fn remove_live_temporaries() {
    for slot in &LIVE {
        let p = slot.load(Ordering::Acquire);
        if !p.is_null() {
            // SAFETY: `p` is a leaked, NUL-terminated CString (never freed, see
            // `unregister`); unlink(2) is async-signal-safe.
            unsafe {
                libc::unlink(p);
            }
        }
    }
}

/// Removes the registered temporary files when SIGINT, SIGTERM or SIGHUP arrives, then
/// ends the process with that signal's default action (130 for SIGINT in a shell). For a
/// program's `main`; call once.
///
/// The handlers are added through signal-hook, which chains them: a handler installed
/// before (by an embedding program or another library) still runs first, and nothing
/// installed through signal-hook later is overwritten.
pub fn install_signal_cleanup() {
    #[cfg(unix)]
    for sig in [libc::SIGINT, libc::SIGTERM, libc::SIGHUP] {
        // SAFETY: the action only calls async-signal-safe code: the unlinks above and
        // signal-hook's `emulate_default_handler` (documented async-signal-safe: it
        // restores the default action and re-raises the signal).
        let registered = unsafe {
            signal_hook::low_level::register(sig, move || {
                remove_live_temporaries();
                let _ = signal_hook::low_level::emulate_default_handler(sig);
            })
        };
        // Registration fails only for a forbidden signal (SIGKILL, SIGSTOP...), which
        // these are not; without it the temporary files are left, as before.
        let _ = registered;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(unix)]
    use std::os::unix::fs::PermissionsExt;

    #[test]
    fn replaces_regular_file_keeping_mode_and_leaving_no_temporary() {
        let d = tempfile::tempdir().unwrap();
        let p = d.path().join("out.csv");
        std::fs::write(&p, "old").unwrap();
        #[cfg(unix)]
        std::fs::set_permissions(&p, std::fs::Permissions::from_mode(0o600)).unwrap();
        write_file(&p, b"new").unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), b"new");
        #[cfg(unix)]
        assert_eq!(
            std::fs::metadata(&p).unwrap().permissions().mode() & 0o777,
            0o600
        );
        assert_eq!(std::fs::read_dir(d.path()).unwrap().count(), 1);
    }

    #[cfg(unix)]
    #[test]
    fn symlink_target_written_link_kept() {
        let d = tempfile::tempdir().unwrap();
        let real = d.path().join("real.csv");
        std::fs::write(&real, "old").unwrap();
        let sub = d.path().join("sub");
        std::fs::create_dir(&sub).unwrap();
        let link = sub.join("link.csv");
        std::os::unix::fs::symlink("../real.csv", &link).unwrap();
        write_file(&link, b"new").unwrap();
        assert!(std::fs::symlink_metadata(&link)
            .unwrap()
            .file_type()
            .is_symlink());
        assert_eq!(std::fs::read(&real).unwrap(), b"new");
        // A dangling link: its target is created.
        let dangling = d.path().join("dangling");
        std::os::unix::fs::symlink("made.csv", &dangling).unwrap();
        write_file(&dangling, b"x").unwrap();
        assert_eq!(std::fs::read(d.path().join("made.csv")).unwrap(), b"x");
    }

    #[cfg(unix)]
    #[test]
    fn devices_and_fifos_are_written_not_replaced() {
        write_file(Path::new("/dev/null"), b"discarded").unwrap();
        let m = std::fs::metadata("/dev/null").unwrap();
        assert!(!m.is_file());
        let d = tempfile::tempdir().unwrap();
        let fifo = d.path().join("fifo");
        let c = std::ffi::CString::new(fifo.to_str().unwrap()).unwrap();
        // SAFETY: valid path.
        assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0);
        let reader = {
            let fifo = fifo.clone();
            std::thread::spawn(move || std::fs::read(fifo).unwrap())
        };
        write_file(&fifo, b"through the pipe").unwrap();
        assert_eq!(reader.join().unwrap(), b"through the pipe");
        use std::os::unix::fs::FileTypeExt;
        assert!(std::fs::symlink_metadata(&fifo)
            .unwrap()
            .file_type()
            .is_fifo());
    }

    #[test]
    fn failed_write_leaves_old_file_and_no_temporary() {
        let d = tempfile::tempdir().unwrap();
        let p = d.path().join("out.csv");
        std::fs::write(&p, "precious").unwrap();
        {
            let mut f = SafeFile::create(&p).unwrap();
            f.write_all(b"half").unwrap();
            assert!(live_temporaries() >= 1);
            // Dropped without commit: an error path.
        }
        assert_eq!(std::fs::read(&p).unwrap(), b"precious");
        assert_eq!(std::fs::read_dir(d.path()).unwrap().count(), 1);
    }

    #[test]
    fn checks_refuse_missing_folder_folder_target_and_input() {
        let d = tempfile::tempdir().unwrap();
        let missing = d.path().join("nope").join("f.svg");
        let e = check_output(Param::Plot, &missing, &[]).unwrap_err();
        assert!(matches!(e, Error::InvalidParameter { param, .. } if param == Param::Plot));
        let e = check_output(Param::Output, d.path(), &[]).unwrap_err();
        assert!(matches!(e, Error::InvalidParameter { .. }));
        let input = d.path().join("in.txt");
        std::fs::write(&input, "1\n").unwrap();
        let e = check_output(Param::Output, &input, &[&input]).unwrap_err();
        assert!(matches!(e, Error::OutputIsInput { .. }));
        #[cfg(unix)]
        {
            let link = d.path().join("alias");
            std::os::unix::fs::symlink(&input, &link).unwrap();
            let e = check_output(Param::Output, &link, &[&input]).unwrap_err();
            assert!(matches!(e, Error::OutputIsInput { .. }));
            let e = check_output(Param::Output, &input, &[&link]).unwrap_err();
            assert!(matches!(e, Error::OutputIsInput { .. }));
        }
        check_output(Param::Output, &d.path().join("new.csv"), &[&input]).unwrap();
        check_output(Param::Output, Path::new("/dev/null"), &[&input]).unwrap();
    }

    #[test]
    fn errors_name_the_users_path() {
        let d = tempfile::tempdir().unwrap();
        let p = d.path().join("gone").join("x.csv");
        let e = write_file(&p, b"x").unwrap_err().to_string();
        assert!(e.starts_with(&p.display().to_string()), "{e}");
        assert!(!e.contains(".x.csv."), "{e}");
    }
}
