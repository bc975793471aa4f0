//! `ghv pack`: the two FMUs as `.fmu` archives, from the committed model descriptions (embedded
//! at build time) and the shared libraries cargo built beside the running `ghv`.

use std::io::Write;
use std::path::{Path, PathBuf};

/// One FMU this project builds.
pub struct Packable {
    pub model_identifier: &'static str,
    /// The committed `modelDescription/<id>.xml`, empty if it did not exist at build time.
    pub xml: &'static str,
}

/// The plant, `ElasticGHV`.
pub const PLANT: Packable = Packable {
    model_identifier: "ElasticGHV",
    xml: include_str!(concat!(env!("OUT_DIR"), "/ElasticGHV.xml")),
};

/// The controller, `AdaptivePIF`.
pub const CONTROLLER: Packable = Packable {
    model_identifier: "AdaptivePIF",
    xml: include_str!(concat!(env!("OUT_DIR"), "/AdaptivePIF.xml")),
};

#[derive(Debug, thiserror::Error)]
pub enum PackError {
    #[error("modelDescription/{0}.xml was missing when ghv was built; generate it (see modelDescription/README.md) and rebuild")]
    NoDescription(&'static str),
    #[error(
        "{} not found: ghv packs the FMUs from the libraries `cargo build --release` puts beside \
         it, so run target/release/ghv of such a build (ghv copied elsewhere has none), or give \
         `ghv run` packed FMUs with --plant and --controller",
        .0.display()
    )]
    NoLibrary(PathBuf),
    #[error("cannot locate the running ghv executable: {0}")]
    NoExe(std::io::Error),
    #[error("cannot write {}: {source}", path.display())]
    Write {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("cannot write {}: {source}", path.display())]
    Zip {
        path: PathBuf,
        source: zip::result::ZipError,
    },
}

/// Folder of the running executable, where cargo puts the workspace's cdylibs too.
fn exe_dir() -> Result<PathBuf, PackError> {
    let exe = std::env::current_exe().map_err(PackError::NoExe)?;
    Ok(exe.parent().map(Path::to_path_buf).unwrap_or_default())
}

impl Packable {
    /// Writes `<dir>/<id>.fmu` and returns its path.
    pub fn pack_into(&self, dir: &Path) -> Result<PathBuf, PackError> {
        let lib = exe_dir()?.join(format!("lib{}.so", self.model_identifier));
        self.write_fmu(&lib, dir)
    }

    /// The archive: `modelDescription.xml` and `binaries/linux64/<id>.so` from `lib`.
    pub fn write_fmu(&self, lib: &Path, dir: &Path) -> Result<PathBuf, PackError> {
        if self.xml.trim().is_empty() {
            return Err(PackError::NoDescription(self.model_identifier));
        }
        let binary = std::fs::read(lib).map_err(|_| PackError::NoLibrary(lib.to_path_buf()))?;
        let path = dir.join(format!("{}.fmu", self.model_identifier));
        let write_err = |source| PackError::Write {
            path: path.clone(),
            source,
        };
        let zip_err = |source| PackError::Zip {
            path: path.clone(),
            source,
        };
        std::fs::create_dir_all(dir).map_err(|source| PackError::Write {
            path: dir.to_path_buf(),
            source,
        })?;
        let file = std::fs::File::create(&path).map_err(write_err)?;
        let mut zip = zip::ZipWriter::new(file);
        let opts = zip::write::SimpleFileOptions::default()
            .compression_method(zip::CompressionMethod::Deflated);
        zip.start_file("modelDescription.xml", opts)
            .map_err(zip_err)?;
        zip.write_all(self.xml.as_bytes()).map_err(write_err)?;
        zip.start_file(
            format!("binaries/linux64/{}.so", self.model_identifier),
            opts,
        )
        .map_err(zip_err)?;
        zip.write_all(&binary).map_err(write_err)?;
        zip.finish().map_err(zip_err)?;
        Ok(path)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const XML: Packable = Packable {
        model_identifier: "Demo",
        xml: "<fmiModelDescription/>",
    };

    #[test]
    fn archive_holds_description_and_binary() {
        let dir = tempfile::tempdir().unwrap();
        let lib = dir.path().join("libDemo.so");
        std::fs::write(&lib, b"ELF").unwrap();
        let fmu = XML.write_fmu(&lib, &dir.path().join("out")).unwrap();
        let mut z = zip::ZipArchive::new(std::fs::File::open(fmu).unwrap()).unwrap();
        let mut names: Vec<_> = z.file_names().map(str::to_string).collect();
        names.sort();
        assert_eq!(names, ["binaries/linux64/Demo.so", "modelDescription.xml"]);
        let mut text = String::new();
        std::io::Read::read_to_string(&mut z.by_name("modelDescription.xml").unwrap(), &mut text)
            .unwrap();
        assert_eq!(text, XML.xml);
    }

    fn description(p: &Packable) -> crate::model_description::ModelDescription {
        crate::model_description::ModelDescription::parse(p.xml).unwrap()
    }

    /// A tool that takes the system's end time from either FMU flies the paper's 400 s case.
    #[test]
    fn both_fmus_propose_the_paper_case_as_default_experiment() {
        for p in [PLANT, CONTROLLER] {
            let de = description(&p).default_experiment.unwrap();
            assert_eq!(
                (de.start_time, de.stop_time, de.step_size),
                (Some(0.0), Some(400.0), Some(0.01)),
                "{}",
                p.model_identifier
            );
        }
    }

    /// Every angle, and the pitch rate wherever it appears, is shown in degrees by tools that
    /// read `displayUnit` (a mode frequency in rad/s is not an angular rate a person reads in
    /// deg/s); the units are attributes, not words in the descriptions.
    #[test]
    fn angles_and_the_pitch_rate_have_degree_display_units() {
        for p in [PLANT, CONTROLLER] {
            for v in description(&p).variables {
                let expected = match (v.unit.as_deref(), v.name.as_str()) {
                    (Some("rad"), _) => Some("deg"),
                    (Some("rad/s"), "q" | "q_trim") => Some("deg/s"),
                    _ => v.display_unit.as_deref(),
                };
                assert_eq!(v.display_unit.as_deref(), expected, "{}", v.name);
                let text = v.description.as_deref().unwrap_or("");
                assert!(!text.contains(", rad/s"), "{}: {text}", v.name);
            }
        }
        let md = description(&CONTROLLER);
        assert_eq!(
            md.variable("q_trim").unwrap().display_unit.as_deref(),
            Some("deg/s")
        );
        assert_eq!(
            md.variable("lambda_id").unwrap().unit.as_deref(),
            Some("1/s")
        );
    }

    #[test]
    fn missing_library_says_to_build() {
        let dir = tempfile::tempdir().unwrap();
        let err = XML
            .write_fmu(&dir.path().join("libDemo.so"), dir.path())
            .unwrap_err();
        let text = err.to_string();
        for needle in [
            "libDemo.so not found",
            "cargo build --release",
            "target/release/ghv",
        ] {
            assert!(text.contains(needle), "{needle}: {text}");
        }
        assert!(text.contains("--plant and --controller"), "{text}");
        let empty = Packable {
            model_identifier: "Demo",
            xml: " ",
        };
        assert!(matches!(
            empty.write_fmu(&dir.path().join("x"), dir.path()),
            Err(PackError::NoDescription(_))
        ));
    }
}
