//! Output folders and atomic file writes.
//!
//! A command refuses a non-empty output folder unless forced, and every
//! file goes through [`AtomicFile`]: written under a hidden temporary name in
//! the same folder and renamed into place only when complete, so an
//! interrupted run never leaves a half-written file under its real name.
//! Each file put in place is recorded in the folder's [`manifest`] with its
//! size and SHA-256: `--force` removes only what the manifest lists and is
//! still as written, and no file the program did not write (or that was
//! changed since) is overwritten. Temporary and probe files carry this
//! run's tag ([`names`]) and are created exclusively, so a link planted at
//! one of the program's own names is never followed and no file of the
//! user's matches them. A folder the program makes inside its output
//! (`plots/`, `frames/`, a sweep's `points/` and point folders) that is a
//! link is refused, never followed, and one command at a time writes a
//! folder ([`lock`]).

mod files;
pub mod lock;
pub mod manifest;
pub mod names;

use crate::error::{InputError, SimError};
use manifest::{Manifest, Written, create_exclusive};
use sha2::{Digest, Sha256};
use std::fs::{self, File};
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex, MutexGuard};

/// The completeness record of a race or batch folder, removed first and
/// written last.
pub const SUMMARY_FILE: &str = "summary.json";

/// A prepared output folder and its manifest.
#[derive(Debug, Clone)]
pub struct OutputDir {
    path: PathBuf,
    manifest: Arc<Mutex<Manifest>>,
    /// This process's lock on the folder, held while any handle lives.
    _lock: Option<Arc<lock::FolderLock>>,
}

impl OutputDir {
    /// Creates `path` if needed, locks it for this process (another
    /// command writing it: exit 2, naming it and that process) and checks
    /// it can be written. A folder that exists and is not empty is refused
    /// unless `force`.
    /// A folder that is itself a link is the user's choice and is
    /// followed; what the program writes there is still recorded and
    /// removed only by its manifest.
    pub fn prepare(path: &Path, force: bool) -> Result<Self, SimError> {
        let label = path.display().to_string();
        if path.exists() && !path.is_dir() {
            return Err(InputError::file(&label, "output path exists and is not a folder").into());
        }
        fs::create_dir_all(path).map_err(|e| InputError::file(&label, format!("cannot create output folder: {e}")))?;
        let lock = lock::lock(path, true)?;
        let mut entries =
            fs::read_dir(path).map_err(|e| InputError::file(&label, format!("cannot read output folder: {e}")))?;
        let had_files = entries.next().is_some();
        if had_files && !force {
            return Err(InputError::file(
                &label,
                "output folder is not empty; pass --force to write into it anyway",
            )
            .into());
        }
        let probe = path.join(names::temporary_name("greyhound-sim-probe"));
        create_exclusive(&probe)
            .and_then(|_| fs::remove_file(&probe))
            .map_err(|e| InputError::file(&label, format!("output folder is not writable: {e}")))?;
        let manifest = Manifest::open(path, had_files)?;
        Ok(Self {
            path: path.to_path_buf(),
            manifest: Arc::new(Mutex::new(manifest)),
            _lock: lock,
        })
    }

    /// [`OutputDir::prepare`] of the folder `root/parts…`, one the program
    /// makes inside its output (a sweep's shard or point folder): none of
    /// `parts` may be a link (exit 2, naming it), nor a name the program
    /// does not write.
    pub fn prepare_below(root: &Path, parts: &[&str], force: bool) -> Result<Self, SimError> {
        Self::prepare(&inside(root, parts)?, force)
    }

    /// Prepares the output folder of a command's run. With `force`, what an
    /// earlier run of the program wrote there and is still as written is
    /// removed first, its completeness record `summary.json` before
    /// anything else, so a run stopped half-way never leaves a folder that
    /// looks complete but mixes two runs; files the user added or changed
    /// stay, named on stderr, and stale temporaries of a killed run go.
    pub fn for_run(path: &Path, force: bool) -> Result<Self, SimError> {
        let out = Self::prepare(path, force)?;
        if force {
            out.remove_own(&|_| true, SUMMARY_FILE)?;
        }
        Ok(out)
    }

    /// The folder `name` inside this one, created (and recorded as the
    /// program's) if it is not there; one that is there is written into.
    /// One that is a link is refused (exit 2, naming it), never followed.
    pub fn subdir(&self, name: &str) -> Result<OutputDir, SimError> {
        let path = self.path.join(name);
        refuse_link(&path, name)?;
        match fs::symlink_metadata(&path) {
            Err(e) if e.kind() == io::ErrorKind::NotFound => {
                fs::create_dir(&path).map_err(|e| SimError::io(&path, e))?;
                self.manifest().record_dir(name)?;
            }
            Err(e) => return Err(SimError::io(&path, e)),
            Ok(m) if !m.is_dir() => {
                return Err(InputError::file(path.display().to_string(), "exists and is not a folder").into());
            }
            Ok(_) => {}
        }
        OutputDir::prepare(&path, true)
    }

    /// The folder's path.
    pub fn path(&self) -> &Path {
        &self.path
    }

    fn manifest(&self) -> MutexGuard<'_, Manifest> {
        self.manifest.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// Removes what the program wrote in this folder before (files still
    /// as written, folders it made once empty) whose name satisfies
    /// `select`, `first` before the rest; what was changed since is kept
    /// and named on stderr.
    pub fn remove_own(&self, select: &dyn Fn(&str) -> bool, first: &str) -> Result<(), SimError> {
        self.manifest().remove_own(select, first)
    }

    /// Removes the files this run put in the folder (still as written), so
    /// a run that failed part-way leaves nothing new; what the run removed
    /// first (its own earlier files, by `--force`) stays removed.
    pub fn roll_back(&self) -> Result<(), SimError> {
        self.manifest().roll_back()
    }

    /// Removes the temporaries an earlier, killed run left here (the
    /// program's temporary pattern with another run's tag; a user's
    /// `.NAME.tmp` does not match), as `--force` does: a command that
    /// replaces only some of a folder's files (`render`) calls it so its
    /// rerun after a kill leaves none.
    pub fn remove_stale_temporaries(&self) -> Result<(), SimError> {
        self.manifest().remove_stale_temporaries()
    }

    /// Whether the file `name` is still as the program wrote it.
    pub fn is_own_file(&self, name: &str) -> bool {
        self.manifest().is_own_file(name)
    }

    /// Refuses (exit 2) when a file the program did not write, or one
    /// changed since, stands at `name`: the program never overwrites it.
    pub fn check_replaceable(&self, name: &str) -> Result<(), SimError> {
        self.manifest().check_replaceable(name)
    }

    /// The SHA-256 (hex) the program recorded for the file `name` it put
    /// in this folder.
    pub fn written_sha256(&self, name: &str) -> Option<String> {
        self.manifest().written(name).map(|w| w.sha256)
    }

    /// Whether the folder held files but no manifest when prepared.
    pub fn is_legacy(&self) -> bool {
        self.manifest().is_legacy()
    }

    /// Moves `from`, a finished file outside the program's naming (a
    /// staging folder's, ffmpeg's temporary), to `name` in this folder,
    /// recorded with `written` (its size and hash; read whole when `None`).
    /// Refused when a file the program did not write stands at `name`.
    pub fn place(&self, name: &str, from: &Path, written: Option<Written>) -> Result<(), SimError> {
        self.check_replaceable(name)?;
        let written = match written {
            Some(w) => w,
            None => Written::of_file(from).map_err(|e| SimError::io(from, e))?,
        };
        place_recorded(&self.manifest, name, from, &self.path.join(name), written)
    }

    /// What the program recorded writing at `name` (size and hash).
    pub fn written(&self, name: &str) -> Option<Written> {
        self.manifest().written(name)
    }

    /// Starts writing `name` inside the folder: refused when a file the
    /// program did not write stands there.
    pub fn create(&self, name: &str) -> Result<AtomicFile, SimError> {
        self.check_replaceable(name)?;
        let mut file = AtomicFile::create(&self.path.join(name))?;
        file.manifest = Some((Arc::clone(&self.manifest), name.to_string()));
        Ok(file)
    }

    /// Writes `name` in one go with `write`.
    pub fn write_with(&self, name: &str, write: impl FnOnce(&mut dyn Write) -> io::Result<()>) -> Result<(), SimError> {
        let mut file = self.create(name)?;
        write(file.writer()).map_err(|e| SimError::io(&file.path, e))?;
        file.commit()
    }
}

/// Refuses (exit 2) `path`, a folder the program makes inside its output
/// under `name`, when it is a link (never followed: it may point at another
/// study) or `name` is not one the program writes.
fn refuse_link(path: &Path, name: &str) -> Result<(), SimError> {
    let label = path.display().to_string();
    if !names::is_own_dir_name(name) {
        return Err(InputError::file(
            label,
            format!(
                "`{}` is not a folder name greyhound-sim writes (one plain name of at most {} bytes)",
                names::excerpt(name),
                names::MAX_NAME_BYTES
            ),
        )
        .into());
    }
    if fs::symlink_metadata(path).is_ok_and(|m| m.file_type().is_symlink()) {
        return Err(InputError::file(
            label,
            "is a link: greyhound-sim never follows a link inside its output folder (it may point at \
             another study); remove the link or choose another output folder",
        )
        .into());
    }
    Ok(())
}

/// The folder `root/parts…`, one the program makes inside its output,
/// checked link by link: a part that is a link, or a name the program does
/// not write, is refused (exit 2, naming it).
pub fn inside(root: &Path, parts: &[&str]) -> Result<PathBuf, SimError> {
    let mut path = root.to_path_buf();
    for part in parts {
        path.push(part);
        refuse_link(&path, part)?;
    }
    Ok(path)
}

/// A hidden scratch folder removed, with everything in it, when dropped:
/// on every way out of the step that uses it (done, an error, a stop), so
/// none is left behind.
#[derive(Debug)]
pub struct ScratchDir {
    dir: OutputDir,
}

impl ScratchDir {
    /// Creates a fresh folder for `path` under this run's temporary name
    /// (`.NAME.<tag>.tmp` beside it: no folder of the user's is ever
    /// taken for it; an earlier, killed run's is cleared by the next
    /// `--force` through its manifest).
    pub fn create(path: &Path) -> Result<Self, SimError> {
        let name = path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let name = names::temporary_name(name.trim_start_matches('.'));
        let path = path.with_file_name(name);
        if let Some(parent) = path.parent() {
            fs::create_dir_all(parent).map_err(|e| SimError::io(parent, e))?;
        }
        fs::create_dir(&path).map_err(|e| SimError::io(&path, e))?;
        Ok(Self {
            dir: OutputDir::prepare(&path, false)?,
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

/// A file being written, with the bytes counted and hashed on the way.
#[derive(Debug)]
pub struct HashedFile {
    file: File,
    hasher: Sha256,
    size: u64,
}

impl Write for HashedFile {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        let n = self.file.write(buf)?;
        self.hasher.update(&buf[..n]);
        self.size += n as u64;
        Ok(n)
    }

    fn flush(&mut self) -> io::Result<()> {
        self.file.flush()
    }
}

/// A file being written under a temporary name; [`AtomicFile::commit`]
/// renames it into place (and records it in its folder's manifest),
/// dropping it uncommitted deletes it.
#[derive(Debug)]
pub struct AtomicFile {
    path: PathBuf,
    tmp: PathBuf,
    writer: Option<BufWriter<HashedFile>>,
    manifest: Option<(Arc<Mutex<Manifest>>, String)>,
}

impl AtomicFile {
    /// Opens a temporary file next to `path`.
    pub fn create(path: &Path) -> Result<Self, SimError> {
        let name = path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let tmp = path.with_file_name(names::temporary_name(&name));
        let file = create_exclusive(&tmp).map_err(|e| SimError::io(&tmp, e))?;
        let file = HashedFile {
            file,
            hasher: Sha256::new(),
            size: 0,
        };
        Ok(Self {
            path: path.to_path_buf(),
            tmp,
            writer: Some(BufWriter::with_capacity(1 << 16, file)),
            manifest: None,
        })
    }

    /// The path the file will have once committed.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The buffered writer.
    pub fn writer(&mut self) -> &mut BufWriter<HashedFile> {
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
        let manifest = self.manifest.take();
        let result = writer
            .into_inner()
            .map_err(|e| SimError::io(&self.tmp, e.into_error()))
            .and_then(|hashed| {
                if sync {
                    hashed.file.sync_all().map_err(|e| SimError::io(&self.tmp, e))?;
                }
                Ok(Written::from_hasher(hashed.size, hashed.hasher))
            })
            .and_then(|written| match &manifest {
                Some((manifest, name)) => place_recorded(manifest, name, &self.tmp, &self.path, written),
                None => fs::rename(&self.tmp, &self.path).map_err(|e| SimError::io(&self.path, e)),
            });
        if result.is_err() {
            let _ = fs::remove_file(&self.tmp);
        }
        result
    }
}

/// Renames `from` to `to`, the file `name` of `manifest`'s folder, recorded
/// as `written` before the rename (a kill between the two leaves a file the
/// next run knows for its own) and as placed after it.
fn place_recorded(
    manifest: &Mutex<Manifest>,
    name: &str,
    from: &Path,
    to: &Path,
    written: Written,
) -> Result<(), SimError> {
    let lock = || manifest.lock().unwrap_or_else(|e| e.into_inner());
    lock().record_intent(name, written)?;
    fs::rename(from, to).map_err(|e| SimError::io(to, e))?;
    lock().record_placed(name);
    Ok(())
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
        let mut f = out.create("a.csv").unwrap();
        writeln!(f.writer(), "half").unwrap();
        drop(f);
        assert_eq!(fs::read_dir(&dir).unwrap().count(), 0, "no temp or partial file left");
        out.write_with("b.csv", |w: &mut dyn Write| writeln!(w, "whole"))
            .unwrap();
        assert_eq!(fs::read_to_string(dir.join("b.csv")).unwrap(), "whole\n");
        // Now non-empty: refused without force, accepted with it.
        assert!(matches!(OutputDir::prepare(&dir, false), Err(SimError::Input(_))));
        assert!(OutputDir::prepare(&dir, true).is_ok());
        fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_legacy_folder_stays_legacy_for_every_writer() {
        let dir = scratch("legacy");
        fs::create_dir_all(&dir).unwrap();
        // Written before manifests: no record of it.
        fs::write(dir.join("old.png"), "old").unwrap();
        fs::write(dir.join("mine.txt"), "mine").unwrap();
        let first = OutputDir::for_run(&dir, true).unwrap();
        first.write_with("a.md", |w| writeln!(w, "a")).unwrap();
        // A second writer in the same folder (as compare's plot is) may
        // still replace the program's own old file name there.
        let second = OutputDir::prepare(&dir, true).unwrap();
        second.write_with("old.png", |w| writeln!(w, "new")).unwrap();
        assert_eq!(fs::read_to_string(dir.join("old.png")).unwrap(), "new\n");
        // A forced run removes what it recorded, and nothing else.
        OutputDir::for_run(&dir, true).unwrap();
        assert!(!dir.join("a.md").exists() && !dir.join("old.png").exists());
        assert_eq!(fs::read_to_string(dir.join("mine.txt")).unwrap(), "mine");
        fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_kill_between_a_files_row_and_its_rename_leaves_it_the_programs_own() {
        let dir = scratch("kill-before-rename");
        let out = OutputDir::prepare(&dir, false).unwrap();
        out.write_with("a.csv", |w| writeln!(w, "first")).unwrap();
        out.write_with("b.csv", |w| writeln!(w, "first")).unwrap();
        // The second version's row is written, then the run is killed
        // before its rename: the first version is still on disk.
        let elsewhere = scratch("kill-before-rename-v2");
        fs::create_dir_all(&elsewhere).unwrap();
        fs::write(elsewhere.join("v2"), "second\n").unwrap();
        let second = Written::of_file(&elsewhere.join("v2")).unwrap();
        out.manifest().record_intent("a.csv", second.clone()).unwrap();
        out.manifest().record_intent("b.csv", second).unwrap();
        drop(out);
        // The user edits b.csv afterwards: that one is theirs.
        fs::write(dir.join("b.csv"), "mine\n").unwrap();
        let again = OutputDir::prepare(&dir, true).unwrap();
        assert!(
            again.is_own_file("a.csv"),
            "the version a killed run left is the program's own"
        );
        assert!(!again.is_own_file("b.csv"), "an edited file is never the program's own");
        again.write_with("a.csv", |w| writeln!(w, "third")).unwrap();
        assert!(again.check_replaceable("b.csv").is_err());
        assert_eq!(fs::read_to_string(dir.join("b.csv")).unwrap(), "mine\n");
        fs::remove_dir_all(&dir).unwrap();
        fs::remove_dir_all(&elsewhere).unwrap();
    }

    #[test]
    fn a_failed_commit_leaves_no_temp_file() {
        let dir = scratch("failed-commit");
        let out = OutputDir::prepare(&dir, false).unwrap();
        // A non-empty folder put where the file should go after it was
        // started: the rename fails.
        let mut f = out.create("a.csv").unwrap();
        fs::create_dir_all(dir.join("a.csv/inside")).unwrap();
        writeln!(f.writer(), "whole").unwrap();
        let tmp = dir.join(names::temporary_name("a.csv"));
        assert!(tmp.exists());
        assert!(matches!(f.commit(), Err(SimError::Io { .. })));
        assert!(!tmp.exists(), "temp file left after a failed commit");
        fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_scratch_folder_is_removed_on_every_way_out() {
        let dir = scratch("scratch-dir");
        let inner = dir.join(".race-7");
        let failing = || -> Result<(), SimError> {
            let s = ScratchDir::create(&inner)?;
            s.out().write_with("runners.csv", |w| writeln!(w, "tick"))?;
            assert!(s.out().path().join("runners.csv").exists());
            assert!(s.out().path().starts_with(&dir));
            Err(SimError::Runtime("a step failed".into()))
        };
        assert!(failing().is_err());
        assert_eq!(
            fs::read_dir(&dir).unwrap().count(),
            0,
            "scratch folder left after an error"
        );
        fs::remove_dir_all(&dir).unwrap();
    }
}
