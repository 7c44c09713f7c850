//! What a loader sees in a shipped binary (ELF, PE or Mach-O, universal Mach-O included),
//! read with the `object` crate: the functions it exports, the libraries it needs and the
//! oldest OS it declares it runs on.

use object::read::macho::{FatArch, MachOFatFile32, MachOFatFile64};
use object::{FileKind, Object};
use std::path::Path;

/// One architecture slice of a binary.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SliceReport {
    pub architecture: String,
    /// Exported function names (Mach-O's leading underscore removed).
    pub exports: Vec<String>,
    /// Shared libraries / DLLs the slice needs, as the loader will look them up.
    pub libraries: Vec<String>,
    /// Oldest OS the binary declares: the newest GLIBC symbol version it needs (ELF), the
    /// PE optional header's OS and subsystem versions, or Mach-O's minimum macOS.
    pub minimum_os: String,
}

/// Every slice of the binary at `path` (one, except for a universal Mach-O).
pub fn inspect(path: &Path) -> Result<Vec<SliceReport>, String> {
    let data = std::fs::read(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let err = |e: object::Error| format!("{}: {e}", path.display());
    let kind = FileKind::parse(&*data).map_err(err)?;
    let slices: Vec<&[u8]> = match kind {
        FileKind::MachOFat32 => MachOFatFile32::parse(&*data)
            .map_err(err)?
            .arches()
            .iter()
            .map(|a| a.data(&*data))
            .collect::<Result<_, _>>()
            .map_err(err)?,
        FileKind::MachOFat64 => MachOFatFile64::parse(&*data)
            .map_err(err)?
            .arches()
            .iter()
            .map(|a| a.data(&*data))
            .collect::<Result<_, _>>()
            .map_err(err)?,
        _ => vec![&data[..]],
    };
    slices
        .into_iter()
        .map(|slice| inspect_slice(slice).map_err(|e| format!("{}: {e}", path.display())))
        .collect()
}

fn inspect_slice(data: &[u8]) -> Result<SliceReport, String> {
    let file = object::File::parse(data).map_err(|e| e.to_string())?;
    let mut exports: Vec<String> = file
        .exports()
        .map_err(|e| e.to_string())?
        .iter()
        .map(|e| String::from_utf8_lossy(e.name()).into_owned())
        .map(|n| match file.format() {
            object::BinaryFormat::MachO => n.strip_prefix('_').map(str::to_string).unwrap_or(n),
            _ => n,
        })
        .collect();
    exports.sort();
    let (libraries, minimum_os) = match &file {
        object::File::Elf64(elf) => elf_needs(elf, data)?,
        object::File::Pe64(pe) => pe_needs(pe)?,
        object::File::MachO64(macho) => macho_needs(macho)?,
        _ => return Err(format!("unexpected binary format {:?}", file.format())),
    };
    Ok(SliceReport {
        architecture: format!("{:?}", file.architecture()),
        exports,
        libraries,
        minimum_os,
    })
}

fn elf_needs(
    elf: &object::read::elf::ElfFile64<'_, object::Endianness>,
    data: &[u8],
) -> Result<(Vec<String>, String), String> {
    use object::read::elf::{Dyn, FileHeader};
    let endian = elf.endian();
    let sections = elf
        .elf_header()
        .sections(endian, data)
        .map_err(|e| e.to_string())?;
    let mut needed = Vec::new();
    if let Some((dynamic, index)) = sections.dynamic(endian, data).map_err(|e| e.to_string())? {
        let strings = sections
            .strings(endian, data, index)
            .map_err(|e| e.to_string())?;
        for entry in dynamic {
            if entry.d_tag(endian) as u32 == object::elf::DT_NEEDED {
                let name = entry.string(endian, strings).map_err(|e| e.to_string())?;
                needed.push(String::from_utf8_lossy(name).into_owned());
            }
        }
    }
    // The loader refuses a library whose symbol versions the C library lacks, so the newest
    // GLIBC_x.y version needed is the oldest glibc the binary runs on.
    let mut newest: Option<(Vec<u32>, String)> = None;
    if let Some((mut needs, link)) = sections
        .gnu_verneed(endian, data)
        .map_err(|e| e.to_string())?
    {
        let strings = sections
            .strings(endian, data, link)
            .map_err(|e| e.to_string())?;
        while let Some((_, mut aux)) = needs.next().map_err(|e| e.to_string())? {
            while let Some(version) = aux.next().map_err(|e| e.to_string())? {
                let name = version.name(endian, strings).map_err(|e| e.to_string())?;
                let name = String::from_utf8_lossy(name).into_owned();
                if let Some(number) = name.strip_prefix("GLIBC_") {
                    let key: Vec<u32> = number.split('.').filter_map(|p| p.parse().ok()).collect();
                    if newest.as_ref().is_none_or(|(k, _)| key > *k) {
                        newest = Some((key, name.clone()));
                    }
                }
            }
        }
    }
    let minimum = newest
        .map(|(_, n)| format!("glibc {}", n.trim_start_matches("GLIBC_")))
        .unwrap_or_else(|| "no glibc symbol versions".into());
    Ok((needed, minimum))
}

fn pe_needs(pe: &object::read::pe::PeFile64<'_>) -> Result<(Vec<String>, String), String> {
    use object::read::pe::{ImageNtHeaders, ImageOptionalHeader};
    let mut libraries: Vec<String> = pe
        .imports()
        .map_err(|e| e.to_string())?
        .iter()
        .map(|i| String::from_utf8_lossy(i.library()).into_owned())
        .collect();
    libraries.sort();
    libraries.dedup();
    let header = pe.nt_headers().optional_header();
    let minimum = format!(
        "Windows NT {}.{} (subsystem {}.{})",
        header.major_operating_system_version(),
        header.minor_operating_system_version(),
        header.major_subsystem_version(),
        header.minor_subsystem_version()
    );
    Ok((libraries, minimum))
}

fn macho_needs(
    macho: &object::read::macho::MachOFile64<'_, object::Endianness>,
) -> Result<(Vec<String>, String), String> {
    let endian = macho.endian();
    let mut libraries = Vec::new();
    let mut minimum = None;
    let mut commands = macho.macho_load_commands().map_err(|e| e.to_string())?;
    while let Some(command) = commands.next().map_err(|e| e.to_string())? {
        if let Some(dylib) = command.dylib().map_err(|e| e.to_string())? {
            // LC_ID_DYLIB names the library itself; only the others are dependencies.
            if command.cmd() != object::macho::LC_ID_DYLIB {
                let name = command
                    .string(endian, dylib.dylib.name)
                    .map_err(|e| e.to_string())?;
                libraries.push(String::from_utf8_lossy(name).into_owned());
            }
        }
        if let Some(build) = command.build_version().map_err(|e| e.to_string())? {
            minimum = Some(format!("macOS {}", nibbles(build.minos.get(endian))));
        }
        if let object::read::macho::LoadCommandVariant::VersionMin(old) =
            command.variant().map_err(|e| e.to_string())?
        {
            minimum = Some(format!("macOS {}", nibbles(old.version.get(endian))));
        }
    }
    Ok((
        libraries,
        minimum.unwrap_or_else(|| "no minimum macOS version recorded".into()),
    ))
}

/// Mach-O versions are X.Y.Z in nibbles xxxx.yy.zz.
fn nibbles(v: u32) -> String {
    format!("{}.{}.{}", v >> 16, (v >> 8) & 0xff, v & 0xff)
}

/// `Err` naming what is wrong unless every slice exports exactly `expected` and needs only
/// libraries that `allowed_library` accepts.
pub fn check_slices(
    slices: &[SliceReport],
    expected_exports: &[&str],
    allowed_library: impl Fn(&str) -> bool,
) -> Result<(), String> {
    for slice in slices {
        let extra: Vec<_> = slice
            .exports
            .iter()
            .filter(|s| !expected_exports.contains(&s.as_str()))
            .collect();
        let missing: Vec<_> = expected_exports
            .iter()
            .filter(|s| !slice.exports.iter().any(|e| e == *s))
            .collect();
        if !extra.is_empty() || !missing.is_empty() {
            return Err(format!(
                "{}: exports beyond the expected {extra:?}, missing {missing:?}",
                slice.architecture
            ));
        }
        if let Some(bad) = slice.libraries.iter().find(|l| !allowed_library(l)) {
            return Err(format!(
                "{}: depends on {bad}, which is not a system library",
                slice.architecture
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn macho_versions_are_nibbles() {
        assert_eq!(nibbles(0x000a_0c00), "10.12.0");
        assert_eq!(nibbles(0x000b_0000), "11.0.0");
    }

    #[test]
    fn a_slice_with_an_extra_export_or_library_is_refused() {
        let slice = SliceReport {
            architecture: "X86_64".into(),
            exports: vec!["a".into(), "b".into()],
            libraries: vec!["KERNEL32.dll".into()],
            minimum_os: String::new(),
        };
        let system = |l: &str| l == "KERNEL32.dll";
        assert!(check_slices(std::slice::from_ref(&slice), &["a", "b"], system).is_ok());
        assert!(check_slices(std::slice::from_ref(&slice), &["a"], system).is_err());
        assert!(check_slices(std::slice::from_ref(&slice), &["a", "b", "c"], system).is_err());
        assert!(check_slices(std::slice::from_ref(&slice), &["a", "b"], |_| false).is_err());
    }
}
