//! The one way a file the user names is read: a scenario, a survey's rail
//! and camber files, a race or batch folder's files.
//!
//! Only a regular file is read: a FIFO would block the open (or the read)
//! for ever, a device (`/dev/zero`) never ends, a folder is no file. The
//! type is checked before the open (opening a FIFO waits for a writer) and
//! again on the opened file. A file read whole is read up to
//! [`MAX_INPUT_BYTES`] (one byte more is asked for, so a file that grew, or
//! lies about its size, is caught by what was read, not by its metadata).
//! Every failure is an [`InputError`] naming the file.

use crate::error::InputError;
use std::fs::{File, Metadata};
use std::io::Read;
use std::path::Path;

/// Largest file read whole, bytes (64 MiB): a scenario is a few KB, a
/// survey rail of 200,000 points about 6 MB. The CSV streams of a race or
/// batch folder are read row by row and not bounded by it.
pub const MAX_INPUT_BYTES: u64 = 64 * 1024 * 1024;

/// What a file that is not a regular file is, for the message.
fn kind_of(meta: &Metadata) -> &'static str {
    let t = meta.file_type();
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if t.is_fifo() {
            return "a FIFO (named pipe)";
        }
        if t.is_char_device() {
            return "a character device";
        }
        if t.is_block_device() {
            return "a block device";
        }
        if t.is_socket() {
            return "a socket";
        }
    }
    if t.is_dir() { "a folder" } else { "not a regular file" }
}

/// The error for `meta` not being a regular file.
fn not_regular(label: &str, what: &str, meta: &Metadata) -> InputError {
    let mut e = InputError::file(
        label,
        format!("cannot read {what}: it is {}, not a regular file", kind_of(meta)),
    );
    e.allowed = Some("a regular file".to_string());
    e
}

/// Opens the regular file at `path` (named `label` in errors; `what` it
/// is, e.g. `scenario file`), refusing anything else before it is opened.
pub fn open(path: &Path, label: &str, what: &str) -> Result<File, InputError> {
    let cannot = |e: std::io::Error| InputError::file(label, format!("cannot read {what}: {e}"));
    // `metadata` follows a symbolic link to what it names.
    let meta = std::fs::metadata(path).map_err(cannot)?;
    if !meta.is_file() {
        return Err(not_regular(label, what, &meta));
    }
    let file = File::open(path).map_err(cannot)?;
    // The path may have been replaced between the check and the open.
    let meta = file.metadata().map_err(cannot)?;
    if !meta.is_file() {
        return Err(not_regular(label, what, &meta));
    }
    Ok(file)
}

/// The bytes of the regular file at `path`, at most [`MAX_INPUT_BYTES`].
pub fn read_bytes(path: &Path, label: &str, what: &str) -> Result<Vec<u8>, InputError> {
    let file = open(path, label, what)?;
    let mut bytes = Vec::new();
    file.take(MAX_INPUT_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| InputError::file(label, format!("cannot read {what}: {e}")))?;
    if bytes.len() as u64 > MAX_INPUT_BYTES {
        let mut e = InputError::file(label, format!("cannot read {what}: it is larger than 64 MiB"));
        e.allowed = Some(format!("at most 64 MiB ({MAX_INPUT_BYTES} bytes)"));
        return Err(e);
    }
    Ok(bytes)
}

/// The text of the regular file at `path`, at most [`MAX_INPUT_BYTES`],
/// which must be UTF-8.
pub fn read_text(path: &Path, label: &str, what: &str) -> Result<String, InputError> {
    String::from_utf8(read_bytes(path, label, what)?).map_err(|e| {
        let mut err = InputError::file(
            label,
            format!(
                "cannot read {what}: it is not UTF-8 text (byte {})",
                e.utf8_error().valid_up_to()
            ),
        );
        err.allowed = Some("UTF-8 text".to_string());
        err
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> std::path::PathBuf {
        let dir = std::env::temp_dir().join(format!("greyhound-sim-input-file-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    #[test]
    fn a_file_one_byte_over_the_limit_is_refused_and_one_at_it_is_read() {
        let dir = scratch("limit");
        let path = dir.join("big.csv");
        // Sparse: no disk is used for the zeros.
        let file = File::create(&path).unwrap();
        file.set_len(MAX_INPUT_BYTES + 1).unwrap();
        let e = read_bytes(&path, "big.csv", "survey file").unwrap_err();
        assert_eq!(e.file, "big.csv");
        assert_eq!(e.message, "cannot read survey file: it is larger than 64 MiB");
        assert_eq!(e.allowed.as_deref(), Some("at most 64 MiB (67108864 bytes)"));
        file.set_len(MAX_INPUT_BYTES).unwrap();
        assert_eq!(read_bytes(&path, "big.csv", "survey file").unwrap().len(), 67_108_864);
        std::fs::remove_dir_all(dir).unwrap();
    }

    #[test]
    fn a_folder_and_a_device_are_refused_by_their_kind() {
        let dir = scratch("kinds");
        let e = read_text(&dir, "d", "scenario file").unwrap_err();
        assert_eq!(
            e.message,
            "cannot read scenario file: it is a folder, not a regular file"
        );
        let e = read_text(Path::new("/dev/zero"), "/dev/zero", "survey file").unwrap_err();
        assert_eq!(
            e.message,
            "cannot read survey file: it is a character device, not a regular file"
        );
        let e = read_text(&dir.join("none.toml"), "none.toml", "scenario file").unwrap_err();
        assert!(e.message.starts_with("cannot read scenario file: "), "{}", e.message);
        std::fs::write(dir.join("latin1.toml"), b"name = \"caf\xe9\"\n").unwrap();
        let e = read_text(&dir.join("latin1.toml"), "latin1.toml", "scenario file").unwrap_err();
        assert_eq!(e.message, "cannot read scenario file: it is not UTF-8 text (byte 11)");
        std::fs::remove_dir_all(dir).unwrap();
    }
}
