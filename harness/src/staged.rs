//! Archives written beside their destination and renamed into place only when every file of a
//! command is whole: `ghv pack` writes two FMUs and an SSP that embeds them, and a failure in
//! any of them (a missing library, a full disk) leaves the output folder as it was, neither a
//! half-written archive nor one FMU of the two. A staged archive is on ghv's list of temporary
//! paths (`temporary.rs`), so that a second signal's immediate exit removes it too.

use crate::temporary::Listing;
use std::path::{Path, PathBuf};

/// A finished archive still under a temporary name in its destination's folder; dropped
/// without [`Staged::persist`], it is deleted.
#[derive(Debug)]
#[must_use = "dropped without persist(), the archive is deleted"]
pub struct Staged {
    file: tempfile::NamedTempFile,
    destination: PathBuf,
    // Declared after the file, so dropped after it: unlisted once it is deleted.
    listing: Listing,
}

/// A staged file that could not be renamed into place.
#[derive(Debug, thiserror::Error)]
#[error("cannot write {}: {source}", path.display())]
pub struct PersistError {
    pub path: PathBuf,
    pub source: std::io::Error,
}

impl Staged {
    /// An empty temporary file in `destination`'s folder (which must exist), so that the final
    /// rename stays within one file system.
    pub fn create(destination: PathBuf) -> std::io::Result<Self> {
        let dir = match destination.parent() {
            Some(dir) if !dir.as_os_str().is_empty() => dir,
            _ => Path::new("."),
        };
        #[cfg_attr(not(unix), allow(unused_mut))]
        let mut builder = tempfile::Builder::new();
        // A temporary file is the owner's alone (0600); an archive to hand on gets what
        // `File::create` would give it, 0666 less the umask.
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            builder.permissions(std::fs::Permissions::from_mode(0o666));
        }
        // Named for who left it, should a killed `ghv` leave it behind.
        let file = builder.prefix(".ghv-partial-").tempfile_in(dir)?;
        Ok(Staged {
            listing: Listing::new(file.path()),
            file,
            destination,
        })
    }

    /// The temporary file, to write the archive into.
    pub fn file(&mut self) -> &mut tempfile::NamedTempFile {
        &mut self.file
    }

    /// Where the archive is now: it can be read, as the SSP reads the FMUs it embeds.
    pub fn path(&self) -> &Path {
        self.file.path()
    }

    /// Refuses a destination the rename could not replace, a folder, before any archive of a
    /// set is renamed (so that none is).
    pub fn replaceable(&self) -> Result<(), PersistError> {
        if self.destination.is_dir() {
            return Err(PersistError {
                path: self.destination.clone(),
                source: std::io::Error::new(
                    std::io::ErrorKind::IsADirectory,
                    "a folder is in the way",
                ),
            });
        }
        Ok(())
    }

    /// Renames the archive to its destination, replacing any file there, and returns that path.
    pub fn persist(self) -> Result<PathBuf, PersistError> {
        let Staged {
            file,
            destination: path,
            listing,
        } = self;
        // A file that could not be renamed is deleted with `e.file`, in the closure.
        let persisted = file.persist(&path).map_err(|e| PersistError {
            path: path.clone(),
            source: e.error,
        });
        // Unlisted only now: a second signal before the rename or the deletion still removes
        // the file.
        drop(listing);
        persisted?;
        Ok(path)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Write;

    #[test]
    fn a_staged_file_appears_only_when_persisted_and_replaces_the_old_one() {
        let dir = tempfile::tempdir().unwrap();
        let destination = dir.path().join("a.fmu");
        std::fs::write(&destination, b"old").unwrap();
        let entries = || std::fs::read_dir(dir.path()).unwrap().count();

        let mut dropped = Staged::create(destination.clone()).unwrap();
        dropped.file().write_all(b"half").unwrap();
        assert_eq!(entries(), 2);
        let half = dropped.path().to_path_buf();
        assert!(crate::temporary::is_listed(&half), "for a second signal");
        drop(dropped);
        assert_eq!(entries(), 1);
        assert!(!crate::temporary::is_listed(&half));
        assert_eq!(std::fs::read(&destination).unwrap(), b"old");

        let mut staged = Staged::create(destination.clone()).unwrap();
        staged.file().write_all(b"new").unwrap();
        assert_eq!(std::fs::read(staged.path()).unwrap(), b"new");
        let whole = staged.path().to_path_buf();
        assert_eq!(staged.persist().unwrap(), destination);
        assert!(!crate::temporary::is_listed(&whole));
        assert_eq!(std::fs::read(&destination).unwrap(), b"new");
        assert_eq!(entries(), 1);
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            let mode = |p: &Path| std::fs::metadata(p).unwrap().permissions().mode() & 0o777;
            let created = dir.path().join("created");
            std::fs::File::create(&created).unwrap();
            assert_eq!(
                mode(&destination),
                mode(&created),
                "as File::create makes it"
            );
            std::fs::remove_file(created).unwrap();
        }

        let gone = dir.path().join("gone").join("b.fmu");
        let e = Staged::create(gone).unwrap_err();
        assert_eq!(e.kind(), std::io::ErrorKind::NotFound);

        // A folder in the way: the error names the destination, and the staged file goes.
        let folder = dir.path().join("c.fmu");
        std::fs::create_dir_all(folder.join("inside")).unwrap();
        let e = Staged::create(folder.clone())
            .unwrap()
            .persist()
            .unwrap_err();
        assert_eq!(e.path, folder);
        assert!(e.to_string().starts_with("cannot write "), "{e}");
        assert_eq!(entries(), 2);
    }
}
