//! The platforms an FMU carries binaries for, and how each one is built from this machine.
//!
//! One row per shipped binary: its Rust target(s) (two for macOS, merged into one universal
//! dylib), the FMI 2.0 `binaries/` folder (none for aarch64 Linux, which FMI 2.0 does not
//! name), the FMI 3.0 platform tuples the same binary serves, and what it may link against.
//!
//! A target's standard library comes from rustup when it is installed there; otherwise, when
//! Debian's `rustc-web`/`cargo-web` are present (`/usr/bin/cargo`), from Debian's compiled std
//! of that architecture where `scripts/cross-toolchains.sh` unpacked one into
//! `target/debian-std` (aarch64), else it is compiled from the library sources of
//! `rust-web-src` (`/usr/lib/rustlib/src`) with `-Zbuild-std`. A platform whose
//! linker, standard library or SDK is missing is skipped with the reason, so a machine with
//! only the host toolchain still gets linux64 FMUs.

use std::path::{Path, PathBuf};
use std::process::Command;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Linker {
    /// The host's own toolchain.
    Host,
    /// A GNU cross compiler driver, e.g. `x86_64-w64-mingw32-gcc`.
    Gcc(&'static str),
    /// LLVM's Mach-O linker with the stand-in SDK of `scripts/darwin-sdk.sh`.
    Ld64Lld,
}

#[derive(Debug)]
pub struct Platform {
    /// Short name used in messages and in `target/cross/<name>/`.
    pub name: &'static str,
    /// Rust target triples; more than one are merged into a universal binary (`llvm-lipo`).
    pub rust_targets: &'static [&'static str],
    /// FMI 2.0 `binaries/<folder>`; `None` where FMI 2.0 defines no name.
    pub fmi2_folder: Option<&'static str>,
    /// FMI 3.0 `binaries/<arch>-<os>` tuples served by this one binary.
    pub fmi3_platforms: &'static [&'static str],
    /// File extension of the shipped library.
    pub extension: &'static str,
    pub linker: Linker,
    /// Libraries the shipped binary may need (compared case-insensitively: Windows DLL
    /// names are). Windows API sets (`api-ms-win-*`) are system libraries too.
    pub system_libraries: &'static [&'static str],
    /// How the binary can be run here for the instantiation check: natively, under Wine or qemu.
    pub runner: Runner,
    /// Whether the link lays out the code of the first instantiation together
    /// (`packaging/link/first-instantiate.ld`, an ELF linker script).
    pub first_instantiate_layout: bool,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Runner {
    Native,
    Wine,
    Qemu,
    /// Built and inspected only.
    None,
}

pub const LINUX64: Platform = Platform {
    name: "linux64",
    rust_targets: &["x86_64-unknown-linux-gnu"],
    fmi2_folder: Some("linux64"),
    fmi3_platforms: &["x86_64-linux"],
    extension: "so",
    linker: Linker::Host,
    system_libraries: &[
        "libc.so.6",
        "libm.so.6",
        "libgcc_s.so.1",
        "ld-linux-x86-64.so.2",
        "libpthread.so.0",
        "libdl.so.2",
        "librt.so.1",
    ],
    runner: Runner::Native,
    first_instantiate_layout: true,
};

pub const WIN64: Platform = Platform {
    name: "win64",
    rust_targets: &["x86_64-pc-windows-gnu"],
    fmi2_folder: Some("win64"),
    fmi3_platforms: &["x86_64-windows"],
    extension: "dll",
    linker: Linker::Gcc("x86_64-w64-mingw32-gcc"),
    // Rust's std needs these; all are part of Windows 10 and later (bcryptprimitives'
    // ProcessPrng since Windows 10). libgcc and winpthread are linked statically.
    system_libraries: &[
        "kernel32.dll",
        "ntdll.dll",
        "bcryptprimitives.dll",
        "msvcrt.dll",
        "userenv.dll",
        "ws2_32.dll",
        "advapi32.dll",
    ],
    runner: Runner::Wine,
    // PE: a linker script would replace mingw's whole layout, and Windows pages DLLs in
    // differently; not measured here.
    first_instantiate_layout: false,
};

pub const DARWIN64: Platform = Platform {
    name: "darwin64",
    rust_targets: &["x86_64-apple-darwin", "aarch64-apple-darwin"],
    fmi2_folder: Some("darwin64"),
    fmi3_platforms: &["x86_64-darwin", "aarch64-darwin"],
    extension: "dylib",
    linker: Linker::Ld64Lld,
    system_libraries: &["/usr/lib/libSystem.B.dylib"],
    runner: Runner::None,
    first_instantiate_layout: false,
};

pub const AARCH64_LINUX: Platform = Platform {
    name: "aarch64-linux",
    rust_targets: &["aarch64-unknown-linux-gnu"],
    fmi2_folder: None,
    fmi3_platforms: &["aarch64-linux"],
    extension: "so",
    linker: Linker::Gcc("aarch64-linux-gnu-gcc"),
    system_libraries: &[
        "libc.so.6",
        "libm.so.6",
        "libgcc_s.so.1",
        "ld-linux-aarch64.so.1",
        "libpthread.so.0",
        "libdl.so.2",
        "librt.so.1",
    ],
    runner: Runner::Qemu,
    // The same script would apply (GNU ld takes INSERT too), but the page-by-page check
    // (tests/test_binaries.py, tests/first_touch.c) runs natively only; not done.
    first_instantiate_layout: false,
};

/// Every platform, the host first (its build is the one packaging loads).
pub const PLATFORMS: &[&Platform] = &[&LINUX64, &WIN64, &DARWIN64, &AARCH64_LINUX];

/// Minimum macOS versions: 10.12 is the oldest Rust's x86_64 std supports, 11.0 the first
/// with Apple silicon. Fixed here so the binaries do not depend on the build machine.
const MACOS_DEPLOYMENT_TARGET: &[(&str, &str)] = &[
    ("x86_64-apple-darwin", "10.12"),
    ("aarch64-apple-darwin", "11.0"),
];

impl Platform {
    /// `lib<crate>.so` / `<crate>.dll` / `lib<crate>.dylib`, as cargo names a cdylib.
    pub fn library_file_name(&self, krate: &str) -> String {
        let stem = krate.replace('-', "_");
        match self.extension {
            "dll" => format!("{stem}.dll"),
            ext => format!("lib{stem}.{ext}"),
        }
    }

    pub fn is_system_library(&self, library: &str) -> bool {
        let lower = library.to_ascii_lowercase();
        lower.starts_with("api-ms-win-")
            || self
                .system_libraries
                .iter()
                .any(|l| l.eq_ignore_ascii_case(&lower))
    }
}

/// How a target's standard library is obtained.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum StdSource {
    /// Host target, or a target whose std rustup installed: the running toolchain.
    Installed,
    /// Debian's rustc/cargo with the target's std as Debian compiled it, unpacked (not
    /// installed) into this sysroot: `libstd-rust-web-dev` of the target's architecture
    /// (Debian has one for aarch64; none of Rust 1.96 for Windows or macOS). Compiling std
    /// from source was ~40 % of a cross build of the four crates. Unpacked rather than
    /// installed by multiarch: that installs arm64 `libc6` in `/lib/aarch64-linux-gnu`, which
    /// qemu-user's guest loader then takes (through the host's `/etc/ld.so.cache`) instead
    /// of the cross libc of `-L /usr/aarch64-linux-gnu`, and the test programs hung.
    Sysroot(PathBuf),
    /// Debian's rustc/cargo compile std from source (`-Zbuild-std`).
    BuildStd,
}

const DEBIAN_CARGO: &str = "/usr/bin/cargo";
const DEBIAN_RUSTC: &str = "/usr/bin/rustc";
const DEBIAN_STD_SOURCE: &str = "/usr/lib/rustlib/src/rust/library/std";
/// Where `scripts/cross-toolchains.sh` unpacks Debian's compiled std of other architectures.
const DEBIAN_STD_SYSROOT: &str = "target/debian-std";

fn host_rustc() -> String {
    std::env::var("RUSTC").unwrap_or_else(|_| "rustc".into())
}

/// Whether the sysroot `sysroot` holds a compiled std for `target`.
fn has_std(sysroot: &Path, target: &str) -> bool {
    let lib = sysroot.join("lib/rustlib").join(target).join("lib");
    std::fs::read_dir(lib)
        .map(|entries| {
            entries
                .flatten()
                .any(|e| e.file_name().to_string_lossy().starts_with("libstd-"))
        })
        .unwrap_or(false)
}

/// Whether the running toolchain has a std for `target`, else whether Debian's has one
/// (unpacked under `root`) or can build one.
pub fn std_source(target: &str, root: &Path) -> Result<StdSource, String> {
    let sysroot = Command::new(host_rustc())
        .args(["--print", "sysroot"])
        .output()
        .ok()
        .filter(|o| o.status.success())
        .map(|o| PathBuf::from(String::from_utf8_lossy(&o.stdout).trim()));
    if sysroot.is_some_and(|sysroot| has_std(&sysroot, target)) {
        return Ok(StdSource::Installed);
    }
    let debian = Path::new(DEBIAN_CARGO).exists() && Path::new(DEBIAN_RUSTC).exists();
    let unpacked = root.join(DEBIAN_STD_SYSROOT);
    if debian && has_std(&unpacked, target) {
        return Ok(StdSource::Sysroot(unpacked));
    }
    if debian && Path::new(DEBIAN_STD_SOURCE).exists() {
        return Ok(StdSource::BuildStd);
    }
    Err(format!(
        "no standard library for {target}: `rustup target add {target}`, or apt-get install \
         rustc-web cargo-web rust-web-src"
    ))
}

fn on_path(program: &str) -> Option<PathBuf> {
    if program.contains('/') {
        return Path::new(program).exists().then(|| program.into());
    }
    std::env::var_os("PATH").and_then(|paths| {
        std::env::split_paths(&paths)
            .map(|d| d.join(program))
            .find(|p| p.is_file())
    })
}

/// An LLVM tool by its plain name, or from Debian's versioned `/usr/lib/llvm-N/bin`.
pub fn llvm_tool(name: &str) -> Option<PathBuf> {
    on_path(name).or_else(|| {
        let mut dirs: Vec<PathBuf> = std::fs::read_dir("/usr/lib")
            .ok()?
            .flatten()
            .map(|e| e.path())
            .filter(|p| {
                p.file_name()
                    .is_some_and(|n| n.to_string_lossy().starts_with("llvm-"))
            })
            .collect();
        dirs.sort();
        dirs.into_iter()
            .rev()
            .map(|d| d.join("bin").join(name))
            .find(|p| p.is_file())
    })
}

/// The stand-in macOS SDK (`libSystem.tbd` and its aliases), made by `scripts/darwin-sdk.sh`.
pub fn darwin_sdk(root: &Path) -> Option<PathBuf> {
    let sdk = std::env::var_os("DARWIN_SDK")
        .map(PathBuf::from)
        .unwrap_or_else(|| root.join("target/darwin-sdk"));
    sdk.join("usr/lib/libSystem.tbd").is_file().then_some(sdk)
}

/// A platform ready to build: the std source of each target and the tools found.
#[derive(Debug)]
pub struct Toolchain {
    pub std: Vec<StdSource>,
    pub linker: Option<PathBuf>,
    pub lipo: Option<PathBuf>,
    pub sdk: Option<PathBuf>,
}

/// Everything `platform` needs, or why it cannot be built here.
pub fn toolchain(platform: &Platform, root: &Path) -> Result<Toolchain, String> {
    let std = platform
        .rust_targets
        .iter()
        .map(|t| {
            if platform.linker == Linker::Host {
                Ok(StdSource::Installed)
            } else {
                std_source(t, root)
            }
        })
        .collect::<Result<Vec<_>, _>>()?;
    let (linker, lipo, sdk) = match platform.linker {
        Linker::Host => (None, None, None),
        Linker::Gcc(gcc) => (
            Some(on_path(gcc).ok_or_else(|| format!("no linker {gcc} on PATH"))?),
            None,
            None,
        ),
        Linker::Ld64Lld => (
            Some(llvm_tool("ld64.lld").ok_or("no ld64.lld (apt-get install lld)")?),
            Some(llvm_tool("llvm-lipo").ok_or("no llvm-lipo (apt-get install llvm)")?),
            Some(
                darwin_sdk(root)
                    .ok_or("no macOS SDK stubs in target/darwin-sdk (run scripts/darwin-sdk.sh)")?,
            ),
        ),
    };
    Ok(Toolchain {
        std,
        linker,
        lipo,
        sdk,
    })
}

fn env_key(target: &str) -> String {
    target.to_ascii_uppercase().replace('-', "_")
}

/// Build the shipped libraries of `crates` for `platform`; returns the directory holding
/// them under the names of [`Platform::library_file_name`].
pub fn build_shipped(
    platform: &Platform,
    tools: &Toolchain,
    crates: &[&str],
    root: &Path,
) -> Result<PathBuf, String> {
    // The host platform too is built with an explicit --target, so that its flags (path
    // remapping) apply to the shipped library and not to build scripts, and its artifacts
    // do not collide with the test builds in target/release.
    let target_dir = root.join("target/cross");
    let mut per_target = Vec::new();
    for (target, std) in platform.rust_targets.iter().zip(&tools.std) {
        cross_build(platform, tools, target, std, crates, root, &target_dir)?;
        per_target.push(target_dir.join(target).join("release"));
    }
    if per_target.len() == 1 {
        return Ok(per_target.remove(0));
    }
    // Several architectures: one universal library, as macOS loaders expect.
    let out = target_dir.join(platform.name);
    std::fs::create_dir_all(&out).map_err(|e| e.to_string())?;
    let lipo = tools
        .lipo
        .as_ref()
        .expect("multi-target platforms have lipo");
    for krate in crates {
        let file = platform.library_file_name(krate);
        let status = Command::new(lipo)
            .arg("-create")
            .args(per_target.iter().map(|d| d.join(&file)))
            .arg("-output")
            .arg(out.join(&file))
            .status()
            .map_err(|e| format!("cannot run {}: {e}", lipo.display()))?;
        if !status.success() {
            return Err(format!("llvm-lipo failed for {file} ({status})"));
        }
    }
    Ok(out)
}

/// `cargo <subcommand> --release --target <target>` with everything a cross build of
/// `platform` needs: the compiler and std source, linker, SDK, deployment target and the
/// path remapping that makes the bytes independent of the build machine.
pub fn cross_cargo(
    platform: &Platform,
    tools: &Toolchain,
    target: &str,
    std: &StdSource,
    subcommand: &str,
    root: &Path,
    target_dir: &Path,
) -> Result<Command, String> {
    let (cargo, rustc) = match std {
        StdSource::Installed => (
            std::env::var("CARGO").unwrap_or_else(|_| "cargo".into()),
            host_rustc(),
        ),
        StdSource::Sysroot(_) | StdSource::BuildStd => (DEBIAN_CARGO.into(), DEBIAN_RUSTC.into()),
    };
    let mut cmd = Command::new(&cargo);
    cmd.current_dir(root)
        .env("RUSTC", &rustc)
        .args([subcommand, "--release", "--target", target, "--target-dir"])
        .arg(target_dir);
    if *std != StdSource::Installed {
        // Debian's cargo must find Debian's rustc, not a rustup proxy earlier on PATH.
        let path = std::env::var_os("PATH").unwrap_or_default();
        let mut dirs = vec![PathBuf::from("/usr/bin")];
        dirs.extend(std::env::split_paths(&path));
        cmd.env(
            "PATH",
            std::env::join_paths(dirs).map_err(|e| e.to_string())?,
        )
        .env_remove("RUSTUP_TOOLCHAIN")
        // build-std is an unstable cargo feature; the Debian compiler is a stable build. Set
        // for every target built with Debian's toolchain, not only those with build-std:
        // they share target/cross and its host units (proc macros, build scripts), which
        // cargo rebuilds when RUSTC_BOOTSTRAP changes, and with them everything above them
        // (a win64 test build after an aarch64 build without it recompiled serde, fmi-cs
        // and the rest, 205 -> 488 s).
        .env("RUSTC_BOOTSTRAP", "1");
    }
    if *std == StdSource::BuildStd {
        // `test` too, for the shipped build as well: a `cargo test` with build-std makes every
        // unit depend on the `test` crate, so with a different crate set here the test builds
        // of the foreign binaries (scripts/test-foreign.sh) would recompile all four FMU
        // libraries. It is passed as an unused, non-prelude crate: nothing of it is linked
        // into a library (packaging's export and import checks would see it).
        cmd.arg("-Zbuild-std=std,panic_unwind,test");
    }
    let home = std::env::var("CARGO_HOME")
        .map(PathBuf::from)
        .unwrap_or_else(|_| {
            PathBuf::from(std::env::var("HOME").unwrap_or_default()).join(".cargo")
        });
    // Reproducible bytes: no build-machine paths in panic messages and debug info.
    let mut flags = vec![
        format!("--remap-path-prefix={}=/build", root.display()),
        format!("--remap-path-prefix={}=/cargo", home.display()),
        "--remap-path-prefix=/usr/lib/rustlib/src/rust=/rustc".to_string(),
    ];
    if let StdSource::Sysroot(sysroot) = std {
        // Target units only (CARGO_TARGET_<triple>_RUSTFLAGS): build scripts and proc macros
        // keep the host std of Debian's own sysroot.
        flags.push(format!("--sysroot={}", sysroot.display()));
    }
    let key = env_key(target);
    match platform.linker {
        Linker::Host => {}
        Linker::Gcc(_) => {
            cmd.env(
                format!("CARGO_TARGET_{key}_LINKER"),
                tools.linker.as_ref().unwrap(),
            );
            if platform.extension == "dll" {
                // GNU ld writes the link time into the PE header unless told not to.
                flags.push("-Clink-arg=-Wl,--no-insert-timestamp".into());
            }
        }
        Linker::Ld64Lld => {
            let sdk = tools.sdk.as_ref().unwrap();
            cmd.env(
                format!("CARGO_TARGET_{key}_LINKER"),
                tools.linker.as_ref().unwrap(),
            );
            flags.push("-Clinker-flavor=ld64.lld".into());
            flags.push(format!("-Clink-arg=-L{}/usr/lib", sdk.display()));
            // rustc would otherwise ask `xcrun` (absent here) for the SDK.
            cmd.env("SDKROOT", sdk);
            let deployment = MACOS_DEPLOYMENT_TARGET
                .iter()
                .find(|(t, _)| *t == target)
                .map(|(_, v)| *v)
                .expect("every darwin target has a deployment target");
            cmd.env("MACOSX_DEPLOYMENT_TARGET", deployment);
            // GNU strip cannot edit Mach-O; the linker drops local symbols instead.
            flags.push("-Clink-arg=-x".into());
            cmd.env("CARGO_PROFILE_RELEASE_STRIP", "false");
        }
    }
    if platform.first_instantiate_layout {
        let script = first_instantiate_script(root)?;
        flags.push(format!("-Clink-arg=-Wl,-T,{}", script.display()));
    }
    cmd.env(format!("CARGO_TARGET_{key}_RUSTFLAGS"), flags.join(" "));
    Ok(cmd)
}

/// `packaging/link/first-instantiate.ld`, copied to `target/link/` under a name carrying its
/// content hash. Why a copy: cargo does not track files the linker reads, but it does track
/// the flags, so an edited script changes the link argument that names it and the libraries
/// are linked again.
fn first_instantiate_script(root: &Path) -> Result<PathBuf, String> {
    use sha2::{Digest, Sha256};
    let source = root.join("packaging/link/first-instantiate.ld");
    let text = std::fs::read(&source).map_err(|e| format!("{}: {e}", source.display()))?;
    let digest = Sha256::digest(&text);
    let hex: String = digest[..6].iter().map(|b| format!("{b:02x}")).collect();
    let dir = root.join("target/link");
    std::fs::create_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let copy = dir.join(format!("first-instantiate-{hex}.ld"));
    if std::fs::read(&copy).ok().as_deref() != Some(&text[..]) {
        std::fs::write(&copy, &text).map_err(|e| format!("{}: {e}", copy.display()))?;
    }
    Ok(copy)
}

fn cross_build(
    platform: &Platform,
    tools: &Toolchain,
    target: &str,
    std: &StdSource,
    crates: &[&str],
    root: &Path,
    target_dir: &Path,
) -> Result<(), String> {
    if platform.linker == Linker::Ld64Lld {
        // A dylib records its own install name, by default the absolute path it was linked
        // at (a build-machine path in the shipped bytes). Each library gets the relocatable
        // `@rpath/<file>` instead, one `cargo rustc` per crate since the name differs.
        for krate in crates {
            let mut cmd = cross_cargo(platform, tools, target, std, "rustc", root, target_dir)?;
            cmd.args(["-p", krate, "--lib", "--"]).arg(format!(
                "-Clink-args=-install_name @rpath/{}",
                platform.library_file_name(krate)
            ));
            run_cargo(cmd, platform, target)?;
        }
        return Ok(());
    }
    let mut cmd = cross_cargo(platform, tools, target, std, "build", root, target_dir)?;
    for krate in crates {
        cmd.args(["-p", krate]);
    }
    run_cargo(cmd, platform, target)
}

fn run_cargo(mut cmd: Command, platform: &Platform, target: &str) -> Result<(), String> {
    eprintln!("  {}: cargo --target {target}", platform.name);
    let status = cmd.status().map_err(|e| format!("cannot run cargo: {e}"))?;
    if status.success() {
        Ok(())
    } else {
        Err(format!("cargo --target {target} failed ({status})"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn library_names_follow_cargo_per_platform() {
        assert_eq!(LINUX64.library_file_name("fmu-road"), "libfmu_road.so");
        assert_eq!(WIN64.library_file_name("fmu-road"), "fmu_road.dll");
        assert_eq!(DARWIN64.library_file_name("fmu-road"), "libfmu_road.dylib");
    }

    #[test]
    fn system_libraries_are_matched_without_case_and_api_sets_are_system() {
        assert!(WIN64.is_system_library("KERNEL32.dll"));
        assert!(WIN64.is_system_library("api-ms-win-core-synch-l1-2-0.dll"));
        assert!(!WIN64.is_system_library("libgcc_s_seh-1.dll"));
        assert!(!LINUX64.is_system_library("libstdc++.so.6"));
        assert!(DARWIN64.is_system_library("/usr/lib/libSystem.B.dylib"));
    }

    #[test]
    fn the_table_names_every_platform_once_host_first() {
        assert_eq!(PLATFORMS[0].linker, Linker::Host);
        let fmi3: Vec<&str> = PLATFORMS
            .iter()
            .flat_map(|p| p.fmi3_platforms.iter().copied())
            .collect();
        assert_eq!(
            fmi3,
            [
                "x86_64-linux",
                "x86_64-windows",
                "x86_64-darwin",
                "aarch64-darwin",
                "aarch64-linux"
            ]
        );
        // aarch64 Linux has no FMI 2.0 folder name; everything else has exactly one.
        assert_eq!(AARCH64_LINUX.fmi2_folder, None);
        assert_eq!(DARWIN64.rust_targets.len(), DARWIN64.fmi3_platforms.len());
    }
}
