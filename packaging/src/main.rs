//! `cargo run --release -p packaging`: build every FMU library and write `dist/*.fmu`.

use packaging::*;
use std::path::Path;
use std::process::ExitCode;

fn run(dist: &Path) -> Result<(), String> {
    let root = workspace_root();
    let shipped_dir = root.join("target");
    let describe_dir = root.join("target").join("describe");
    eprintln!("building FMU libraries (describe build, then shipped build)...");
    cargo_build(FMU_CRATES, true, &describe_dir)?;
    cargo_build(FMU_CRATES, false, &shipped_dir)?;

    std::fs::create_dir_all(dist).map_err(|e| format!("{}: {e}", dist.display()))?;
    let dist3 = dist.join(FMI3_DIR);
    std::fs::create_dir_all(&dist3).map_err(|e| format!("{}: {e}", dist3.display()))?;
    let expected = expected_exports();
    let mut tables = String::new();
    for krate in FMU_CRATES {
        let lib = library_file_name(krate);
        let models = describe_library(&describe_dir.join("release").join(&lib))?;
        if models.is_empty() {
            eprintln!("  {krate}: carries no model yet, skipped");
            continue;
        }
        let shipped = shipped_dir.join("release").join(&lib);
        let report = elf_report(&shipped)?;
        let extra: Vec<_> = report
            .exported_functions
            .iter()
            .filter(|s| !expected.contains(&s.as_str()))
            .collect();
        let missing: Vec<_> = expected
            .iter()
            .filter(|s| !report.exported_functions.iter().any(|e| e == *s))
            .collect();
        if !extra.is_empty() || !missing.is_empty() {
            return Err(format!(
                "{lib}: exports beyond FMI {extra:?}, missing {missing:?}"
            ));
        }
        if let Some(bad) = report
            .needed
            .iter()
            .find(|n| !ALLOWED_NEEDED.contains(&n.as_str()))
        {
            return Err(format!(
                "{lib}: depends on {bad}, which is not the C runtime"
            ));
        }
        let binary = std::fs::read(&shipped).map_err(|e| e.to_string())?;
        for model in &models {
            check_binary_accepts(&shipped, model)?;
            check_binary_accepts3(&shipped, model)?;
            let archive = fmu_archive_for(Standard::Fmi2, model, &binary)?;
            let name = format!("{}.fmu", model.model_identifier);
            std::fs::write(dist.join(&name), &archive).map_err(|e| e.to_string())?;
            let archive3 = fmu_archive_for(Standard::Fmi3, model, &binary)?;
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

fn main() -> ExitCode {
    let dist = std::env::args()
        .nth(1)
        .map(Into::into)
        .unwrap_or_else(|| workspace_root().join("dist"));
    match run(&dist) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("packaging failed: {e}");
            ExitCode::FAILURE
        }
    }
}
