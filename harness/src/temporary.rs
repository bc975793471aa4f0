//! ghv's temporary files and folders (unpacked FMUs, the FMUs `ghv run` packs, archives staged
//! beside their destination), listed while they exist, so that the process's last act can
//! remove those still there: the folder of a binary left loaded because a step may still run in
//! it (a pending step the slave could not cancel), and every one of them when a second signal
//! ends the process at once. Any other goes with its owner, as a `TempDir` does.

use std::path::{Path, PathBuf};
use std::sync::{Mutex, MutexGuard, PoisonError};

/// Paths that exist.
#[derive(Debug)]
struct List(Mutex<Vec<PathBuf>>);

/// The process's list, which [`remove_all`] empties.
static LISTED: List = List(Mutex::new(Vec::new()));

impl List {
    fn lock(&self) -> MutexGuard<'_, Vec<PathBuf>> {
        self.0.lock().unwrap_or_else(PoisonError::into_inner)
    }

    /// Removes every path listed; those that could not be removed.
    fn remove_all(&self) -> Vec<PathBuf> {
        std::mem::take(&mut *self.lock())
            .into_iter()
            .filter(|path| {
                let removed = match path.is_dir() {
                    true => std::fs::remove_dir_all(path),
                    false => std::fs::remove_file(path),
                };
                removed.is_err() && path.exists()
            })
            .collect()
    }
}

/// A path on the list from its creation until this is dropped; the owner drops it after it
/// has removed the path itself, so that a second signal between the two finds the path gone
/// rather than missing it.
#[derive(Debug)]
pub struct Listing {
    path: PathBuf,
    list: &'static List,
}

impl Listing {
    pub fn new(path: &Path) -> Listing {
        Listing::on(&LISTED, path)
    }

    fn on(list: &'static List, path: &Path) -> Listing {
        list.lock().push(path.to_path_buf());
        Listing {
            path: path.to_path_buf(),
            list,
        }
    }
}

impl Drop for Listing {
    fn drop(&mut self) {
        self.list.lock().retain(|p| p != &self.path);
    }
}

/// A temporary folder, listed from its creation until it is removed on drop.
pub struct TempFolder {
    dir: tempfile::TempDir,
    // Declared after the folder, so dropped after it: unlisted once it is removed.
    _listing: Listing,
}

impl TempFolder {
    pub fn new(dir: tempfile::TempDir) -> TempFolder {
        TempFolder {
            _listing: Listing::new(dir.path()),
            dir,
        }
    }

    pub fn path(&self) -> &Path {
        self.dir.path()
    }
}

/// Removes every listed path, only as the process's last act (their owners may still use
/// them): the binaries loaded from them may still be running, which Linux allows (a mapped
/// file outlives its name) and Windows refuses (a loaded DLL cannot be deleted). The paths
/// that could not be removed.
pub(crate) fn remove_all() -> Vec<PathBuf> {
    LISTED.remove_all()
}

/// Whether `path` is on the process's list.
#[cfg(test)]
pub(crate) fn is_listed(path: &Path) -> bool {
    LISTED.lock().iter().any(|p| p == path)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_path_is_listed_while_its_owner_holds_it_and_removed_by_remove_all() {
        // A list of its own: the process's holds the folders of other tests' FMUs.
        static LIST: List = List(Mutex::new(Vec::new()));
        let (kept, dropped) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
        let file = tempfile::NamedTempFile::new().unwrap();
        let (kept_path, file_path) = (kept.path().to_path_buf(), file.path().to_path_buf());
        let listings = [kept.path(), dropped.path(), file.path()].map(|p| Listing::on(&LIST, p));
        let [kept_listing, dropped_listing, file_listing] = listings;
        drop(dropped_listing);
        assert_eq!(*LIST.lock(), [kept_path.clone(), file_path.clone()]);
        // As a binary left loaded keeps its folder, or a second signal ends the process with an
        // archive half written: never dropped.
        let _ = (kept.keep(), file.keep().unwrap());
        std::mem::forget((kept_listing, file_listing));
        assert_eq!(LIST.remove_all(), Vec::<PathBuf>::new());
        assert!(!kept_path.exists() && !file_path.exists());
        assert!(dropped.path().exists(), "an unlisted folder is its owner's");
        assert!(LIST.lock().is_empty());
    }

    #[test]
    fn a_temp_folder_is_listed_until_dropped_and_then_gone() {
        let folder = TempFolder::new(tempfile::tempdir().unwrap());
        let path = folder.path().to_path_buf();
        assert!(is_listed(&path) && path.is_dir());
        drop(folder);
        assert!(!is_listed(&path) && !path.exists());
    }
}
