//! The licences each packed FMU carries in `documentation/licenses/` (FMI 2.0 §2.3 strongly
//! recommends all licence and copyright information there, with `license.txt` as the entry
//! point): the project's own, under which the FMU is distributed, and those of the crates
//! compiled into its library, whose MIT, Apache-2.0, Zlib, ISC and Unicode licences ask that
//! their notices travel with the binary. The list of crates comes from `cargo tree` when `ghv`
//! is built, their licence files from where `cargo metadata` says their sources are
//! (`build.rs`).

use std::borrow::Cow;

/// A registry crate linked into an FMU library.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ThirdParty {
    pub name: &'static str,
    pub version: &'static str,
    /// The SPDX expression its package declares.
    pub license: &'static str,
    /// Its licence files as published (name, text); none when the package ships none.
    pub files: &'static [(&'static str, &'static str)],
    /// The FMI platforms whose library it is compiled into (windows-link on win64 only).
    pub platforms: &'static [&'static str],
}

// `ELASTIC_GHV` and `ADAPTIVE_PIF`, the crates of each FMU library, `PLATFORMS`, the FMI
// platforms they were listed for (this build's and win64, linux64), and `NOT_LISTED`, why the
// build could not list them (then all are empty).
include!(concat!(env!("OUT_DIR"), "/third_party.rs"));

/// A licence or copyright file given when packing, for what one of the libraries links that is
/// no crate (such as the C runtime start-up code a cross-built Windows library holds): carried
/// as `licenses/third-party/<name>/<file_name>`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Notice {
    pub name: String,
    pub file_name: String,
    pub text: String,
}

/// Whether the standard MIT and Apache-2.0 texts are the licence `expression` names (for a
/// crate that ships no licence file of its own).
fn mit_or_apache(expression: &str) -> bool {
    let ids: Vec<&str> = expression
        .split(|c: char| c.is_whitespace() || "()/".contains(c))
        .filter(|t| !t.is_empty() && *t != "OR" && *t != "AND")
        .collect();
    !ids.is_empty() && ids.iter().all(|id| matches!(*id, "MIT" | "Apache-2.0"))
}

/// The project's licence files, as paths under `documentation/` and their texts.
pub const OWN: [(&str, &str); 2] = [
    (
        "licenses/LICENSE-MIT.txt",
        include_str!("../../LICENSE-MIT"),
    ),
    (
        "licenses/LICENSE-APACHE.txt",
        include_str!("../../LICENSE-APACHE"),
    ),
];

/// Where a crate's licence file goes under `documentation/`.
fn third_party_path(c: &ThirdParty, file: &str) -> String {
    format!("licenses/third-party/{}-{}/{file}", c.name, c.version)
}

/// Every licence file of the FMU `model_identifier`, whose libraries (the archive's entries
/// `binaries/<platform>/<file>`) link those of `crates` listed for their platforms, as paths
/// under `documentation/` and texts: `licenses/license.txt` first, saying which licence covers
/// what, then the project's texts, each crate's and the `notices`.
pub fn files(
    model_identifier: &str,
    binaries: &[&str],
    crates: &'static [ThirdParty],
    notices: &[Notice],
) -> Vec<(String, Cow<'static, str>)> {
    let packed: Vec<&str> = binaries
        .iter()
        .filter_map(|entry| entry.split('/').nth(1))
        .collect();
    let crates: Vec<&ThirdParty> = crates
        .iter()
        .filter(|c| c.platforms.iter().any(|p| packed.contains(p)))
        .collect();
    let (its, holds) = match binaries {
        [one] => ("Its library", format!("{one} also holds")),
        many => ("Its libraries", format!("{} also hold", many.join(", "))),
    };
    let mut entry = format!(
        "{model_identifier}.fmu, from ghv-fmi {}, is licensed under either of the MIT licence \
         (LICENSE-MIT.txt) or the Apache License, Version 2.0 (LICENSE-APACHE.txt), at your \
         option.\n\n{its} {holds} the Rust standard library (MIT OR Apache-2.0, the texts \
         above) and these crates, compiled in, each under its own licence, whose files are in \
         third-party/<crate>-<version>/:\n\n",
        env!("CARGO_PKG_VERSION")
    );
    for c in &crates {
        let shipped = if c.files.is_empty() && mit_or_apache(c.license) {
            "(the package ships no licence file; the texts above are those of MIT and Apache-2.0)"
                .to_owned()
        } else if c.files.is_empty() {
            "(the package ships no licence file)".to_owned()
        } else {
            c.files
                .iter()
                .map(|(f, _)| *f)
                .collect::<Vec<_>>()
                .join(", ")
        };
        // A crate of some of the packed libraries only says which.
        let only = match packed.iter().all(|p| c.platforms.contains(p)) {
            true => String::new(),
            false => format!("  ({} only)", c.platforms.join(", ")),
        };
        entry.push_str(&format!(
            "  {} {}  {}  {shipped}{only}\n",
            c.name, c.version, c.license
        ));
    }
    if !notices.is_empty() {
        entry.push_str(
            "\nand, given when the FMU was packed, the licence and copyright notices of what one \
             of them links that is no crate, in third-party/<name>/:\n\n",
        );
        for n in notices {
            entry.push_str(&format!("  {}  {}\n", n.name, n.file_name));
        }
    }
    let mut all = vec![("licenses/license.txt".to_owned(), Cow::Owned(entry))];
    all.extend(
        OWN.iter()
            .map(|(path, text)| (path.to_string(), Cow::Borrowed(*text))),
    );
    for c in &crates {
        all.extend(
            c.files
                .iter()
                .map(|(f, text)| (third_party_path(c, f), Cow::Borrowed(*text))),
        );
    }
    all.extend(notices.iter().map(|n| {
        (
            format!("licenses/third-party/{}/{}", n.name, n.file_name),
            Cow::Owned(n.text.clone()),
        )
    }));
    all
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The build found the crates each FMU links: the numerics and the serialisation of the
    /// FMU state, but no proc-macro crate and none of the workspace's own.
    #[test]
    fn each_fmu_lists_the_crates_its_library_links() {
        for (crates, only) in [(ELASTIC_GHV, None), (ADAPTIVE_PIF, Some("const_format"))] {
            let names: Vec<&str> = crates.iter().map(|c| c.name).collect();
            for linked in ["nalgebra", "num-complex", "serde", "postcard", "sha2"] {
                assert!(names.contains(&linked), "{linked} missing from {names:?}");
            }
            for not_linked in ["serde_derive", "syn", "ghv-plant", "fmi2-export", "cc"] {
                assert!(!names.contains(&not_linked), "{not_linked} in {names:?}");
            }
            if let Some(controller_only) = only {
                assert!(names.contains(&controller_only));
            }
            let nalgebra = crates.iter().find(|c| c.name == "nalgebra").unwrap();
            assert_eq!(nalgebra.license, "Apache-2.0");
            assert!(nalgebra
                .files
                .iter()
                .any(|(_, t)| t.contains("Apache License")));
        }
        assert!(!ELASTIC_GHV.iter().any(|c| c.name == "const_format"));
    }

    #[test]
    fn the_build_listed_the_crates() {
        assert_eq!(NOT_LISTED, None);
    }

    #[test]
    fn standard_texts_stand_for_mit_and_apache_only() {
        for covered in [
            "MIT",
            "MIT OR Apache-2.0",
            "MIT/Apache-2.0",
            "(MIT OR Apache-2.0)",
        ] {
            assert!(mit_or_apache(covered), "{covered}");
        }
        for not in [
            "",
            "ISC",
            "Zlib OR Apache-2.0 OR MIT",
            "(MIT OR Apache-2.0) AND Unicode-3.0",
        ] {
            assert!(!mit_or_apache(not), "{not}");
        }
    }

    #[test]
    fn the_entry_point_names_every_crate_and_every_file_is_there() {
        let all = files(
            "ElasticGHV",
            &["binaries/linux64/ElasticGHV.so"],
            ELASTIC_GHV,
            &[],
        );
        let (entry_path, entry) = &all[0];
        assert_eq!(entry_path, "licenses/license.txt");
        assert!(
            entry.contains("Its library binaries/linux64/ElasticGHV.so also holds"),
            "{entry}"
        );
        assert!(!entry.contains("given when the FMU was packed"), "{entry}");
        // The crates of the Linux library, not those the Windows one adds.
        let windows_only = ELASTIC_GHV.iter().find(|c| c.platforms == ["win64"]);
        assert!(
            windows_only.is_some_and(|c| !entry.contains(c.name)),
            "{entry}"
        );
        for c in ELASTIC_GHV
            .iter()
            .filter(|c| c.platforms.contains(&"linux64"))
        {
            assert!(
                entry.contains(&format!("  {} {}  {}  ", c.name, c.version, c.license)),
                "{} not in {entry}",
                c.name
            );
            for (f, text) in c.files {
                let path = third_party_path(c, f);
                assert!(all.iter().any(|(p, t)| *p == path && t == text), "{path}");
            }
        }
        let paths: std::collections::BTreeSet<&String> = all.iter().map(|(p, _)| p).collect();
        assert_eq!(paths.len(), all.len(), "a path twice");
    }

    #[test]
    fn every_library_and_every_notice_is_named() {
        let notice = Notice {
            name: "mingw-w64-runtime".into(),
            file_name: "copyright".into(),
            text: "Copyright (c) the runtime's authors".into(),
        };
        let binaries = [
            "binaries/linux64/AdaptivePIF.so",
            "binaries/win64/AdaptivePIF.dll",
        ];
        let all = files(
            "AdaptivePIF",
            &binaries,
            ADAPTIVE_PIF,
            std::slice::from_ref(&notice),
        );
        let entry = &all[0].1;
        assert!(
            entry.contains(
                "Its libraries binaries/linux64/AdaptivePIF.so, binaries/win64/AdaptivePIF.dll \
                 also hold"
            ),
            "{entry}"
        );
        assert!(
            entry.contains("  mingw-w64-runtime  copyright\n"),
            "{entry}"
        );
        let carried = all
            .iter()
            .find(|(p, _)| p == "licenses/third-party/mingw-w64-runtime/copyright");
        assert_eq!(carried.map(|(_, t)| t.as_ref()), Some(notice.text.as_str()));
    }
}
