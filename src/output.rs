//! Output folders and atomic file writes.
//!
//! A command refuses a non-empty output folder unless forced, and every
//! file goes through [`AtomicFile`]: written under a hidden temporary name in
//! the same folder and renamed into place only when complete, so an
//! interrupted run never leaves a half-written file under its real name.

use crate::error::{InputError, SimError};
use std::fs::{self, File};
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};

/// A prepared output folder.
#[derive(Debug, Clone)]
pub struct OutputDir {
    path: PathBuf,
}

impl OutputDir {
    /// Creates `path` if needed and checks it can be written. A folder that
    /// exists and is not empty is refused unless `force`.
    pub fn prepare(path: &Path, force: bool) -> Result<Self, SimError> {
        let label = path.display().to_string();
        if path.exists() {
            if !path.is_dir() {
                return Err(InputError::file(&label, "output path exists and is not a folder").into());
            }
            let mut entries =
                fs::read_dir(path).map_err(|e| InputError::file(&label, format!("cannot read output folder: {e}")))?;
            if entries.next().is_some() && !force {
                return Err(InputError::file(
                    &label,
                    "output folder is not empty; pass --force to write into it anyway",
                )
                .into());
            }
        }
        fs::create_dir_all(path).map_err(|e| InputError::file(&label, format!("cannot create output folder: {e}")))?;
        let probe = path.join(".greyhound-sim-write-test");
        File::create(&probe)
            .and_then(|_| fs::remove_file(&probe))
            .map_err(|e| InputError::file(&label, format!("output folder is not writable: {e}")))?;
        Ok(Self {
            path: path.to_path_buf(),
        })
    }

    /// The folder's path.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Starts writing `name` inside the folder.
    pub fn create(&self, name: &str) -> Result<AtomicFile, SimError> {
        AtomicFile::create(&self.path.join(name))
    }

    /// Writes `name` in one go with `write`.
    pub fn write_with(&self, name: &str, write: impl FnOnce(&mut dyn Write) -> io::Result<()>) -> Result<(), SimError> {
        let mut file = self.create(name)?;
        write(file.writer()).map_err(|e| SimError::io(&file.path, e))?;
        file.commit()
    }
}

/// A hidden scratch folder removed, with everything in it, when dropped:
/// on every way out of the step that uses it (done, an error, a stop), so
/// none is left behind.
#[derive(Debug)]
pub struct ScratchDir {
    dir: OutputDir,
}

impl ScratchDir {
    /// Creates `path` afresh (an old one of an earlier run is cleared).
    pub fn create(path: &Path) -> Result<Self, SimError> {
        if path.exists() {
            fs::remove_dir_all(path).map_err(|e| SimError::io(path, e))?;
        }
        Ok(Self {
            dir: OutputDir::prepare(path, false)?,
        })
    }

    /// The folder, to write into.
    pub fn out(&self) -> &OutputDir {
        &self.dir
    }
}

impl Drop for ScratchDir {
    fn drop(&mut self) {
        let _ = fs::remove_dir_all(self.dir.path());
    }
}

/// A file being written under a temporary name; [`AtomicFile::commit`]
/// renames it into place, dropping it uncommitted deletes it.
#[derive(Debug)]
pub struct AtomicFile {
    path: PathBuf,
    tmp: PathBuf,
    writer: Option<BufWriter<File>>,
}

impl AtomicFile {
    /// Opens a temporary file next to `path`.
    pub fn create(path: &Path) -> Result<Self, SimError> {
        let name = path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let tmp = path.with_file_name(format!(".{name}.tmp"));
        let file = File::create(&tmp).map_err(|e| SimError::io(&tmp, e))?;
        Ok(Self {
            path: path.to_path_buf(),
            tmp,
            writer: Some(BufWriter::with_capacity(1 << 16, file)),
        })
    }

    /// The path the file will have once committed.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The buffered writer.
    pub fn writer(&mut self) -> &mut BufWriter<File> {
        self.writer.as_mut().expect("writer present until commit")
    }

    /// Flushes, syncs and renames the file into place.
    /// On failure (a full disk at the last flush, a rename refused) the
    /// temporary file is removed too.
    pub fn commit(self) -> Result<(), SimError> {
        self.commit_with(true)
    }

    /// As [`AtomicFile::commit`] without the sync: never a partial file
    /// under the final name, but not on disk before the kernel writes it
    /// (for files written by the thousand, such as replay frames).
    pub fn commit_unsynced(self) -> Result<(), SimError> {
        self.commit_with(false)
    }

    fn commit_with(mut self, sync: bool) -> Result<(), SimError> {
        let writer = self.writer.take().expect("commit once");
        let result = writer
            .into_inner()
            .map_err(|e| SimError::io(&self.tmp, e.into_error()))
            .and_then(|file| {
                if sync {
                    file.sync_all().map_err(|e| SimError::io(&self.tmp, e))
                } else {
                    Ok(())
                }
            })
            .and_then(|()| fs::rename(&self.tmp, &self.path).map_err(|e| SimError::io(&self.path, e)));
        if result.is_err() {
            let _ = fs::remove_file(&self.tmp);
        }
        result
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        if self.writer.take().is_some() {
            let _ = fs::remove_file(&self.tmp);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("greyhound-sim-output-{name}-{}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        dir
    }

    #[test]
    fn uncommitted_files_vanish_and_committed_files_appear() {
        let dir = scratch("atomic");
        let out = OutputDir::prepare(&dir, false).unwrap();
        let mut f = out.create("a.txt").unwrap();
        writeln!(f.writer(), "half").unwrap();
        drop(f);
        assert_eq!(fs::read_dir(&dir).unwrap().count(), 0, "no temp or partial file left");
        out.write_with("b.txt", |w: &mut dyn Write| writeln!(w, "whole"))
            .unwrap();
        assert_eq!(fs::read_to_string(dir.join("b.txt")).unwrap(), "whole\n");
        // Now non-empty: refused without force, accepted with it.
        assert!(matches!(OutputDir::prepare(&dir, false), Err(SimError::Input(_))));
        assert!(OutputDir::prepare(&dir, true).is_ok());
        fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_failed_commit_leaves_no_temp_file() {
        let dir = scratch("failed-commit");
        let out = OutputDir::prepare(&dir, false).unwrap();
        // A non-empty folder where the file should go: the rename fails.
        fs::create_dir_all(dir.join("a.txt/inside")).unwrap();
        let mut f = out.create("a.txt").unwrap();
        writeln!(f.writer(), "whole").unwrap();
        assert!(dir.join(".a.txt.tmp").exists());
        assert!(matches!(f.commit(), Err(SimError::Io { .. })));
        assert!(!dir.join(".a.txt.tmp").exists(), "temp file left after a failed commit");
        fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_scratch_folder_is_removed_on_every_way_out() {
        let dir = scratch("scratch-dir");
        let inner = dir.join(".race-7");
        let failing = || -> Result<(), SimError> {
            let s = ScratchDir::create(&inner)?;
            s.out().write_with("runners.csv", |w| writeln!(w, "tick"))?;
            assert!(inner.join("runners.csv").exists());
            Err(SimError::Runtime("a step failed".into()))
        };
        assert!(failing().is_err());
        assert!(!inner.exists(), "scratch folder left after an error");
        fs::remove_dir_all(&dir).unwrap();
    }
}
