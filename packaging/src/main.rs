//! `cargo run --release -p packaging [dist-dir] [--all-platforms]`: build every FMU library
//! for every platform whose toolchain is installed and write `dist/*.fmu`.
//!
//! `--all-platforms` (the release) fails instead of skipping a platform. The environment
//! variable `FMU_PLATFORMS=linux64,win64` restricts the build to the platforms named.
//!
//! `cargo run --release -p packaging -- cargo <platform> <subcommand> [args]` runs cargo for
//! that platform's target with the same toolchain set-up as the shipped build, and with its
//! runner (Wine, qemu-user) as the target runner: `... cargo win64 test -p fmu-road --test
//! conformance` runs the conformance suite as a Windows program.
//!
//! `cargo run --release -p packaging -- conformance <platform> <crate>...` compiles the
//! conformance test of each crate for that platform and runs them there, side by side,
//! against the shipped libraries in `FMI_CS_TEST_LIBRARY_DIR` (what `scripts/test-foreign.sh`
//! does for win64 and aarch64-linux).

use packaging::binary_check::{check_slices, inspect};
use packaging::platforms::{build_shipped, toolchain, Platform, Runner, PLATFORMS};
use packaging::runners::foreign_instantiate_check;
use packaging::*;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

struct Built {
    platform: &'static Platform,
    dir: PathBuf,
    compiler: Option<PathBuf>,
}

fn wanted(platform: &Platform) -> bool {
    match std::env::var("FMU_PLATFORMS") {
        Ok(list) => list.split(',').any(|p| p.trim() == platform.name),
        Err(_) => true,
    }
}

fn build_platforms(all_required: bool) -> Result<Vec<Built>, String> {
    let root = workspace_root();
    let mut built = Vec::new();
    for &platform in PLATFORMS {
        if !wanted(platform) {
            eprintln!("  {}: skipped (not in FMU_PLATFORMS)", platform.name);
            continue;
        }
        let tools = match toolchain(platform, &root).and_then(|t| {
            if platform.runner == Runner::Wine || platform.runner == Runner::Qemu {
                packaging::runners::runner_program(platform)?;
            }
            Ok(t)
        }) {
            Ok(tools) => tools,
            Err(why) if !all_required => {
                eprintln!("  {}: skipped: {why}", platform.name);
                continue;
            }
            Err(why) => return Err(format!("{}: {why}", platform.name)),
        };
        let started = std::time::Instant::now();
        let dir = build_shipped(platform, &tools, FMU_CRATES, &root)?;
        eprintln!(
            "  {}: built in {:.0} s",
            platform.name,
            started.elapsed().as_secs_f64()
        );
        built.push(Built {
            platform,
            dir,
            compiler: tools.linker.clone(),
        });
    }
    if built.first().map(|b| b.platform.name) != Some("linux64") {
        return Err("the host platform linux64 must be built (FMU_PLATFORMS?)".into());
    }
    Ok(built)
}

/// The models of every FMU crate, read from its `describe` build in `describe_dir`.
fn describe_all(describe_dir: &Path) -> Result<Vec<(&'static str, Vec<Described>)>, String> {
    FMU_CRATES
        .iter()
        .map(|krate| {
            Ok((
                *krate,
                describe_library(&described_library(describe_dir, krate))?,
            ))
        })
        .collect()
}

/// Every cargo build this process starts from now on embeds the GUIDs and tokens of
/// `described` (see [`EMBEDDED_TOKENS_VAR`]).
fn embed_tokens_in_cargo_builds(described: &[(&'static str, Vec<Described>)]) {
    let all: Vec<&Described> = described.iter().flat_map(|(_, m)| m).collect();
    // Set before any cargo child starts; the process has no other threads here.
    std::env::set_var(EMBEDDED_TOKENS_VAR, embedded_tokens(&all));
}

fn run(dist: &Path, all_required: bool) -> Result<(), String> {
    let root = workspace_root();
    let describe_dir = root.join("target").join("describe");
    eprintln!("building FMU libraries (describe build for the host, then shipped builds)...");
    cargo_build(FMU_CRATES, true, &describe_dir)?;
    let described = describe_all(&describe_dir)?;
    // The shipped builds embed every model's GUID and instantiation token, so their first
    // fmi2Instantiate after a load compares strings instead of rendering descriptions.
    // check_binary_accepts below instantiates every model of the shipped binary with the
    // GUID and token rendered here: an embedded value that differed could not ship.
    embed_tokens_in_cargo_builds(&described);
    let built = build_platforms(all_required)?;
    eprintln!(
        "platforms: {}",
        built
            .iter()
            .map(|b| b.platform.name)
            .collect::<Vec<_>>()
            .join(", ")
    );

    std::fs::create_dir_all(dist).map_err(|e| format!("{}: {e}", dist.display()))?;
    let dist3 = dist.join(FMI3_DIR);
    std::fs::create_dir_all(&dist3).map_err(|e| format!("{}: {e}", dist3.display()))?;
    let expected = expected_exports();
    let mut tables = String::new();
    for (krate, models) in described.iter() {
        if models.is_empty() {
            eprintln!("  {krate}: carries no model yet, skipped");
            continue;
        }
        let guids: Vec<&str> = models.iter().map(|m| m.guid.as_str()).collect();
        let tokens: Vec<&str> = models
            .iter()
            .map(|m| m.instantiation_token.as_str())
            .collect();
        let mut binaries = Vec::new();
        for b in &built {
            let path = b.dir.join(b.platform.library_file_name(krate));
            let slices = inspect(&path)?;
            // One binary serves both standards: it exports both function sets.
            check_slices(&slices, &expected, |l| b.platform.is_system_library(l))
                .map_err(|e| format!("{}: {e}", path.display()))?;
            for s in &slices {
                eprintln!(
                    "  {krate} {} {}: {} exports, needs {}; runs on {}",
                    b.platform.name,
                    s.architecture,
                    s.exports.len(),
                    s.libraries.join(" "),
                    s.minimum_os
                );
            }
            match b.platform.runner {
                Runner::Native => {
                    for model in models {
                        check_binary_accepts(&path, model)?;
                        check_binary_accepts3(&path, model)?;
                    }
                }
                Runner::Wine | Runner::Qemu => {
                    let compiler = b
                        .compiler
                        .as_ref()
                        .expect("cross platforms have a compiler");
                    foreign_instantiate_check(&root, b.platform, compiler, &path, &guids, &tokens)?;
                }
                Runner::None => {}
            }
            let bytes = std::fs::read(&path).map_err(|e| e.to_string())?;
            // The checked bytes, where the tests of foreign binaries load them from (the
            // build directory itself is rebuilt by those tests with test features).
            let shipped = root.join("target/shipped").join(b.platform.name);
            std::fs::create_dir_all(&shipped).map_err(|e| e.to_string())?;
            std::fs::write(shipped.join(b.platform.library_file_name(krate)), &bytes)
                .map_err(|e| e.to_string())?;
            binaries.push((b.platform, bytes));
        }
        // FMI 2.0 archives: only the platforms FMI 2.0 names.
        let entries: Vec<ArchiveBinary> = binaries
            .iter()
            .filter_map(|(p, bytes)| {
                p.fmi2_folder.map(|folder| ArchiveBinary {
                    folder,
                    extension: p.extension,
                    bytes,
                })
            })
            .collect();
        // FMI 3.0 archives: every platform built, under each of its FMI 3.0 tuples (a
        // universal macOS binary serves both x86_64-darwin and aarch64-darwin).
        let entries3: Vec<ArchiveBinary> = binaries
            .iter()
            .flat_map(|(p, bytes)| {
                p.fmi3_platforms.iter().map(|folder| ArchiveBinary {
                    folder,
                    extension: p.extension,
                    bytes,
                })
            })
            .collect();
        for model in models {
            let archive = fmu_archive_for(Standard::Fmi2, model, &entries)?;
            let name = format!("{}.fmu", model.model_identifier);
            std::fs::write(dist.join(&name), &archive).map_err(|e| e.to_string())?;
            let archive3 = fmu_archive_for(Standard::Fmi3, model, &entries3)?;
            std::fs::write(dist3.join(&name), &archive3).map_err(|e| e.to_string())?;
            tables.push_str(&format!(
                "### {}\n\n{}\n",
                model.model_identifier, model.variables_markdown
            ));
            println!(
                "dist/{name:<28} {:>8} bytes  GUID {}",
                archive.len(),
                model.guid
            );
            println!(
                "dist/{FMI3_DIR}/{name:<24} {:>8} bytes  instantiationToken {}",
                archive3.len(),
                model.instantiation_token
            );
        }
    }
    std::fs::write(dist.join("VARIABLES.md"), tables).map_err(|e| e.to_string())?;
    Ok(())
}

/// A foreign platform set up as the shipped build had it, with its runner prepared.
struct Foreign {
    root: PathBuf,
    platform: &'static Platform,
    tools: packaging::platforms::Toolchain,
    /// The runner's command line before the program (empty for the host).
    runner: Vec<&'static str>,
}

fn foreign(name: &str) -> Result<Foreign, String> {
    let root = workspace_root();
    let platform: &'static Platform = PLATFORMS
        .iter()
        .find(|p| p.name == name)
        .ok_or_else(|| format!("unknown platform {name}"))?;
    let tools = toolchain(platform, &root)?;
    // The same embedded GUIDs and tokens as the shipped build of the last packaging run, so
    // that a test build for this target reuses the libraries packaging built instead of
    // recompiling fmi-cs and every FMU crate (the embedded text is part of fmi-cs's build).
    let describe_dir = root.join("target").join("describe");
    if let Ok(described) = describe_all(&describe_dir) {
        embed_tokens_in_cargo_builds(&described);
    }
    let mut runner = Vec::new();
    if platform.runner == Runner::Wine || platform.runner == Runner::Qemu {
        let compiler = tools
            .linker
            .as_ref()
            .expect("cross platforms have a compiler");
        packaging::runners::prepare_runner(&root, platform, compiler)?;
        runner = packaging::runners::runner_prefix(platform)?;
    }
    Ok(Foreign {
        root,
        platform,
        tools,
        runner,
    })
}

impl Foreign {
    /// `cargo <subcommand> --release --target <target>` of each of the platform's targets.
    fn cargo(&self, subcommand: &str) -> Result<Vec<std::process::Command>, String> {
        let target_dir = self.root.join("target/cross");
        let mut commands = Vec::new();
        for (target, std) in self.platform.rust_targets.iter().zip(&self.tools.std) {
            let mut cmd = packaging::platforms::cross_cargo(
                self.platform,
                &self.tools,
                target,
                std,
                subcommand,
                &self.root,
                &target_dir,
            )?;
            if !self.runner.is_empty() {
                let key = target.to_ascii_uppercase().replace('-', "_");
                cmd.env(format!("CARGO_TARGET_{key}_RUNNER"), self.runner.join(" "))
                    .envs(packaging::runners::runner_env(&self.root, self.platform));
            }
            commands.push(cmd);
        }
        Ok(commands)
    }
}

/// `packaging cargo <platform> <subcommand> [args]`, for the tests of foreign binaries.
fn cross_cargo_command(args: &[String]) -> Result<(), String> {
    let [platform, subcommand, rest @ ..] = args else {
        return Err("usage: packaging cargo <platform> <subcommand> [args]".into());
    };
    let foreign = foreign(platform)?;
    for (mut cmd, target) in foreign
        .cargo(subcommand)?
        .into_iter()
        .zip(foreign.platform.rust_targets)
    {
        let status = cmd.args(rest).status().map_err(|e| e.to_string())?;
        if !status.success() {
            return Err(format!(
                "cargo {subcommand} --target {target} failed ({status})"
            ));
        }
    }
    Ok(())
}

/// `packaging conformance <platform> <crate>...`: each crate's `tests/conformance.rs` built
/// for the platform, then all of them run at once under its runner.
///
/// The test programs are compiled with `-C opt-level=0`, given to the test program's own
/// unit only (`cargo rustc`): they drive the shipped libraries through their C ABI, and
/// their own code (the suite, the variable table, forged FMU states) is not what is
/// tested; Rust's floating point is the same at every optimization level (no fast-math).
/// The libraries they link (the FMU crates, fmi-cs, std) are the shipped build's, reused;
/// only the link of each program changes, and under `--release` (thin LTO) that link
/// re-optimized all of them: 40-78 s of compiling per crate, now 8-13 s (aarch64-linux,
/// same run time under qemu). Run side by side, since each runner process uses one core
/// and the plants' suite alone takes most of the time under qemu.
fn conformance_command(args: &[String]) -> Result<(), String> {
    let [platform, crates @ ..] = args else {
        return Err("usage: packaging conformance <platform> <crate>...".into());
    };
    let foreign = foreign(platform)?;
    let mut programs = Vec::new();
    for krate in crates {
        let started = std::time::Instant::now();
        for mut cmd in foreign.cargo("rustc")? {
            let out = cmd
                .args(["-p", krate, "--test", "conformance"])
                .args(["--message-format=json-render-diagnostics", "--"])
                .arg("-Copt-level=0")
                .stderr(std::process::Stdio::inherit())
                .output()
                .map_err(|e| format!("cannot run cargo: {e}"))?;
            if !out.status.success() {
                return Err(format!(
                    "cargo rustc -p {krate} --test conformance failed ({})",
                    out.status
                ));
            }
            let program = test_program(&out.stdout)
                .ok_or_else(|| format!("cargo built no conformance program for {krate}"))?;
            programs.push((krate.as_str(), program));
        }
        println!(
            "conformance suite of {krate} for {platform}: built in {:.0} s",
            started.elapsed().as_secs_f64()
        );
    }
    let started = std::time::Instant::now();
    let runs: Vec<_> = programs
        .iter()
        .map(|(krate, program)| {
            let mut cmd = if foreign.runner.is_empty() {
                std::process::Command::new(program)
            } else {
                packaging::runners::foreign_command(&foreign.root, foreign.platform, program)?
            };
            let child = cmd
                .stdout(std::process::Stdio::piped())
                .stderr(std::process::Stdio::piped())
                .spawn()
                .map_err(|e| format!("cannot run {}: {e}", program.display()))?;
            Ok((*krate, child))
        })
        .collect::<Result<_, String>>()?;
    let mut failed = Vec::new();
    for (krate, child) in runs {
        let out = child.wait_with_output().map_err(|e| e.to_string())?;
        // one program's whole output at a time, not interleaved with the others'
        print!("{}", String::from_utf8_lossy(&out.stdout));
        eprint!("{}", String::from_utf8_lossy(&out.stderr));
        if !out.status.success() {
            failed.push(format!("{krate} ({})", out.status));
        }
    }
    if !failed.is_empty() {
        return Err(format!(
            "conformance suite failed on the {platform} binaries: {}",
            failed.join(", ")
        ));
    }
    println!(
        "conformance suites of {} on the {platform} binaries: passed in {:.0} s",
        crates.join(", "),
        started.elapsed().as_secs_f64()
    );
    Ok(())
}

/// The test program cargo reported building, from its `--message-format=json` lines.
fn test_program(cargo_json: &[u8]) -> Option<PathBuf> {
    String::from_utf8_lossy(cargo_json)
        .lines()
        .filter_map(|line| serde_json::from_str::<serde_json::Value>(line).ok())
        .filter(|m| m["reason"] == "compiler-artifact" && m["target"]["name"] == "conformance")
        .find_map(|m| m["executable"].as_str().map(PathBuf::from))
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let command = match args.first().map(String::as_str) {
        Some("cargo") => Some(cross_cargo_command as fn(&[String]) -> Result<(), String>),
        Some("conformance") => Some(conformance_command as fn(&[String]) -> Result<(), String>),
        _ => None,
    };
    if let Some(command) = command {
        return match command(&args[1..]) {
            Ok(()) => ExitCode::SUCCESS,
            Err(e) => {
                eprintln!("packaging {}: {e}", args[0]);
                ExitCode::FAILURE
            }
        };
    }
    let mut dist = workspace_root().join("dist");
    let mut all_required = false;
    for arg in std::env::args().skip(1) {
        if arg == "--all-platforms" {
            all_required = true;
        } else {
            dist = arg.into();
        }
    }
    match run(&dist, all_required) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("packaging failed: {e}");
            ExitCode::FAILURE
        }
    }
}
