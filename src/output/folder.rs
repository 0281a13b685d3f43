//! Where results go. Every output is rendered in memory first. A command's output folder is
//! written whole as a temporary folder beside `--out` and swapped into place in one step, so
//! a reader (or a kill) sees the old outputs or the new, never a mix; a single output file is
//! written to a temporary name and renamed. A run holds a lock on `--out` from its start, so
//! a second run into the same place fails at once, naming the holder; it also clears what an
//! earlier, killed run left behind.

use serde::Serialize;
use std::fs::{File, TryLockError};
use std::io::{Read, Seek, Write};
use std::path::{Path, PathBuf};

use crate::error::{Error, Result};
use crate::output::format::json_bytes;

/// The file in every output folder that says sifrc wrote it (and what is in it).
pub const MANIFEST: &str = "manifest.json";

/// Write `bytes` to `path` atomically (temporary file in the same folder, then rename).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let dir = path.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let tmp = dir.join(format!(".{name}.tmp-{}", std::process::id()));
    let write = || -> std::io::Result<()> {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    };
    write().map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        Error::io(path, e)
    })
}

/// `--out` of a running command, locked for it: where its outputs will go, once computed.
pub struct Output {
    path: PathBuf,
    /// Held (flock) until the outputs are in place; the file names the holder.
    _lock: File,
}

/// `.NAME.SUFFIX` beside `path`.
fn beside(path: &Path, suffix: &str) -> PathBuf {
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    parent(path).join(format!(".{name}.{suffix}"))
}

fn parent(path: &Path) -> &Path {
    path.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."))
}

impl Output {
    /// Lock `path` for `holder` (a description of this run) and clear the temporary files of
    /// earlier runs that were killed. An existing folder must be one sifrc wrote (or empty).
    pub fn lock(path: &Path, holder: &str) -> Result<Output> {
        let dir = parent(path);
        std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
        let lock_path = beside(path, "lock");
        let io = |e: std::io::Error| Error::io(&lock_path, e);
        let mut lock = File::options()
            .read(true)
            .write(true)
            .create(true)
            .truncate(false)
            .open(&lock_path)
            .map_err(io)?;
        match lock.try_lock() {
            Ok(()) => {}
            Err(TryLockError::WouldBlock) => {
                let mut who = String::new();
                let _ = lock.read_to_string(&mut who);
                return Err(Error::Usage(format!(
                    "{} is in use by another sifrc run ({}); wait for it to finish or choose another --out",
                    path.display(),
                    who.trim()
                )));
            }
            Err(TryLockError::Error(e)) => return Err(io(e)),
        }
        lock.set_len(0).and_then(|()| lock.rewind()).map_err(io)?;
        write!(lock, "pid {}: {holder}", std::process::id()).map_err(io)?;
        let out = Output { path: path.to_path_buf(), _lock: lock };
        out.clear_leftovers()?;
        Ok(out)
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Where a long command keeps its checkpoint: beside `--out`, so the swap leaves it alone.
    pub fn checkpoint(&self) -> PathBuf {
        let mut name = self.path.as_os_str().to_owned();
        name.push(".partial.jsonl");
        PathBuf::from(name)
    }

    /// Temporary files and folders of earlier runs into this `--out` (no run holds them: this
    /// one holds the lock).
    fn clear_leftovers(&self) -> Result<()> {
        let prefixes: Vec<String> = [beside(&self.path, "tmp-"), beside(&self.checkpoint(), "tmp-")]
            .iter()
            .filter_map(|p| p.file_name().map(|n| n.to_string_lossy().into_owned()))
            .collect();
        let dir = parent(&self.path);
        let entries = std::fs::read_dir(dir).map_err(|e| Error::io(dir, e))?;
        for entry in entries.flatten() {
            let name = entry.file_name().to_string_lossy().into_owned();
            if prefixes.iter().any(|p| name.starts_with(p.as_str())) {
                let p = entry.path();
                let _ = if p.is_dir() { std::fs::remove_dir_all(&p) } else { std::fs::remove_file(&p) };
            }
        }
        Ok(())
    }

    /// Fail now, not after the work, if the folder holds files sifrc did not write.
    pub fn check_folder(&self) -> Result<()> {
        let foreign = self.path.is_file()
            || match std::fs::read_dir(&self.path) {
                Err(e) if e.kind() == std::io::ErrorKind::NotFound => false,
                Err(e) => return Err(Error::io(&self.path, e)),
                Ok(mut entries) => entries.next().is_some() && !self.path.join(MANIFEST).is_file(),
            };
        if foreign {
            return Err(Error::Usage(format!(
                "--out {}: holds files sifrc did not write (no {MANIFEST}); choose a new or empty folder",
                self.path.display()
            )));
        }
        Ok(())
    }

    /// The outputs as a folder: `files` and a manifest of them, written beside `--out` and
    /// swapped into place in one step; the old folder, if any, is removed afterwards.
    pub fn commit_folder(self, command: &str, files: &[(&str, Vec<u8>)]) -> Result<()> {
        self.commit_folder_with(command, files, None::<&()>)
    }

    /// `commit_folder` with more in the manifest: `extra`'s fields beside its own.
    pub fn commit_folder_with<E: Serialize>(
        self,
        command: &str,
        files: &[(&str, Vec<u8>)],
        extra: Option<&E>,
    ) -> Result<()> {
        self.check_folder()?;
        self.commit(command, &[], files, extra)
    }

    /// Where a command writes outputs too large to hold as it computes them: a folder beside
    /// `--out` that `commit_staged` puts in place (and an error leaves to the next run's
    /// clean-up).
    pub fn stage(&self) -> Result<PathBuf> {
        self.check_folder()?;
        let tmp = self.staging();
        std::fs::create_dir_all(&tmp).map_err(|e| Error::io(&tmp, e))?;
        Ok(tmp)
    }

    /// `commit_folder` of a staged folder: `staged` names the files already written there.
    pub fn commit_staged(self, command: &str, staged: &[&str], files: &[(&str, Vec<u8>)]) -> Result<()> {
        self.commit(command, staged, files, None::<&()>)
    }

    fn staging(&self) -> PathBuf {
        beside(&self.path, &format!("tmp-{}", std::process::id()))
    }

    fn commit<E: Serialize>(
        self,
        command: &str,
        staged: &[&str],
        files: &[(&str, Vec<u8>)],
        extra: Option<&E>,
    ) -> Result<()> {
        let tmp = self.staging();
        let written = write_folder(&tmp, command, staged, files, extra)
            .and_then(|()| swap_into_place(&tmp, &self.path));
        if written.is_err() {
            let _ = std::fs::remove_dir_all(&tmp);
        }
        written?;
        let names: Vec<&str> = staged.iter().copied().chain(files.iter().map(|f| f.0)).collect();
        crate::say!("wrote {} under {}", names.join(", "), self.path.display());
        Ok(())
    }

    /// Fail now, not after the work, if a one-file output's place is taken by a folder.
    pub fn check_file(&self) -> Result<()> {
        if self.path.is_dir() {
            return Err(Error::Usage(format!(
                "--out {}: is a folder; give a file name",
                self.path.display()
            )));
        }
        Ok(())
    }

    /// The output as one file, renamed into place.
    pub fn commit_file(self, bytes: &[u8]) -> Result<()> {
        write_atomic(&self.path, bytes)?;
        crate::say!("wrote {}", self.path.display());
        Ok(())
    }
}

/// What a folder holds and what made it; nothing that differs between two runs of the same
/// command (no times, no sizes, which compute times change).
#[derive(Serialize)]
struct Manifest<'a, E> {
    tool: &'static str,
    version: &'static str,
    command: &'a str,
    files: Vec<&'a str>,
    #[serde(flatten)]
    extra: Option<&'a E>,
}

fn write_folder<E: Serialize>(
    tmp: &Path,
    command: &str,
    staged: &[&str],
    files: &[(&str, Vec<u8>)],
    extra: Option<&E>,
) -> Result<()> {
    std::fs::create_dir_all(tmp).map_err(|e| Error::io(tmp, e))?;
    let manifest = Manifest {
        tool: "sifrc",
        version: env!("CARGO_PKG_VERSION"),
        command,
        files: staged.iter().copied().chain(files.iter().map(|(name, _)| *name)).collect(),
        extra,
    };
    let manifest = json_bytes(&manifest)?;
    for (name, bytes) in files.iter().map(|(n, b)| (*n, b)).chain([(MANIFEST, &manifest)]) {
        let path = tmp.join(name);
        // A name may hold a subfolder (`gmns/node.csv`).
        if let Some(parent) = path.parent().filter(|p| *p != tmp) {
            std::fs::create_dir_all(parent).map_err(|e| Error::io(parent, e))?;
        }
        let mut f = File::create(&path).map_err(|e| Error::io(&path, e))?;
        f.write_all(bytes).and_then(|()| f.sync_all()).map_err(|e| Error::io(&path, e))?;
    }
    Ok(())
}

/// Put folder `tmp` at `path`: a plain rename if `path` does not exist, else an atomic
/// exchange of the two (Linux), after which `tmp` holds the old folder and is removed.
fn swap_into_place(tmp: &Path, path: &Path) -> Result<()> {
    if !path.exists() {
        return std::fs::rename(tmp, path).map_err(|e| Error::io(path, e));
    }
    exchange(tmp, path).map_err(|e| Error::io(path, e))?;
    std::fs::remove_dir_all(tmp).map_err(|e| Error::io(tmp, e))
}

#[cfg(target_os = "linux")]
fn exchange(a: &Path, b: &Path) -> std::io::Result<()> {
    use std::os::unix::ffi::OsStrExt;
    let c = |p: &Path| std::ffi::CString::new(p.as_os_str().as_bytes()).map_err(std::io::Error::other);
    let (a, b) = (c(a)?, c(b)?);
    // SAFETY: both arguments are valid NUL-terminated paths that outlive the call, and
    // AT_FDCWD makes them relative to the working directory; renameat2 reads nothing else.
    let rc = unsafe {
        libc::renameat2(libc::AT_FDCWD, a.as_ptr(), libc::AT_FDCWD, b.as_ptr(), libc::RENAME_EXCHANGE)
    };
    if rc == 0 {
        Ok(())
    } else {
        Err(std::io::Error::last_os_error())
    }
}

/// Without an atomic exchange: the old folder steps aside, the new one takes its place.
#[cfg(not(target_os = "linux"))]
fn exchange(a: &Path, b: &Path) -> std::io::Result<()> {
    let old = a.with_extension("old");
    std::fs::rename(b, &old)?;
    std::fs::rename(a, b)?;
    std::fs::rename(old, a)
}
