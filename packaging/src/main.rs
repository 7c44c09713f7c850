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

/// `packaging cargo <platform> <subcommand> [args]`, for the tests of foreign binaries.
fn cross_cargo_command(args: &[String]) -> Result<(), String> {
    let root = workspace_root();
    let [platform, subcommand, rest @ ..] = args else {
        return Err("usage: packaging cargo <platform> <subcommand> [args]".into());
    };
    let platform = PLATFORMS
        .iter()
        .find(|p| p.name == platform)
        .ok_or_else(|| format!("unknown platform {platform}"))?;
    let tools = toolchain(platform, &root)?;
    let target_dir = root.join("target/cross");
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
    for (target, std) in platform.rust_targets.iter().zip(&tools.std) {
        let mut cmd = packaging::platforms::cross_cargo(
            platform,
            &tools,
            target,
            std,
            subcommand,
            &root,
            &target_dir,
        )?;
        if !runner.is_empty() {
            let key = target.to_ascii_uppercase().replace('-', "_");
            cmd.env(format!("CARGO_TARGET_{key}_RUNNER"), runner.join(" "))
                .envs(packaging::runners::runner_env(&root, platform));
        }
        let status = cmd.args(rest).status().map_err(|e| e.to_string())?;
        if !status.success() {
            return Err(format!(
                "cargo {subcommand} --target {target} failed ({status})"
            ));
        }
    }
    Ok(())
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.first().map(String::as_str) == Some("cargo") {
        return match cross_cargo_command(&args[1..]) {
            Ok(()) => ExitCode::SUCCESS,
            Err(e) => {
                eprintln!("packaging cargo: {e}");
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
