//! What an `.fmu` archive holds, read without unpacking or loading it: its model description
//! and the platforms under `binaries/`.

use super::FmuError;
use crate::model_description::ModelDescription;
use crate::platform;
use std::fs::File;
use std::io::Read;
use std::path::Path;

/// A folder under `binaries/` of an archive, and whether it holds the binary of the model.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Platform {
    pub name: String,
    /// The name the model's binary has there (`<modelIdentifier>.so`, `.dll` or `.dylib`).
    pub binary: String,
    pub has_binary: bool,
}

/// The platforms of an archive with the files `names`, for the model `identifier`.
pub(super) fn platforms_in<'n>(
    names: impl Iterator<Item = &'n str>,
    identifier: &str,
) -> Vec<Platform> {
    let files: Vec<&str> = names.filter_map(|n| n.strip_prefix("binaries/")).collect();
    let mut dirs: Vec<&str> = files
        .iter()
        .filter_map(|f| Some(f.split_once('/')?.0))
        .collect();
    dirs.sort_unstable();
    dirs.dedup();
    dirs.into_iter()
        .map(|dir| {
            let binary = platform::binary_name(dir, identifier);
            let has_binary = files.contains(&format!("{dir}/{binary}").as_str());
            Platform {
                name: dir.to_string(),
                binary,
                has_binary,
            }
        })
        .collect()
}

/// The platforms in words: `linux64, win64 (no binaries/win64/M.dll)`, or `none`.
pub fn platforms_text(platforms: &[Platform]) -> String {
    if platforms.is_empty() {
        return "none".into();
    }
    let named: Vec<String> = platforms
        .iter()
        .map(|p| match p.has_binary {
            true => p.name.clone(),
            false => format!("{} (no binaries/{}/{})", p.name, p.name, p.binary),
        })
        .collect();
    named.join(", ")
}

/// The `.fmu` at `path` as a zip archive.
pub(super) fn open_archive(path: &Path) -> Result<zip::ZipArchive<File>, FmuError> {
    let file = File::open(path).map_err(|source| FmuError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    zip::ZipArchive::new(file).map_err(|source| FmuError::Zip {
        path: path.to_path_buf(),
        source,
    })
}

/// The archive's `modelDescription.xml`, read and validated (`path` names the archive in
/// messages).
pub(crate) fn description_in<R: Read + std::io::Seek>(
    archive: &mut zip::ZipArchive<R>,
    path: &Path,
) -> Result<ModelDescription, FmuError> {
    let io_err = |source| FmuError::Io {
        path: path.join("modelDescription.xml"),
        source,
    };
    if archive.index_for_name("modelDescription.xml").is_none()
        && archive.index_for_name("SystemStructure.ssd").is_some()
    {
        let fmus = archive.file_names().filter(|n| n.ends_with(".fmu"));
        return Err(FmuError::SspNotFmu {
            path: path.to_path_buf(),
            fmus: fmus.map(str::to_string).collect(),
        });
    }
    let entry = archive
        .by_name("modelDescription.xml")
        .map_err(|source| match source {
            zip::result::ZipError::FileNotFound => io_err(std::io::Error::new(
                std::io::ErrorKind::NotFound,
                "not in the archive",
            )),
            // Compressed by a method this reader lacks, encrypted, damaged: said as it is.
            source => FmuError::Zip {
                path: path.to_path_buf(),
                source,
            },
        })?;
    let mut bytes = Vec::new();
    entry
        .take(MAX_DESCRIPTION_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(io_err)?;
    // The size first: the cut may fall inside a character.
    if bytes.len() as u64 > MAX_DESCRIPTION_BYTES {
        return Err(io_err(std::io::Error::other(format!(
            "larger than {} MiB, which no model description this master reads needs",
            MAX_DESCRIPTION_BYTES >> 20
        ))));
    }
    let xml = String::from_utf8(bytes)
        .map_err(|e| io_err(std::io::Error::new(std::io::ErrorKind::InvalidData, e)))?;
    ModelDescription::parse(&xml).map_err(|source| FmuError::Description {
        path: path.to_path_buf(),
        source,
    })
}

/// The largest `modelDescription.xml` read (bytes): a million one-line variables take about
/// 130 MiB; a larger one is far more likely a damaged or hostile archive, read whole into memory.
const MAX_DESCRIPTION_BYTES: u64 = 256 << 20;

/// What an archive holds besides its model description.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Contents {
    /// The folders under `binaries/`.
    pub platforms: Vec<Platform>,
    /// Whether it has `documentation/index.html`, the entry point FMI 2.0 §2.3 gives an FMU's
    /// documentation.
    pub documentation: bool,
}

/// The model description of the `.fmu` at `path` (of any FMU type: a Model-Exchange-only one
/// is described too) and what else the archive holds, read without unpacking or loading
/// anything.
pub fn read_description(path: &Path) -> Result<(ModelDescription, Contents), FmuError> {
    let mut archive = open_archive(path)?;
    let md = description_in(&mut archive, path)?;
    let contents = Contents {
        platforms: platforms_in(archive.file_names(), &md.model_identifier),
        documentation: archive
            .file_names()
            .any(|n| n == "documentation/index.html"),
    };
    Ok((md, contents))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn platforms_say_which_lack_the_binary() {
        let names = [
            "modelDescription.xml",
            "binaries/linux64/M.so",
            "binaries/win64/Other.dll",
            "binaries/darwin64/M.dylib",
            "binaries/linux64/libextra.so",
        ];
        let p = platforms_in(names.into_iter(), "M");
        let found: Vec<(&str, bool)> = p.iter().map(|p| (p.name.as_str(), p.has_binary)).collect();
        assert_eq!(
            found,
            [("darwin64", true), ("linux64", true), ("win64", false)]
        );
        assert_eq!(
            platforms_text(&p),
            "darwin64, linux64, win64 (no binaries/win64/M.dll)"
        );
        assert_eq!(platforms_text(&[]), "none");
    }
}
