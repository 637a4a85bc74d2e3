//! The one way the commands write their results: a file written atomically, a device or a
//! FIFO written in place, or standard output with a closed pipe ending the output quietly.
//!
//! What each destination gets:
//! - a new or existing regular file: a temporary file in the same folder is written,
//!   flushed to disk (`fsync`) and renamed over the target, so a reader sees the old or the
//!   new content, never a part; an existing file's permissions are kept. The temporary
//!   file is removed when anything fails.
//! - a symbolic link: it is followed (to the end of a chain) and the file it points to is
//!   replaced as above; the link stays a link.
//! - anything else that exists and is not a folder (`/dev/null`, `/dev/full`, a FIFO): it
//!   is opened and written in place, never replaced; a write error (`/dev/full`: no space
//!   left) is an error naming the target.
//! - `-`: standard output. A reader that closes the pipe early (`| head -c1`) ends the
//!   output quietly and the command exits with status 0, as when all was read.

use std::fs::{File, OpenOptions};
use std::io::{ErrorKind, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

use anyhow::{bail, Context, Result};

/// The command-line spelling of standard output.
pub const STDOUT: &str = "-";

/// Where a command's output goes: `-` is standard output, anything else a file.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Destination {
    /// Standard output.
    Stdout,
    /// A file (or device, FIFO, symbolic link) by path.
    File(PathBuf),
}

impl Destination {
    /// The destination named on the command line (`-` for standard output); an empty
    /// name is an error naming `option`.
    pub fn parse(text: &str, option: &str) -> Result<Destination> {
        match text {
            "" => bail!("{option} needs a file name (or {STDOUT} for standard output)"),
            STDOUT => Ok(Destination::Stdout),
            path => Ok(Destination::File(PathBuf::from(path))),
        }
    }

    /// How summaries name the destination: `stdout` or the path.
    pub fn describe(&self) -> String {
        match self {
            Destination::Stdout => "stdout".to_owned(),
            Destination::File(path) => path.display().to_string(),
        }
    }
}

/// Writes `bytes` to `destination` (see the module documentation).
pub fn write(destination: &Destination, bytes: &[u8]) -> Result<()> {
    match destination {
        Destination::Stdout => print(bytes),
        Destination::File(path) => write_file(path, bytes),
    }
}

/// Writes `bytes` to standard output and flushes it. A closed pipe is not an error: the
/// reader wanted no more.
pub fn print(bytes: &[u8]) -> Result<()> {
    let mut out = std::io::stdout().lock();
    match out.write_all(bytes).and_then(|()| out.flush()) {
        Err(e) if e.kind() == ErrorKind::BrokenPipe => Ok(()),
        other => other.context("cannot write to standard output"),
    }
}

/// Writes `bytes` to the file `path`: atomically for a regular file (or a new one), in
/// place for a device or FIFO, through a symbolic link to its target.
pub fn write_file(path: &Path, bytes: &[u8]) -> Result<()> {
    write_file_with(path, |temp| {
        let mut file = OpenOptions::new().write(true).open(temp)?;
        file.write_all(bytes)?;
        Ok(())
    })
}

/// Like [`write_file`] for output that a library writes to a path of its own (a figure):
/// `produce` writes the content to the temporary path it is given (same folder and
/// extension as the target, the file already created and empty), which then replaces the
/// target or, for a device or FIFO, is copied into it.
pub fn write_file_with(
    path: &Path,
    produce: impl FnOnce(&Path) -> Result<(), Box<dyn std::error::Error + Send + Sync>>,
) -> Result<()> {
    let target = follow_links(path).with_context(|| format!("cannot write {}", path.display()))?;
    let shown = path.display();
    match std::fs::metadata(&target) {
        Ok(meta) if meta.is_dir() => bail!("cannot write {shown}: it is a folder"),
        Ok(meta) if !meta.is_file() => {
            // A device or FIFO: produce the bytes beside the other temporary files of this
            // machine, then write them in place.
            let temp = TempFile::create(&std::env::temp_dir(), &target)
                .with_context(|| format!("cannot write {shown}"))?;
            produce(&temp.path).map_err(|e| anyhow::anyhow!("cannot write {shown}: {e}"))?;
            let bytes =
                std::fs::read(&temp.path).with_context(|| format!("cannot write {shown}"))?;
            let mut file = OpenOptions::new()
                .write(true)
                .open(&target)
                .with_context(|| format!("cannot write {shown}"))?;
            file.write_all(&bytes)
                .and_then(|()| file.flush())
                .with_context(|| format!("cannot write {shown}"))
        }
        existing => {
            let permissions = existing.ok().map(|m| m.permissions());
            let dir = match target.parent() {
                Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
                _ => PathBuf::from("."),
            };
            std::fs::create_dir_all(&dir).with_context(|| {
                format!("cannot write {shown}: cannot create {}", dir.display())
            })?;
            let temp =
                TempFile::create(&dir, &target).with_context(|| format!("cannot write {shown}"))?;
            produce(&temp.path).map_err(|e| anyhow::anyhow!("cannot write {shown}: {e}"))?;
            temp.replace(&target, permissions)
                .with_context(|| format!("cannot write {shown}"))?;
            // Make the rename itself durable; a folder that cannot be synced (some file
            // systems) does not make the written file less complete.
            if let Ok(folder) = File::open(&dir) {
                let _ = folder.sync_all();
            }
            Ok(())
        }
    }
}

/// The end of the chain of symbolic links starting at `path` (`path` itself when it is
/// not a link; a link to a missing file gives the missing file's path).
fn follow_links(path: &Path) -> std::io::Result<PathBuf> {
    let mut current = path.to_path_buf();
    for _ in 0..40 {
        match std::fs::symlink_metadata(&current) {
            Ok(meta) if meta.file_type().is_symlink() => {
                let next = std::fs::read_link(&current)?;
                current = match current.parent() {
                    Some(dir) if next.is_relative() => dir.join(next),
                    _ => next,
                };
            }
            _ => return Ok(current),
        }
    }
    Err(std::io::Error::other("too many levels of symbolic links"))
}

/// A temporary file that is removed when dropped unless it replaced its target.
struct TempFile {
    path: PathBuf,
    kept: bool,
}

impl TempFile {
    /// Creates an empty, new file in `dir` named after `target`, keeping its extension
    /// (which tells the figure writer the format).
    fn create(dir: &Path, target: &Path) -> std::io::Result<TempFile> {
        static COUNTER: AtomicUsize = AtomicUsize::new(0);
        let name = target
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_else(|| "output".to_owned());
        let extension = target
            .extension()
            .map(|e| format!(".{}", e.to_string_lossy()))
            .unwrap_or_default();
        let path = dir.join(format!(
            ".{name}.{}-{}.tmp{extension}",
            std::process::id(),
            COUNTER.fetch_add(1, Ordering::Relaxed)
        ));
        OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&path)?;
        Ok(TempFile { path, kept: false })
    }

    /// Flushes the file to disk, gives it `permissions` and renames it to `target`.
    fn replace(
        mut self,
        target: &Path,
        permissions: Option<std::fs::Permissions>,
    ) -> std::io::Result<()> {
        let file = OpenOptions::new().write(true).open(&self.path)?;
        if let Some(permissions) = permissions {
            file.set_permissions(permissions)?;
        }
        file.sync_all()?;
        std::fs::rename(&self.path, target)?;
        self.kept = true;
        Ok(())
    }
}

impl Drop for TempFile {
    fn drop(&mut self) {
        if !self.kept {
            let _ = std::fs::remove_file(&self.path);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn folder(name: &str) -> PathBuf {
        let dir =
            std::env::temp_dir().join(format!("bifurcar-output-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    fn entries(dir: &Path) -> Vec<String> {
        let mut names: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        names
    }

    #[test]
    fn a_new_file_is_created_with_its_folder_and_no_temporary_file_stays() {
        let dir = folder("new");
        let path = dir.join("sub").join("a.json");
        write_file(&path, b"one").unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"one");
        assert_eq!(entries(&dir.join("sub")), ["a.json"]);
        std::fs::remove_dir_all(dir).unwrap();
    }

    #[cfg(unix)]
    #[test]
    fn a_replaced_file_is_a_new_file_with_the_old_permissions() {
        use std::os::unix::fs::{MetadataExt, PermissionsExt};
        let dir = folder("replace");
        let path = dir.join("a.csv");
        std::fs::write(&path, b"old").unwrap();
        std::fs::set_permissions(&path, std::fs::Permissions::from_mode(0o640)).unwrap();
        let before = std::fs::metadata(&path).unwrap().ino();
        write_file(&path, b"new").unwrap();
        let meta = std::fs::metadata(&path).unwrap();
        assert_ne!(meta.ino(), before, "written in place, not renamed");
        assert_eq!(meta.permissions().mode() & 0o777, 0o640);
        assert_eq!(std::fs::read(&path).unwrap(), b"new");
        std::fs::remove_dir_all(dir).unwrap();
    }

    #[cfg(unix)]
    #[test]
    fn a_symbolic_link_is_followed_and_stays_a_link() {
        let dir = folder("link");
        std::fs::create_dir_all(dir.join("real")).unwrap();
        std::fs::write(dir.join("real/b.json"), b"old").unwrap();
        std::os::unix::fs::symlink("real/b.json", dir.join("link.json")).unwrap();
        std::os::unix::fs::symlink("link.json", dir.join("chain.json")).unwrap();
        write_file(&dir.join("chain.json"), b"new").unwrap();
        for link in ["link.json", "chain.json"] {
            let meta = std::fs::symlink_metadata(dir.join(link)).unwrap();
            assert!(meta.file_type().is_symlink(), "{link}");
        }
        assert_eq!(std::fs::read(dir.join("real/b.json")).unwrap(), b"new");
        assert_eq!(entries(&dir.join("real")), ["b.json"]);
        // A dangling link creates the file it names.
        std::os::unix::fs::symlink("real/c.json", dir.join("dangling.json")).unwrap();
        write_file(&dir.join("dangling.json"), b"c").unwrap();
        assert_eq!(std::fs::read(dir.join("real/c.json")).unwrap(), b"c");
        std::fs::remove_dir_all(dir).unwrap();
    }

    #[test]
    fn a_failing_producer_leaves_neither_target_nor_temporary_file() {
        let dir = folder("fail");
        let path = dir.join("figure.svg");
        let err = write_file_with(&path, |temp| {
            assert_eq!(temp.extension().unwrap(), "svg");
            std::fs::write(temp, b"<svg")?;
            Err("the drawing failed".into())
        })
        .unwrap_err();
        assert_eq!(
            format!("{err:#}"),
            format!("cannot write {}: the drawing failed", path.display())
        );
        assert!(entries(&dir).is_empty(), "{:?}", entries(&dir));
        std::fs::write(&path, b"old").unwrap();
        assert!(write_file_with(&path, |_| Err("again".into())).is_err());
        assert_eq!(std::fs::read(&path).unwrap(), b"old");
        assert_eq!(entries(&dir), ["figure.svg"]);
        std::fs::remove_dir_all(dir).unwrap();
    }

    #[test]
    fn a_folder_is_refused_by_name() {
        let dir = folder("dir");
        let err = write_file(&dir, b"x").unwrap_err();
        assert!(format!("{err:#}").ends_with("it is a folder"), "{err:#}");
        assert!(entries(&dir).is_empty());
        std::fs::remove_dir_all(dir).unwrap();
    }

    #[cfg(target_os = "linux")]
    #[test]
    fn devices_are_written_in_place() {
        write_file(Path::new("/dev/null"), b"discarded").unwrap();
        let meta = std::fs::metadata("/dev/null").unwrap();
        assert!(!meta.is_file());
        let err = write_file(Path::new("/dev/full"), b"x").unwrap_err();
        let text = format!("{err:#}");
        assert!(text.starts_with("cannot write /dev/full: "), "{text}");
        assert_eq!(text.matches("os error").count(), 1, "{text}");
        assert!(!std::fs::metadata("/dev/full").unwrap().is_file());
    }

    #[test]
    fn destinations_parse() {
        assert_eq!(
            Destination::parse("-", "--out").unwrap(),
            Destination::Stdout
        );
        assert_eq!(
            Destination::parse("a.csv", "--csv").unwrap(),
            Destination::File("a.csv".into())
        );
        let err = Destination::parse("", "--csv").unwrap_err().to_string();
        assert!(err.contains("--csv needs a file name"), "{err}");
    }
}
