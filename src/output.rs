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
    pub fn commit(mut self) -> Result<(), SimError> {
        let writer = self.writer.take().expect("commit once");
        let file = writer
            .into_inner()
            .map_err(|e| SimError::io(&self.tmp, e.into_error()))?;
        file.sync_all().map_err(|e| SimError::io(&self.tmp, e))?;
        drop(file);
        fs::rename(&self.tmp, &self.path).map_err(|e| SimError::io(&self.path, e))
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
}
