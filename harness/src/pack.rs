//! `ghv pack`: the two FMUs as `.fmu` archives, from the committed model descriptions (embedded
//! at build time) and the shared libraries cargo built beside the running `ghv` (or in folders
//! given, one per platform), each with its documentation page and licences
//! (`crate::documentation`, `crate::licenses`).

use crate::documentation;
use crate::licenses::{self, Notice, ThirdParty};
use crate::model_description::{ModelDescription, ModelDescriptionError};
use crate::platform;
use crate::staged::{PersistError, Staged};
use std::io::Write;
use std::path::{Path, PathBuf};

/// One FMU this project builds.
pub struct Packable {
    pub model_identifier: &'static str,
    /// The committed `modelDescription/<id>.xml`, empty if it did not exist at build time.
    pub xml: &'static str,
    /// The registry crates its library links, whose licences it carries.
    pub third_party: &'static [ThirdParty],
}

/// The plant, `ElasticGHV`.
pub const PLANT: Packable = Packable {
    model_identifier: "ElasticGHV",
    xml: include_str!(concat!(env!("OUT_DIR"), "/ElasticGHV.xml")),
    third_party: licenses::ELASTIC_GHV,
};

/// The controller, `AdaptivePIF`.
pub const CONTROLLER: Packable = Packable {
    model_identifier: "AdaptivePIF",
    xml: include_str!(concat!(env!("OUT_DIR"), "/AdaptivePIF.xml")),
    third_party: licenses::ADAPTIVE_PIF,
};

#[derive(Debug, thiserror::Error)]
pub enum PackError {
    #[error("modelDescription/{0}.xml was missing when ghv was built; generate it (see modelDescription/README.md) and rebuild")]
    NoDescription(&'static str),
    #[error("modelDescription/{0}.xml, embedded when ghv was built, does not parse: {1}")]
    BadDescription(&'static str, ModelDescriptionError),
    #[error(
        "modelDescription/{0}.xml, embedded when ghv was built, names the model identifier \
         {1:?}: the archive's binary would not be the one it names"
    )]
    WrongIdentifier(&'static str, String),
    #[error(
        "{} not found: ghv packs the FMUs from the libraries `cargo build --release` puts beside \
         it, so run target/release/ghv of such a build (ghv copied elsewhere has none), give \
         `ghv pack` the folder of such libraries with --libs DIR, or give `ghv run` packed \
         FMUs with --plant and --controller",
        .0.display()
    )]
    NoLibrary(PathBuf),
    #[error("{} not found in the folder --libs gives", .0.display())]
    NoGivenLibrary(PathBuf),
    #[error("{} not found in the folder --platform gives for {platform}", library.display())]
    NoPlatformLibrary { library: PathBuf, platform: String },
    #[error("--platform {0}: the library of {0} is packed already (this ghv's own platform, or given twice)")]
    PlatformTwice(String),
    #[error(
        "--platform {0}: this ghv lists the crates, and so the licences, of {1} libraries only"
    )]
    PlatformNotListed(String, String),
    #[error("--notice {0} is given twice")]
    NoticeTwice(String),
    #[error(
        "the licences of the crates compiled into {0} were not listed when ghv was built \
         ({1}); run `cargo fetch --locked` and build again (`cargo build --release --workspace`)"
    )]
    NoLicences(&'static str, String),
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
    #[error(transparent)]
    Persist(#[from] PersistError),
}

/// Folder of the running executable, where cargo puts the workspace's cdylibs too.
fn exe_dir() -> Result<PathBuf, PackError> {
    let exe = std::env::current_exe().map_err(PackError::NoExe)?;
    Ok(exe.parent().map(Path::to_path_buf).unwrap_or_default())
}

/// What `ghv pack` puts in an archive besides the model description and the library of this
/// platform: other platforms' libraries, and notices that come with them.
#[derive(Debug, Clone, Default)]
pub struct Extras {
    /// (FMI platform, the folder cargo built that platform's libraries into).
    pub platforms: Vec<(String, PathBuf)>,
    pub notices: Vec<Notice>,
}

impl Packable {
    /// Stages `<dir>/<id>.fmu` from the library beside the running `ghv` and the `extras`.
    pub fn pack_into(&self, extras: &Extras, dir: &Path) -> Result<Staged, PackError> {
        self.pack(&exe_dir()?, extras, dir)
    }

    /// Stages `<dir>/<id>.fmu` from the library of this platform in `libs` and the `extras`.
    pub fn pack_from(&self, libs: &Path, extras: &Extras, dir: &Path) -> Result<Staged, PackError> {
        self.pack(libs, extras, dir).map_err(|e| match e {
            PackError::NoLibrary(lib) => PackError::NoGivenLibrary(lib),
            other => other,
        })
    }

    fn pack(&self, libs: &Path, extras: &Extras, dir: &Path) -> Result<Staged, PackError> {
        let mut binaries = vec![(
            platform::HOST.to_owned(),
            self.library_in(platform::HOST, libs),
        )];
        for (name, folder) in &extras.platforms {
            if binaries.iter().any(|(packed, _)| packed == name) {
                return Err(PackError::PlatformTwice(name.clone()));
            }
            if !licenses::PLATFORMS.contains(&name.as_str()) {
                return Err(PackError::PlatformNotListed(
                    name.clone(),
                    licenses::PLATFORMS.join(", "),
                ));
            }
            let lib = self.library_in(name, folder);
            if !lib.is_file() {
                return Err(PackError::NoPlatformLibrary {
                    library: lib,
                    platform: name.clone(),
                });
            }
            binaries.push((name.clone(), lib));
        }
        for (k, notice) in extras.notices.iter().enumerate() {
            if extras.notices[..k].iter().any(|n| n.name == notice.name) {
                return Err(PackError::NoticeTwice(notice.name.clone()));
            }
        }
        self.write_archive(&binaries, &extras.notices, dir)
    }

    /// `<folder>/<library>`, as cargo names the FMU's library for `platform`.
    fn library_in(&self, platform: &str, folder: &Path) -> PathBuf {
        folder.join(platform::cargo_library_name(
            platform,
            self.model_identifier,
        ))
    }

    /// Whether the build listed the crates compiled into this FMU's library, whose licences
    /// an archive to hand on must carry.
    pub fn check_licences(&self) -> Result<(), PackError> {
        match (licenses::NOT_LISTED, self.third_party.is_empty()) {
            (Some(why), _) => Err(PackError::NoLicences(self.model_identifier, why.to_owned())),
            (None, true) => Err(PackError::NoLicences(
                self.model_identifier,
                "none found".to_owned(),
            )),
            (None, false) => Ok(()),
        }
    }

    /// The embedded model description, parsed.
    pub fn description(&self) -> Result<ModelDescription, PackError> {
        if self.xml.trim().is_empty() {
            return Err(PackError::NoDescription(self.model_identifier));
        }
        let md = ModelDescription::parse(self.xml)
            .map_err(|e| PackError::BadDescription(self.model_identifier, e))?;
        if md.model_identifier != self.model_identifier {
            return Err(PackError::WrongIdentifier(
                self.model_identifier,
                md.model_identifier,
            ));
        }
        Ok(md)
    }

    /// Writes `<dir>/<id>.fmu` with this platform's library `lib` only, and returns its path.
    pub fn write_fmu(&self, lib: &Path, dir: &Path) -> Result<PathBuf, PackError> {
        let staged =
            self.write_archive(&[(platform::HOST.to_owned(), lib.to_path_buf())], &[], dir)?;
        Ok(staged.persist()?)
    }

    /// The archive `<dir>/<id>.fmu`, staged: `modelDescription.xml`,
    /// `binaries/<platform>/<id>.<ext>` from each (platform, library) of `binaries`, and
    /// `documentation/` (`index.html`, the licences and the `notices`).
    pub fn write_archive(
        &self,
        binaries: &[(String, PathBuf)],
        notices: &[Notice],
        dir: &Path,
    ) -> Result<Staged, PackError> {
        let description = self.description()?;
        let mut libraries = Vec::new();
        for (name, lib) in binaries {
            let bytes = std::fs::read(lib).map_err(|_| PackError::NoLibrary(lib.to_path_buf()))?;
            let entry = format!(
                "binaries/{name}/{}",
                platform::binary_name(name, self.model_identifier)
            );
            libraries.push((entry, bytes));
        }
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
        let mut staged = Staged::create(path.clone()).map_err(write_err)?;
        // Zipped in memory (an FMU is a few MB), then written at once: a writer on the file
        // that fails (a full disk) would also print its own complaint when dropped.
        let mut zip = zip::ZipWriter::new(std::io::Cursor::new(Vec::new()));
        let opts = zip::write::SimpleFileOptions::default()
            .compression_method(zip::CompressionMethod::Deflated);
        zip.start_file("modelDescription.xml", opts)
            .map_err(zip_err)?;
        zip.write_all(self.xml.as_bytes()).map_err(write_err)?;
        for (entry, bytes) in &libraries {
            zip.start_file(entry.as_str(), opts).map_err(zip_err)?;
            zip.write_all(bytes).map_err(write_err)?;
        }
        let names: Vec<&str> = binaries.iter().map(|(name, _)| name.as_str()).collect();
        let index = documentation::index_html(&description, &names);
        let entries: Vec<&str> = libraries.iter().map(|(e, _)| e.as_str()).collect();
        let pages = [("index.html".to_owned(), index.into())]
            .into_iter()
            .chain(licenses::files(
                self.model_identifier,
                &entries,
                self.third_party,
                notices,
            ));
        for (name, text) in pages {
            zip.start_file(format!("documentation/{name}"), opts)
                .map_err(zip_err)?;
            zip.write_all(text.as_bytes()).map_err(write_err)?;
        }
        let bytes = zip.finish().map_err(zip_err)?.into_inner();
        staged.file().write_all(&bytes).map_err(write_err)?;
        Ok(staged)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const XML: Packable = Packable {
        model_identifier: "Demo",
        xml: r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="Demo" guid="{demo}">
  <CoSimulation modelIdentifier="Demo"/>
  <ModelVariables>
    <ScalarVariable name="y" valueReference="0" causality="output" variability="continuous">
      <Real/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure><Outputs><Unknown index="1"/></Outputs></ModelStructure>
</fmiModelDescription>
"#,
        third_party: &[ThirdParty {
            name: "demo-dep",
            version: "1.0.0",
            license: "MIT",
            files: &[("LICENSE-MIT", "Copyright (c) the demo authors")],
            platforms: &["linux64", "win64"],
        }],
    };

    fn read(z: &mut zip::ZipArchive<std::fs::File>, name: &str) -> String {
        let mut text = String::new();
        std::io::Read::read_to_string(&mut z.by_name(name).unwrap(), &mut text).unwrap();
        text
    }

    #[test]
    fn archive_holds_description_binary_documentation_and_licences() {
        let dir = tempfile::tempdir().unwrap();
        let lib = dir.path().join("libDemo.so");
        std::fs::write(&lib, b"ELF").unwrap();
        let fmu = XML.write_fmu(&lib, &dir.path().join("out")).unwrap();
        let mut z = zip::ZipArchive::new(std::fs::File::open(fmu).unwrap()).unwrap();
        let mut names: Vec<_> = z.file_names().map(str::to_string).collect();
        names.sort();
        let binary = format!(
            "binaries/{}/{}",
            platform::HOST,
            platform::binary_name(platform::HOST, "Demo")
        );
        assert_eq!(
            names,
            [
                binary.as_str(),
                "documentation/index.html",
                "documentation/licenses/LICENSE-APACHE.txt",
                "documentation/licenses/LICENSE-MIT.txt",
                "documentation/licenses/license.txt",
                "documentation/licenses/third-party/demo-dep-1.0.0/LICENSE-MIT",
                "modelDescription.xml"
            ]
        );
        let entry = read(&mut z, "documentation/licenses/license.txt");
        assert!(
            entry.contains("  demo-dep 1.0.0  MIT  LICENSE-MIT\n"),
            "{entry}"
        );
        assert_eq!(
            read(
                &mut z,
                "documentation/licenses/third-party/demo-dep-1.0.0/LICENSE-MIT"
            ),
            "Copyright (c) the demo authors"
        );
        assert_eq!(read(&mut z, "modelDescription.xml"), XML.xml);
        let page = read(&mut z, "documentation/index.html");
        assert!(
            page.contains("<h1>Demo</h1>") && page.contains("<code>y</code>"),
            "{page}"
        );
        let repo = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
        for (file, archived) in [
            ("LICENSE-MIT", "documentation/licenses/LICENSE-MIT.txt"),
            (
                "LICENSE-APACHE",
                "documentation/licenses/LICENSE-APACHE.txt",
            ),
        ] {
            let committed = std::fs::read_to_string(repo.join(file)).unwrap();
            assert!(committed.len() > 1000, "{file}");
            assert_eq!(read(&mut z, archived), committed, "{file}");
        }
    }

    /// A folder per platform, as cargo fills them: the host's `libDemo.so` and Windows'
    /// `Demo.dll` land in one archive, each in its platform's folder, with the notice given.
    #[cfg(target_os = "linux")]
    #[test]
    fn libraries_of_several_platforms_and_their_notices_are_packed() {
        let dir = tempfile::tempdir().unwrap();
        let (host, windows) = (dir.path().join("host"), dir.path().join("win"));
        std::fs::create_dir_all(&host).unwrap();
        std::fs::create_dir_all(&windows).unwrap();
        std::fs::write(host.join("libDemo.so"), b"ELF").unwrap();
        std::fs::write(windows.join("Demo.dll"), b"MZ").unwrap();
        let notice = Notice {
            name: "c-runtime".into(),
            file_name: "copyright".into(),
            text: "the runtime's notice".into(),
        };
        let extras = Extras {
            platforms: vec![("win64".into(), windows.clone())],
            notices: vec![notice],
        };
        let out = dir.path().join("out");
        let fmu = XML
            .pack_from(&host, &extras, &out)
            .unwrap()
            .persist()
            .unwrap();
        let mut z = zip::ZipArchive::new(std::fs::File::open(&fmu).unwrap()).unwrap();
        assert_eq!(read(&mut z, "binaries/linux64/Demo.so"), "ELF");
        assert_eq!(read(&mut z, "binaries/win64/Demo.dll"), "MZ");
        assert_eq!(
            read(
                &mut z,
                "documentation/licenses/third-party/c-runtime/copyright"
            ),
            "the runtime's notice"
        );
        let entry = read(&mut z, "documentation/licenses/license.txt");
        assert!(
            entry.contains("binaries/linux64/Demo.so, binaries/win64/Demo.dll also hold"),
            "{entry}"
        );
        let page = read(&mut z, "documentation/index.html");
        assert!(
            page.contains("<code>linux64</code>, <code>win64</code>"),
            "{page}"
        );

        std::fs::remove_file(windows.join("Demo.dll")).unwrap();
        let e = XML.pack_from(&host, &extras, &out).unwrap_err();
        assert!(matches!(e, PackError::NoPlatformLibrary { .. }), "{e}");
        assert!(e.to_string().contains("Demo.dll not found") && e.to_string().contains("win64"));
        let twice = Extras {
            platforms: vec![("linux64".into(), host.clone())],
            notices: vec![],
        };
        let e = XML.pack_from(&host, &twice, &out).unwrap_err();
        assert!(
            matches!(&e, PackError::PlatformTwice(p) if p == "linux64"),
            "{e}"
        );
        let unlisted = Extras {
            platforms: vec![("darwin64".into(), host.clone())],
            notices: vec![],
        };
        let e = XML.pack_from(&host, &unlisted, &out).unwrap_err();
        assert!(
            matches!(&e, PackError::PlatformNotListed(p, _) if p == "darwin64"),
            "{e}"
        );
    }

    /// Only the crates of the packed platforms are named, a crate of some of them as such;
    /// a failed archive leaves nothing, not even over an earlier good one.
    #[cfg(target_os = "linux")]
    #[test]
    fn licences_follow_the_platforms_packed_and_a_failed_pack_leaves_no_archive() {
        const LINKED: &[ThirdParty] = &[
            ThirdParty {
                name: "everywhere",
                version: "1.0.0",
                license: "MIT",
                files: &[],
                platforms: &["linux64", "win64"],
            },
            ThirdParty {
                name: "windows-only",
                version: "0.2.0",
                license: "MIT",
                files: &[],
                platforms: &["win64"],
            },
        ];
        let demo = Packable {
            third_party: LINKED,
            ..XML
        };
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("libDemo.so"), b"ELF").unwrap();
        std::fs::write(dir.path().join("Demo.dll"), b"MZ").unwrap();
        let out = dir.path().join("out");
        let entry_of = |fmu: &Path| {
            let mut z = zip::ZipArchive::new(std::fs::File::open(fmu).unwrap()).unwrap();
            read(&mut z, "documentation/licenses/license.txt")
        };
        let linux = demo
            .pack_from(dir.path(), &Extras::default(), &out)
            .unwrap()
            .persist()
            .unwrap();
        let entry = entry_of(&linux);
        assert!(entry.contains("  everywhere 1.0.0  MIT  "), "{entry}");
        assert!(!entry.contains("windows-only"), "{entry}");
        let both = Extras {
            platforms: vec![("win64".into(), dir.path().to_path_buf())],
            notices: vec![],
        };
        let staged = demo.pack_from(dir.path(), &both, &out).unwrap();
        let entry = entry_of(&staged.persist().unwrap());
        let windows_only = entry
            .lines()
            .find(|l| l.contains("windows-only 0.2.0  MIT  "));
        assert!(
            windows_only.is_some_and(|l| l.ends_with("  (win64 only)")),
            "{entry}"
        );
        let everywhere = entry.lines().find(|l| l.contains("everywhere 1.0.0"));
        assert!(everywhere.is_some_and(|l| !l.contains("only)")), "{entry}");

        let notice = |name: &str| Notice {
            name: name.into(),
            file_name: "LICENSE-MIT".into(),
            text: "x".into(),
        };
        let twice = Extras {
            platforms: vec![],
            notices: vec![notice("rt"), notice("rt")],
        };
        let e = demo.pack_from(dir.path(), &twice, &out).unwrap_err();
        assert!(matches!(&e, PackError::NoticeTwice(n) if n == "rt"), "{e}");
        // A notice in a crate's folder collides inside the archive, half-way through it.
        let clash = Extras {
            platforms: vec![],
            notices: vec![notice("demo-dep-1.0.0")],
        };
        let before = std::fs::read(out.join("Demo.fmu")).unwrap();
        assert!(XML.pack_from(dir.path(), &clash, &out).is_err());
        assert_eq!(
            std::fs::read(out.join("Demo.fmu")).unwrap(),
            before,
            "replaced"
        );
        let left: Vec<_> = std::fs::read_dir(&out)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(left, ["Demo.fmu"], "a partial archive stayed");
    }

    #[test]
    fn an_embedded_description_that_does_not_parse_is_an_error_naming_it() {
        let dir = tempfile::tempdir().unwrap();
        let lib = dir.path().join("libBad.so");
        std::fs::write(&lib, b"ELF").unwrap();
        let bad = Packable {
            model_identifier: "Bad",
            xml: "<fmiModelDescription/>",
            third_party: &[],
        };
        let err = bad.write_fmu(&lib, dir.path()).unwrap_err();
        assert!(matches!(err, PackError::BadDescription("Bad", _)), "{err}");
        assert!(
            err.to_string().starts_with("modelDescription/Bad.xml"),
            "{err}"
        );
        assert!(!dir.path().join("Bad.fmu").exists());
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
        let renamed = Packable {
            model_identifier: "Other",
            ..XML
        };
        let e = renamed
            .write_fmu(&dir.path().join("x"), dir.path())
            .unwrap_err();
        assert!(
            matches!(&e, PackError::WrongIdentifier("Other", id) if id == "Demo"),
            "{e}"
        );
        let empty = Packable {
            model_identifier: "Demo",
            xml: " ",
            third_party: &[],
        };
        let e = empty.check_licences().unwrap_err().to_string();
        assert!(
            e.contains("Demo") && e.contains("cargo fetch --locked"),
            "{e}"
        );
        XML.check_licences().unwrap();
        assert!(matches!(
            empty.write_fmu(&dir.path().join("x"), dir.path()),
            Err(PackError::NoDescription(_))
        ));
    }
}
