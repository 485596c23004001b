//! Reading and writing the user's files safely: input only from regular files and with a size
//! bound (a FIFO would block, `/dev/zero` would fill the memory), output only onto a regular
//! file or a new name, through a temporary file in the same folder that never survives a
//! failure (a crash between the write and the rename leaves the old file whole).
//!
//! Shared by `scene` (scene files), `io` (frames) and the command line; it depends on nothing
//! else of the crate.

use std::fs::{File, OpenOptions};
use std::io::{Read, Write};
use std::path::{Path, PathBuf};

/// Largest scene or script file read (bytes): a scene of the 20 M disc limit, written out,
/// is about 3 GB, but one that large is built from generators, not listed disc by disc.
pub const MAX_INPUT_BYTES: u64 = 1 << 30;

fn other(message: String) -> std::io::Error {
    std::io::Error::other(message)
}

/// Reads the text of `path`, refusing what is not a regular file (a directory, a FIFO, a
/// device) and a file of more than `max` bytes, without reading more than `max + 1`.
pub fn read_text(path: &Path, max: u64) -> std::io::Result<String> {
    // Opened first, then checked: the check is on the file read, not on a name that may
    // change in between. Opening a FIFO for reading blocks until a writer comes, so a
    // non-regular file is refused by its name's metadata first as well.
    let meta = std::fs::metadata(path)?;
    if !meta.is_file() {
        return Err(other(format!("not a regular file ({})", kind(&meta))));
    }
    let file = File::open(path)?;
    let meta = file.metadata()?;
    if !meta.is_file() {
        return Err(other(format!("not a regular file ({})", kind(&meta))));
    }
    if meta.len() > max {
        return Err(other(format!(
            "{} bytes, more than the limit of {max} bytes",
            meta.len()
        )));
    }
    let mut bytes = Vec::with_capacity(meta.len() as usize);
    file.take(max + 1).read_to_end(&mut bytes)?;
    if bytes.len() as u64 > max {
        return Err(other(format!(
            "more than the limit of {max} bytes (the file grew while read)"
        )));
    }
    String::from_utf8(bytes).map_err(|e| {
        std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            format!("not UTF-8 text (byte {})", e.utf8_error().valid_up_to()),
        )
    })
}

/// What a file that is not a regular one is, for messages.
fn kind(meta: &std::fs::Metadata) -> &'static str {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        let t = meta.file_type();
        if t.is_fifo() {
            return "a FIFO";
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
    if meta.is_dir() {
        "a directory"
    } else if meta.file_type().is_symlink() {
        "a symbolic link"
    } else {
        "not a regular file"
    }
}

/// Checks, before any work is done, that `path` can be written by [`write_atomic`]: it is a new
/// name or a regular file (not a symbolic link, a directory, a FIFO or a device, which the
/// rename would replace), and its folder exists and takes a new file.
pub fn check_writable(path: &Path) -> std::io::Result<()> {
    if path.as_os_str().is_empty() || path.file_name().is_none() {
        return Err(other("not a file name".to_string()));
    }
    match std::fs::symlink_metadata(path) {
        Ok(meta) if !meta.file_type().is_file() => {
            return Err(other(format!(
                "exists and is {}: only a regular file is replaced",
                kind(&meta)
            )));
        }
        Ok(_) => {}
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
        Err(e) => return Err(e),
    }
    // The folder takes a new file: create the temporary file and remove it.
    let tmp = temporary(path);
    let f = OpenOptions::new().write(true).create_new(true).open(&tmp)?;
    drop(f);
    std::fs::remove_file(&tmp)
}

/// Checks that `dir` is, or can be made, a folder that takes new files.
pub fn check_folder(dir: &Path) -> std::io::Result<()> {
    std::fs::create_dir_all(dir)?;
    check_writable(&dir.join(".sand-write-check"))
}

/// The temporary name `write_atomic` writes `path` under first: in the same folder (a rename
/// across file systems is a copy), hidden, and unique to this process.
fn temporary(path: &Path) -> PathBuf {
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned());
    let name = format!(".{}.{}.tmp", name.unwrap_or_default(), std::process::id());
    path.with_file_name(name)
}

/// Writes `bytes` to `path` through a temporary file and a rename, so that a crash never leaves
/// half a file; refuses a target that is not a regular file or a new name ([`check_writable`]),
/// and removes the temporary file whatever fails.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    write_atomic_with(path, |f| f.write_all(bytes))
}

/// [`write_atomic`], the content written by `fill`.
pub fn write_atomic_with(
    path: &Path,
    fill: impl FnOnce(&mut std::io::BufWriter<File>) -> std::io::Result<()>,
) -> std::io::Result<()> {
    if path.as_os_str().is_empty() || path.file_name().is_none() {
        return Err(other("not a file name".to_string()));
    }
    if let Ok(meta) = std::fs::symlink_metadata(path)
        && !meta.file_type().is_file()
    {
        return Err(other(format!(
            "exists and is {}: only a regular file is replaced",
            kind(&meta)
        )));
    }
    let tmp = temporary(path);
    let result = (|| {
        let f = OpenOptions::new()
            .write(true)
            .create(true)
            .truncate(true)
            .open(&tmp)?;
        let mut w = std::io::BufWriter::new(f);
        fill(&mut w)?;
        w.into_inner().map_err(|e| e.into_error())?.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}
