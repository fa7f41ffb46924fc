//! Unpacking an FMU archive (or an SSP archive, [`unpack_archive`]) within bounds: what an
//! archive may make the importer do is limited before anything in it is trusted.
//!
//! Only a regular file is opened; the archive may hold at most [`MAX_ENTRIES`] entries and
//! [`MAX_UNPACKED_BYTES`] bytes when unpacked (counted while unpacking, since the sizes an
//! archive declares may lie), only regular files and folders, no entry outside the folder
//! (`../`, absolute paths) and no name twice. Nothing is written for an archive that is refused
//! on what it declares.

use std::fs::File;
use std::io::{Read, Write};
use std::path::Path;

use crate::ImportError;

/// Most bytes an archive may unpack to (1 GiB; our FMUs unpack to 4 to 6 MB).
pub const MAX_UNPACKED_BYTES: u64 = 1 << 30;
/// Most entries an archive may hold.
pub const MAX_ENTRIES: usize = 10_000;
/// The buffer an entry is copied through, bytes.
const COPY_BUFFER: usize = 1 << 20;
/// Largest modelDescription.xml read (64 MiB; ours are 30–60 kB).
pub const MAX_DESCRIPTION_BYTES: u64 = 64 << 20;

/// Unpacks the FMU archive at `path` into `dir` within the limits of the module docs.
pub fn unpack(path: &Path, dir: &Path) -> Result<(), ImportError> {
    match unpack_archive(path, dir, "an FMU") {
        Ok(()) => Ok(()),
        Err(ArchiveError::Open(source)) => Err(ImportError::MissingFmu {
            path: path.to_owned(),
            source,
        }),
        Err(ArchiveError::Refused(reason)) => Err(ImportError::BadFmu {
            path: path.to_owned(),
            reason,
        }),
    }
}

/// Why an archive was not unpacked.
#[derive(Debug)]
pub enum ArchiveError {
    /// The file could not be opened.
    Open(std::io::Error),
    /// The archive breaks a limit or is not a readable zip archive (the reason).
    Refused(String),
}

/// Unpacks the zip archive at `path` into `dir` within the limits of the module docs; `what`
/// names the kind of archive in the messages (`"an FMU"`, `"an SSP"`).
pub fn unpack_archive(path: &Path, dir: &Path, what: &str) -> Result<(), ArchiveError> {
    let bad = ArchiveError::Refused;
    let meta = std::fs::metadata(path).map_err(ArchiveError::Open)?;
    if !meta.is_file() {
        return Err(bad("not a regular file".into()));
    }
    let file = File::open(path).map_err(ArchiveError::Open)?;
    let mut archive =
        zip::ZipArchive::new(file).map_err(|e| bad(format!("not a readable zip archive: {e}")))?;
    if archive.len() > MAX_ENTRIES {
        return Err(bad(format!(
            "the archive has {} entries, {what} may have at most {MAX_ENTRIES}",
            archive.len()
        )));
    }
    // First the declared sizes and the kinds of entry, so that nothing is written for an archive
    // that is refused.
    let mut declared = 0u64;
    let mut names = std::collections::HashSet::new();
    for i in 0..archive.len() {
        let entry = archive
            .by_index_raw(i)
            .map_err(|e| bad(format!("entry {i}: {e}")))?;
        let name = entry.name().map(|n| n.into_owned()).unwrap_or_default();
        let Some(rel) = entry.enclosed_name() else {
            return Err(bad(format!(
                "entry \"{name}\" would be unpacked outside the folder it is unpacked into"
            )));
        };
        if entry.is_symlink() {
            return Err(bad(format!(
                "entry \"{name}\" is a symbolic link; {what} may hold only files and folders"
            )));
        }
        if let Some(mode) = entry.unix_mode() {
            let kind = mode & 0o170_000;
            if kind != 0 && kind != 0o100_000 && kind != 0o040_000 {
                return Err(bad(format!(
                    "entry \"{name}\" is not a regular file or folder (mode {mode:o})"
                )));
            }
        }
        if !entry.is_dir() && !names.insert(rel) {
            return Err(bad(format!("entry \"{name}\" appears twice")));
        }
        declared = declared.saturating_add(entry.size());
    }
    if declared > MAX_UNPACKED_BYTES {
        return Err(bad(format!(
            "the archive unpacks to {declared} bytes, {what} may unpack to at most \
             {MAX_UNPACKED_BYTES} bytes (1 GiB)"
        )));
    }
    let mut left = MAX_UNPACKED_BYTES;
    for i in 0..archive.len() {
        let mut entry = archive
            .by_index(i)
            .map_err(|e| bad(format!("entry {i}: {e}")))?;
        let name = entry.name().map(|n| n.into_owned()).unwrap_or_default();
        let rel = entry.enclosed_name().expect("checked above");
        let out = dir.join(&rel);
        if entry.is_dir() {
            std::fs::create_dir_all(&out)
                .map_err(|e| bad(format!("cannot unpack \"{name}\": {e}")))?;
            continue;
        }
        if let Some(parent) = out.parent() {
            std::fs::create_dir_all(parent)
                .map_err(|e| bad(format!("cannot unpack \"{name}\": {e}")))?;
        }
        let file = std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&out)
            .map_err(|e| bad(format!("cannot unpack \"{name}\": {e}")))?;
        // Copied through a large buffer: an 8 KiB copy made a thousand reads and writes of a
        // shared library, each a wait on a loaded machine.
        let mut file = std::io::BufWriter::with_capacity(COPY_BUFFER, file);
        let written = std::io::copy(&mut Read::take(&mut entry, left + 1), &mut file)
            .and_then(|n| file.flush().map(|()| n))
            .map_err(|e| bad(format!("cannot unpack \"{name}\": {e}")))?;
        if written > left {
            return Err(bad(format!(
                "the archive unpacks to more than {MAX_UNPACKED_BYTES} bytes (1 GiB), the most \
                 {what} may unpack to (its entries declare {declared})"
            )));
        }
        left -= written;
    }
    Ok(())
}
