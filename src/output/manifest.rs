//! The manifest of an output folder: every file and folder greyhound-sim
//! put there, each file with its size and SHA-256, so that a later
//! `--force` removes only what is still as the program wrote it, and a
//! file the user added or edited is never removed or overwritten.
//!
//! The manifest is `.greyhound-sim-manifest.csv` in the folder, rows
//! `kind,name,size,sha256` (`kind`: `file`, `dir` or `gone`; `name` relative
//! to the folder). A row is appended as each file is put in place, with one
//! `write` on a file opened for appending. A file's row is appended *before*
//! the file is renamed into place, so a run stopped at any moment (even by
//! SIGKILL between the rename and the row) leaves nothing of its own
//! unrecorded: a later row for a name is the version the program put or
//! was about to put there, and the file at that name is the program's own
//! when it matches any version recorded for it since it was last removed
//! or given up.
//!
//! A folder that already held files but no manifest was written by hand or
//! by a version before manifests (*legacy*): there the program overwrites
//! the files it writes under its own names, as it always did, and removes
//! nothing.
//!
//! What a manifest says is evidence, never an instruction (anyone with
//! write access to the folder may have edited it): a row counts only for a
//! name the program writes there itself ([`super::names`]: one plain
//! component, of its own kinds), a file is removed only when it is a plain
//! file (not a link, one link only) of the recorded size and hash, and a
//! folder is cleared only when it is a real folder (not a link) of one of
//! its own folder names, by its own manifest, at most a few levels deep. A
//! manifest that is not a plain file with one link (a symbolic link, a hard
//! link to another file, a folder) is refused, naming it (exit 2).

pub use super::files::{Written, create_exclusive, remove_non_folder};
use super::files::{not_plain, not_plain_kind, open_plain};
use super::names::{self, is_own_dir_name, is_own_file_name};
use crate::error::{InputError, SimError};
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, BTreeSet};
use std::fs::{self, File, OpenOptions};
use std::io::{self, Write};
use std::os::unix::fs::{MetadataExt, OpenOptionsExt};
use std::path::{Path, PathBuf};

/// The manifest's file name inside an output folder.
pub const MANIFEST_FILE: &str = ".greyhound-sim-manifest.csv";

/// How deep the program's own folders nest below an output folder
/// (`shards/<point>/shard-I/`): a manifest's folders are never cleared
/// deeper than this.
const MAX_DEPTH: usize = 4;

/// What a row records.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
enum RowKind {
    /// A file put in place, with its size and hash.
    File,
    /// A folder the program created.
    Dir,
    /// A name the program removed (or gave up as no longer its own).
    Gone,
    /// The folder held files of unknown origin when the manifest was
    /// started (a legacy folder: every command writing there since knows).
    Legacy,
    /// A file the program wrote and found changed since: the user's now,
    /// never overwritten, even in a legacy folder.
    Kept,
}

/// One row of the manifest.
#[derive(Debug, Clone, Serialize, Deserialize)]
struct Row {
    kind: RowKind,
    name: String,
    size: Option<u64>,
    sha256: Option<String>,
}

/// The manifest of one folder, kept in memory and appended to on disk.
#[derive(Debug)]
pub struct Manifest {
    folder: PathBuf,
    legacy: bool,
    files: BTreeMap<String, Written>,
    /// Versions recorded for a name before its latest one since it was
    /// last removed or given up: a run killed between a row and its rename
    /// leaves one of these on disk.
    earlier: BTreeMap<String, Vec<Written>>,
    dirs: BTreeSet<String>,
    /// Files the program wrote that were changed since (the user's now).
    kept: BTreeSet<String>,
    log: Option<File>,
    /// The files put in place through this manifest in this process.
    this_run: Vec<String>,
}

impl Manifest {
    /// A manifest of `folder` recording nothing.
    fn empty(folder: &Path) -> Self {
        Self {
            folder: folder.to_path_buf(),
            legacy: false,
            files: BTreeMap::new(),
            earlier: BTreeMap::new(),
            dirs: BTreeSet::new(),
            kept: BTreeSet::new(),
            log: None,
            this_run: Vec::new(),
        }
    }

    /// Reads the manifest of `folder` (none yet: an empty one). `had_files`
    /// says whether the folder held anything before this run: with files
    /// but no manifest it is a legacy folder. A manifest that cannot be
    /// read as one is set aside (named on stderr): then nothing in the
    /// folder is taken for the program's own. One that is not a plain file
    /// with one link is refused (exit 2, naming it).
    pub fn open(folder: &Path, had_files: bool) -> Result<Self, SimError> {
        let path = folder.join(MANIFEST_FILE);
        let mut manifest = Manifest::empty(folder);
        match fs::symlink_metadata(&path) {
            Ok(m) => {
                if let Some(what) = not_plain_kind(&m) {
                    return Err(not_plain(&path, &what));
                }
                match manifest.read(&path) {
                    Ok(0) => {}
                    Ok(ignored) => eprintln!(
                        "greyhound-sim: {}: {ignored} row(s) name something greyhound-sim never \
                         writes there (a path outside the folder, a link, a name not its own): ignored",
                        path.display()
                    ),
                    Err(why) => {
                        eprintln!(
                            "greyhound-sim: {}: not a manifest greyhound-sim can read ({}): \
                             nothing in the folder is taken for its own",
                            path.display(),
                            names::excerpt(&why)
                        );
                        manifest.files.clear();
                        manifest.earlier.clear();
                        manifest.dirs.clear();
                        manifest.kept.clear();
                        manifest.rewrite()?;
                    }
                }
            }
            Err(e) if e.kind() == io::ErrorKind::NotFound => manifest.legacy = had_files,
            Err(e) => return Err(SimError::io(&path, e)),
        }
        Ok(manifest)
    }

    /// The manifest of `folder` read without changing anything; `None`
    /// when there is none, it is not a plain file with one link, or it
    /// cannot be read as one.
    pub fn read_only(folder: &Path) -> Option<Self> {
        let path = folder.join(MANIFEST_FILE);
        let mut manifest = Manifest::empty(folder);
        manifest.read(&path).ok().map(|_| manifest)
    }

    /// Reads the rows of the manifest at `path` (a plain file with one
    /// link, else an error); a row naming something the program never
    /// writes is ignored, and their count returned.
    fn read(&mut self, path: &Path) -> Result<usize, String> {
        let file = open_plain(path).map_err(|e| e.to_string())?;
        let mut reader = csv::Reader::from_reader(io::BufReader::new(file));
        let mut ignored = 0;
        for row in reader.deserialize::<Row>() {
            let row = row.map_err(|e| e.to_string())?;
            let own = match row.kind {
                RowKind::File | RowKind::Kept => is_own_file_name(&row.name),
                RowKind::Dir => is_own_dir_name(&row.name),
                RowKind::Gone => is_own_file_name(&row.name) || is_own_dir_name(&row.name),
                RowKind::Legacy => true,
            };
            if !own {
                ignored += 1;
                continue;
            }
            match row.kind {
                RowKind::File => {
                    let (Some(size), Some(sha256)) = (row.size, row.sha256) else {
                        return Err(format!("file row `{}` without its size and hash", row.name));
                    };
                    self.kept.remove(&row.name);
                    let latest = Written { size, sha256 };
                    if let Some(before) = self.files.insert(row.name.clone(), latest.clone())
                        && before != latest
                    {
                        self.earlier.entry(row.name).or_default().push(before);
                    }
                }
                RowKind::Dir => {
                    self.dirs.insert(row.name);
                }
                RowKind::Gone => {
                    self.files.remove(&row.name);
                    self.earlier.remove(&row.name);
                    self.dirs.remove(&row.name);
                }
                RowKind::Legacy => self.legacy = true,
                RowKind::Kept => {
                    self.files.remove(&row.name);
                    self.earlier.remove(&row.name);
                    self.kept.insert(row.name);
                }
            }
        }
        Ok(ignored)
    }

    /// Whether the folder held files of unknown origin and no manifest.
    pub fn is_legacy(&self) -> bool {
        self.legacy
    }

    fn append(&mut self, row: &Row) -> Result<(), SimError> {
        let path = self.folder.join(MANIFEST_FILE);
        if self.log.is_none() {
            let fresh = fs::symlink_metadata(&path).is_err();
            let mut file = OpenOptions::new()
                .append(true)
                .create(true)
                .custom_flags(libc::O_NOFOLLOW)
                .open(&path)
                .map_err(|e| SimError::io(&path, e))?;
            let meta = file.metadata().map_err(|e| SimError::io(&path, e))?;
            if let Some(what) = not_plain_kind(&meta) {
                return Err(not_plain(&path, &what));
            }
            if fresh {
                let head: &[u8] = if self.legacy {
                    b"kind,name,size,sha256\nlegacy,,,\n"
                } else {
                    b"kind,name,size,sha256\n"
                };
                file.write_all(head).map_err(|e| SimError::io(&path, e))?;
            }
            self.log = Some(file);
        }
        let mut line = csv::WriterBuilder::new().has_headers(false).from_writer(Vec::new());
        line.serialize(row)
            .map_err(|e| SimError::Runtime(format!("{}: {e}", path.display())))?;
        let line = line
            .into_inner()
            .map_err(|e| SimError::Runtime(format!("{}: {e}", path.display())))?;
        let log = self.log.as_mut().expect("opened above");
        log.write_all(&line).map_err(|e| SimError::io(&path, e))
    }

    /// Records `name` as about to be put in place with `written`: called
    /// before the rename, so that a kill between the two leaves a file the
    /// next run knows for its own (either version). [`Manifest::record_placed`]
    /// follows once the file is in place.
    pub fn record_intent(&mut self, name: &str, written: Written) -> Result<(), SimError> {
        own_name(name, is_own_file_name(name))?;
        self.append(&Row {
            kind: RowKind::File,
            name: name.to_string(),
            size: Some(written.size),
            sha256: Some(written.sha256.clone()),
        })?;
        self.kept.remove(name);
        if let Some(before) = self.files.insert(name.to_string(), written.clone())
            && before != written
        {
            self.earlier.entry(name.to_string()).or_default().push(before);
        }
        Ok(())
    }

    /// Records that `name`, announced by [`Manifest::record_intent`], is in
    /// place: only its latest version is there now.
    pub fn record_placed(&mut self, name: &str) {
        self.earlier.remove(name);
        self.this_run.push(name.to_string());
    }

    /// Removes the files put in place in this run that are still as
    /// written: a failed run leaves nothing new.
    pub fn roll_back(&mut self) -> Result<(), SimError> {
        let names = std::mem::take(&mut self.this_run);
        for name in names {
            let path = self.folder.join(&name);
            if self.is_own_file(&name) {
                fs::remove_file(&path).map_err(|e| SimError::io(&path, e))?;
                self.record_gone(&name)?;
            }
        }
        Ok(())
    }

    /// Records the folder `name` as created by the program.
    pub fn record_dir(&mut self, name: &str) -> Result<(), SimError> {
        own_name(name, is_own_dir_name(name))?;
        if self.dirs.contains(name) {
            return Ok(());
        }
        self.append(&Row {
            kind: RowKind::Dir,
            name: name.to_string(),
            size: None,
            sha256: None,
        })?;
        self.dirs.insert(name.to_string());
        Ok(())
    }

    fn record_kept(&mut self, name: &str) -> Result<(), SimError> {
        self.files.remove(name);
        self.earlier.remove(name);
        self.kept.insert(name.to_string());
        self.append(&Row {
            kind: RowKind::Kept,
            name: name.to_string(),
            size: None,
            sha256: None,
        })
    }

    fn record_gone(&mut self, name: &str) -> Result<(), SimError> {
        self.files.remove(name);
        self.earlier.remove(name);
        self.dirs.remove(name);
        self.append(&Row {
            kind: RowKind::Gone,
            name: name.to_string(),
            size: None,
            sha256: None,
        })
    }

    /// What the program recorded writing at `name`.
    pub fn written(&self, name: &str) -> Option<Written> {
        self.files.get(name).cloned()
    }

    /// Whether the folder `name` was created by the program.
    pub fn made_dir(&self, name: &str) -> bool {
        self.dirs.contains(name)
    }

    /// Whether the file at `name` is still as the program wrote it: a
    /// regular file (not a link, with no other hard link) of a recorded
    /// size and hash (its latest version, or an earlier one a killed run
    /// left in place), under a name the program writes.
    pub fn is_own_file(&self, name: &str) -> bool {
        let Some(latest) = self.files.get(name) else {
            return false;
        };
        if !is_own_file_name(name) {
            return false;
        }
        let versions = || std::iter::once(latest).chain(self.earlier.get(name).into_iter().flatten());
        let path = self.folder.join(name);
        match fs::symlink_metadata(&path) {
            Ok(m) if m.is_file() && m.nlink() == 1 && versions().any(|w| m.len() == w.size) => {
                open_plain(&path).is_ok() && Written::of_file(&path).is_ok_and(|now| versions().any(|w| now == *w))
            }
            _ => false,
        }
    }

    /// Whether the program may put a file at `name`: nothing is there, or
    /// what is there is its own (or the folder is legacy and it is not a
    /// folder). Otherwise the error names the file and says it is kept.
    pub fn check_replaceable(&mut self, name: &str) -> Result<(), SimError> {
        let path = self.folder.join(name);
        let Ok(meta) = fs::symlink_metadata(&path) else {
            return Ok(());
        };
        if meta.is_dir() {
            return Err(InputError::file(path.display().to_string(), "is a folder: cannot write a file there").into());
        }
        let changed_by_user = self.kept.contains(name);
        if !changed_by_user && (self.legacy || self.is_own_file(name)) {
            return Ok(());
        }
        // Another writer in this process (a second handle on the folder)
        // may have put it there since this one read the manifest.
        let on_disk = self.folder.join(MANIFEST_FILE);
        if fs::symlink_metadata(&on_disk).is_ok_and(|m| m.is_file()) {
            let mut fresh = Manifest::empty(&self.folder);
            if !changed_by_user && fresh.read(&on_disk).is_ok() && fresh.is_own_file(name) {
                self.files = fresh.files;
                self.earlier = fresh.earlier;
                self.dirs = fresh.dirs;
                return Ok(());
            }
        }
        Err(InputError::file(
            path.display().to_string(),
            "exists and is not a file greyhound-sim wrote there (or it was changed since): \
             it is left as it is; move it away or choose another output folder",
        )
        .into())
    }

    /// Removes the recorded files for which `select(name)` holds and that
    /// are still as written, `first` (if selected) before any other, then
    /// the selected folders the program made once they are empty. A
    /// recorded folder is cleared by its own manifest first. What is kept
    /// (changed since, or a folder holding other files) is named on
    /// stderr. Stale temporaries of the program's own name pattern (regular
    /// files or links) are removed too.
    pub fn remove_own(&mut self, select: &dyn Fn(&str) -> bool, first: &str) -> Result<(), SimError> {
        self.remove_own_at(select, first, 0)
    }

    fn remove_own_at(&mut self, select: &dyn Fn(&str) -> bool, first: &str, depth: usize) -> Result<(), SimError> {
        let mut names: Vec<String> = self.files.keys().filter(|n| select(n)).cloned().collect();
        names.sort_by_key(|n| n != first);
        for name in names {
            let path = self.folder.join(&name);
            if self.is_own_file(&name) {
                fs::remove_file(&path).map_err(|e| SimError::io(&path, e))?;
            } else if fs::symlink_metadata(&path).is_ok() {
                eprintln!(
                    "greyhound-sim: kept {}: changed since greyhound-sim wrote it",
                    path.display()
                );
                self.record_kept(&name)?;
                continue;
            }
            self.record_gone(&name)?;
        }
        let dirs: Vec<String> = self.dirs.iter().filter(|n| select(n)).cloned().collect();
        for name in dirs {
            let path = self.folder.join(&name);
            // A real folder (a link is never followed) of the program's own
            // names, not deeper than it ever makes them.
            if depth < MAX_DEPTH && fs::symlink_metadata(&path).is_ok_and(|m| m.is_dir()) {
                let mut inner = Manifest::open(&path, true)?;
                inner.remove_own_at(&|_| true, "", depth + 1)?;
                inner.close_empty()?;
                if fs::remove_dir(&path).is_err() {
                    eprintln!(
                        "greyhound-sim: kept {}: it holds files greyhound-sim did not write",
                        path.display()
                    );
                }
            }
            self.record_gone(&name)?;
        }
        self.remove_stale_temporaries()?;
        self.rewrite()
    }

    /// Removes the manifest file itself when it records nothing.
    fn close_empty(&mut self) -> Result<(), SimError> {
        if self.files.is_empty() && self.dirs.is_empty() && self.kept.is_empty() {
            self.log = None;
            let path = self.folder.join(MANIFEST_FILE);
            remove_non_folder(&path).map_err(|e| SimError::io(&path, e))?;
        }
        Ok(())
    }

    /// Removes the temporaries an earlier, killed run left: files and
    /// links (the link itself) under the program's temporary pattern with
    /// another run's tag ([`names::is_stale_temporary`]), and its scratch
    /// folders, cleared by their own manifest. A user's `.NAME.tmp` does
    /// not match.
    pub fn remove_stale_temporaries(&self) -> Result<(), SimError> {
        let Ok(entries) = fs::read_dir(&self.folder) else {
            return Ok(());
        };
        for entry in entries.flatten() {
            let name = entry.file_name().to_string_lossy().into_owned();
            if !names::is_stale_temporary(&name) {
                continue;
            }
            let path = entry.path();
            if entry.file_type().is_ok_and(|t| t.is_dir()) {
                // A scratch folder: what its manifest lists and is still as
                // written; a folder that cannot be cleared so is left.
                if let Ok(mut inner) = Manifest::open(&path, true) {
                    inner.remove_own_at(&|_| true, "", MAX_DEPTH)?;
                    inner.close_empty()?;
                }
                let _ = fs::remove_dir(&path);
            } else {
                fs::remove_file(&path).map_err(|e| SimError::io(&path, e))?;
            }
        }
        Ok(())
    }

    /// Rewrites the manifest from memory, compacted (a temporary renamed
    /// into place, so a stop leaves the old manifest or the new one).
    fn rewrite(&mut self) -> Result<(), SimError> {
        self.log = None;
        let path = self.folder.join(MANIFEST_FILE);
        let tmp = self.folder.join(names::temporary_name(&MANIFEST_FILE[1..]));
        let mut text = csv::Writer::from_writer(Vec::new());
        let legacy = self.legacy.then_some(Row {
            kind: RowKind::Legacy,
            name: String::new(),
            size: None,
            sha256: None,
        });
        let versions = self
            .earlier
            .iter()
            .flat_map(|(name, ws)| ws.iter().map(move |w| (name, w)));
        let rows: Vec<Row> = (legacy.into_iter())
            .chain(versions.chain(self.files.iter()).map(|(name, w)| Row {
                kind: RowKind::File,
                name: name.clone(),
                size: Some(w.size),
                sha256: Some(w.sha256.clone()),
            }))
            .chain(self.dirs.iter().map(|name| Row {
                kind: RowKind::Dir,
                name: name.clone(),
                size: None,
                sha256: None,
            }))
            .chain(self.kept.iter().map(|name| Row {
                kind: RowKind::Kept,
                name: name.clone(),
                size: None,
                sha256: None,
            }))
            .collect();
        let fail = |e: &dyn std::fmt::Display| SimError::Runtime(format!("{}: {e}", path.display()));
        if rows.is_empty() {
            // Only the header: serde's writer writes it with the first row.
            text.write_record(["kind", "name", "size", "sha256"])
                .map_err(|e| fail(&e))?;
        }
        for row in rows {
            text.serialize(row).map_err(|e| fail(&e))?;
        }
        let text = text.into_inner().map_err(|e| fail(&e))?;
        let mut file = create_exclusive(&tmp).map_err(|e| SimError::io(&tmp, e))?;
        file.write_all(&text).map_err(|e| SimError::io(&tmp, e))?;
        drop(file);
        fs::rename(&tmp, &path).map_err(|e| SimError::io(&path, e))
    }
}

/// A name the program is about to record must be one it writes: anything
/// else is a bug, never written into a manifest.
fn own_name(name: &str, own: bool) -> Result<(), SimError> {
    if own {
        return Ok(());
    }
    Err(SimError::Runtime(format!(
        "`{}` is not a name greyhound-sim writes in its output folders",
        names::excerpt(name)
    )))
}
