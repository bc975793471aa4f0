//! ghv's temporary folders (unpacked FMUs, the FMUs `ghv run` packs), listed while they exist,
//! so that the process's last act can remove those still there: the folder of a binary left
//! loaded because a step may still run in it (a pending step the slave could not cancel), and
//! every folder when a second signal ends the process at once. Any other folder goes with its
//! owner, as a `TempDir` does.

use std::path::{Path, PathBuf};
use std::sync::{Mutex, MutexGuard, PoisonError};

/// Folders that exist.
struct List(Mutex<Vec<PathBuf>>);

/// The process's list, which [`remove_all`] empties.
static LISTED: List = List(Mutex::new(Vec::new()));

impl List {
    fn lock(&self) -> MutexGuard<'_, Vec<PathBuf>> {
        self.0.lock().unwrap_or_else(PoisonError::into_inner)
    }

    /// Removes every folder listed; those that could not be removed.
    fn remove_all(&self) -> Vec<PathBuf> {
        std::mem::take(&mut *self.lock())
            .into_iter()
            .filter(|dir| std::fs::remove_dir_all(dir).is_err() && dir.exists())
            .collect()
    }
}

/// A temporary folder, listed from its creation until it is removed on drop.
pub struct TempFolder {
    dir: tempfile::TempDir,
    list: &'static List,
}

impl TempFolder {
    pub fn new(dir: tempfile::TempDir) -> TempFolder {
        TempFolder::listed_in(&LISTED, dir)
    }

    fn listed_in(list: &'static List, dir: tempfile::TempDir) -> TempFolder {
        list.lock().push(dir.path().to_path_buf());
        TempFolder { dir, list }
    }

    pub fn path(&self) -> &Path {
        self.dir.path()
    }
}

impl Drop for TempFolder {
    fn drop(&mut self) {
        // Unlisted before the `TempDir` removes it.
        self.list.lock().retain(|p| p != self.dir.path());
    }
}

/// Removes every listed folder, only as the process's last act (their owners may still use
/// them): the binaries loaded from them may still be running, which Linux allows (a mapped
/// file outlives its name) and Windows refuses (a loaded DLL cannot be deleted). The folders
/// that could not be removed.
pub(crate) fn remove_all() -> Vec<PathBuf> {
    LISTED.remove_all()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_folder_is_listed_while_it_exists_and_removed_by_remove_all() {
        // A list of its own: the process's holds the folders of other tests' FMUs.
        static LIST: List = List(Mutex::new(Vec::new()));
        let kept = TempFolder::listed_in(&LIST, tempfile::tempdir().unwrap());
        let dropped = TempFolder::listed_in(&LIST, tempfile::tempdir().unwrap());
        let (kept_path, dropped_path) = (kept.path().to_path_buf(), dropped.path().to_path_buf());
        drop(dropped);
        assert!(!dropped_path.exists());
        assert_eq!(*LIST.lock(), std::slice::from_ref(&kept_path));
        // As a binary left loaded keeps its folder: never dropped.
        std::mem::forget(kept);
        assert_eq!(LIST.remove_all(), Vec::<PathBuf>::new());
        assert!(!kept_path.exists());
        assert!(LIST.lock().is_empty());
    }
}
