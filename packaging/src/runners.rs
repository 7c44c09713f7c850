//! Running a binary of another platform on this machine: Wine for Windows, qemu-user for
//! aarch64 Linux. Packaging uses it for the identity check (FMI 2.0 GUID, FMI 3.0
//! instantiation token) of binaries it cannot load itself;
//! the tests use the same environment (see `scripts/cross-env.sh`).

use crate::platforms::{Platform, Runner};
use std::path::{Path, PathBuf};
use std::process::Command;

/// Sources compiled for the foreign platform: the instantiation check and the Wine 8 shim.
fn source(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("runners")
        .join(name)
}

/// Where the foreign helper programs are built (outside `dist/`: they never ship).
pub fn tools_dir(root: &Path, platform: &Platform) -> PathBuf {
    root.join("target/cross/runners").join(platform.name)
}

fn compile(compiler: &str, args: &[&str], out: &Path, source: &Path) -> Result<(), String> {
    let status = Command::new(compiler)
        .args(["-O2", "-o"])
        .arg(out)
        .arg(source)
        .args(args)
        .status()
        .map_err(|e| format!("cannot run {compiler}: {e}"))?;
    if status.success() {
        Ok(())
    } else {
        Err(format!(
            "{compiler} failed on {} ({status})",
            source.display()
        ))
    }
}

/// The program that runs `platform`'s binaries here, if one is installed.
pub fn runner_program(platform: &Platform) -> Result<&'static str, String> {
    let (program, package) = match platform.runner {
        Runner::Wine => ("wine", "wine"),
        Runner::Qemu => ("qemu-aarch64", "qemu-user"),
        Runner::Native | Runner::None => return Err("no runner needed".into()),
    };
    let found = std::env::var_os("PATH")
        .is_some_and(|p| std::env::split_paths(&p).any(|d| d.join(program).is_file()));
    if found {
        Ok(program)
    } else {
        Err(format!(
            "no {program} to run the instantiation check (apt-get install {package})"
        ))
    }
}

/// Environment of the platform's runner: a private Wine prefix with the ProcessPrng shim
/// on its DLL search path, quiet and without Mono/Gecko installers.
pub fn runner_env(root: &Path, platform: &Platform) -> Vec<(&'static str, String)> {
    match platform.runner {
        Runner::Wine => vec![
            (
                "WINEPREFIX",
                root.join("target/wine-prefix").display().to_string(),
            ),
            ("WINEDEBUG", "-all".into()),
            (
                "WINEDLLOVERRIDES",
                "mscoree,mshtml=;bcryptprimitives=n,b".into(),
            ),
            ("WINEPATH", windows_path(&tools_dir(root, platform))),
        ],
        _ => Vec::new(),
    }
}

/// The runner's command line before the program to run.
pub fn runner_prefix(platform: &Platform) -> Result<Vec<&'static str>, String> {
    let program = runner_program(platform)?;
    Ok(match platform.runner {
        Runner::Qemu => vec![program, "-L", "/usr/aarch64-linux-gnu"],
        _ => vec![program],
    })
}

/// How Wine names a Unix path (its `Z:` drive is `/`).
pub fn windows_path(path: &Path) -> String {
    format!("Z:{}", path.display()).replace('/', "\\")
}

/// A command that runs `exe` (built for `platform`) on this machine.
pub fn foreign_command(root: &Path, platform: &Platform, exe: &Path) -> Result<Command, String> {
    let prefix = runner_prefix(platform)?;
    let mut cmd = Command::new(prefix[0]);
    cmd.args(&prefix[1..])
        .envs(runner_env(root, platform))
        .arg(exe);
    Ok(cmd)
}

/// Compile the Wine shim (once per build; it is tiny) into the runner's DLL search path.
pub fn prepare_runner(root: &Path, platform: &Platform, compiler: &Path) -> Result<(), String> {
    let dir = tools_dir(root, platform);
    std::fs::create_dir_all(&dir).map_err(|e| e.to_string())?;
    if platform.runner == Runner::Wine {
        compile(
            &compiler.to_string_lossy(),
            &["-shared", "-ladvapi32", "-Wl,--no-insert-timestamp"],
            &dir.join("bcryptprimitives.dll"),
            &source("bcryptprimitives.c"),
        )?;
    }
    Ok(())
}

/// The library at `library` accepts every model it carries, run under the platform's
/// runner: `fmi2Instantiate` with each GUID and `fmi3InstantiateCoSimulation` with each
/// instantiation token. The helper programs are compiled first with the platform's C compiler.
pub fn foreign_instantiate_check(
    root: &Path,
    platform: &Platform,
    compiler: &Path,
    library: &Path,
    guids: &[&str],
    tokens: &[&str],
) -> Result<(), String> {
    let dir = tools_dir(root, platform);
    std::fs::create_dir_all(&dir).map_err(|e| e.to_string())?;
    let compiler = compiler.to_string_lossy();
    let exe = dir.join(if platform.runner == Runner::Wine {
        "instantiate_check.exe"
    } else {
        "instantiate_check"
    });
    let dl: &[&str] = if platform.runner == Runner::Wine {
        &[]
    } else {
        &["-ldl"]
    };
    compile(&compiler, dl, &exe, &source("instantiate_check.c"))?;
    prepare_runner(root, platform, Path::new(&*compiler))?;
    let library = match platform.runner {
        Runner::Wine => windows_path(library),
        _ => library.display().to_string(),
    };
    let identities = guids
        .iter()
        .map(|g| format!("fmi2:{g}"))
        .chain(tokens.iter().map(|t| format!("fmi3:{t}")));
    let output = foreign_command(root, platform, &exe)?
        .arg(&library)
        .args(identities)
        .output()
        .map_err(|e| e.to_string())?;
    if output.status.success() {
        Ok(())
    } else {
        Err(format!(
            "{}: instantiation check under {:?} failed ({}): {}",
            library,
            platform.runner,
            output.status,
            String::from_utf8_lossy(&output.stderr).trim()
        ))
    }
}
