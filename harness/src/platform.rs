//! FMI 2.0 platforms (§2.4): the `binaries/<platform>/` folder of an archive, the file name of
//! a model's library there, and the platform this build of `ghv` runs on and so loads.

#[cfg(not(target_pointer_width = "64"))]
compile_error!("ghv loads FMU binaries of the 64-bit platforms linux64, win64 and darwin64 only");

/// The platforms FMI 2.0 names (§2.4), each a folder under `binaries/`.
pub const ALL: [&str; 6] = [
    "win32", "win64", "linux32", "linux64", "darwin32", "darwin64",
];

/// The platform of the running `ghv`: the `binaries/` folder it loads an FMU's library from.
pub const HOST: &str = if cfg!(windows) {
    "win64"
} else if cfg!(target_os = "macos") {
    "darwin64"
} else {
    "linux64"
};

/// The extension FMI 2.0 §2.4 gives each platform family's libraries.
pub fn extension(platform: &str) -> &'static str {
    if platform.starts_with("win") {
        "dll"
    } else if platform.starts_with("darwin") {
        "dylib"
    } else {
        "so"
    }
}

/// `<model_identifier>.<extension>`: the library's name in `binaries/<platform>/`.
pub fn binary_name(platform: &str, model_identifier: &str) -> String {
    format!("{model_identifier}.{}", extension(platform))
}

/// The name cargo gives a `cdylib` named `model_identifier` built for `platform`:
/// `lib<id>.so` or `lib<id>.dylib`, `<id>.dll` on Windows.
pub fn cargo_library_name(platform: &str, model_identifier: &str) -> String {
    match extension(platform) {
        "dll" => format!("{model_identifier}.dll"),
        ext => format!("lib{model_identifier}.{ext}"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_follow_the_platform() {
        assert_eq!(binary_name("linux64", "M"), "M.so");
        assert_eq!(binary_name("win64", "M"), "M.dll");
        assert_eq!(binary_name("darwin64", "M"), "M.dylib");
        assert_eq!(cargo_library_name("linux64", "M"), "libM.so");
        assert_eq!(cargo_library_name("win64", "M"), "M.dll");
        assert_eq!(cargo_library_name("darwin64", "M"), "libM.dylib");
        let expected = match (cfg!(windows), cfg!(target_os = "macos")) {
            (true, _) => "win64",
            (_, true) => "darwin64",
            _ => "linux64",
        };
        assert_eq!(HOST, expected);
        assert!(ALL.contains(&HOST));
    }
}
