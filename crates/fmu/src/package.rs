//! The FMU archive: modelDescription.xml, the shared library under `binaries/<platform>/`, the
//! parameter set under `resources/`, written as a zip (deflate) by hand: the format needs a
//! local header per file and a central directory, which is less code than a dependency.

use std::io::Write;
use std::path::{Path, PathBuf};

use hydropos_core::model::Params;

use crate::description::{model_description, MODEL_IDENTIFIER};

/// The parameter set's file in the FMU's `resources/` (the parameters' start values; the
/// library reads it at instantiation).
pub const PARAMS_RESOURCE: &str = "params.toml";

/// The FMI platform tuple of this build (FMI 3.0, section 2.5.1.4), e.g. `x86_64-linux`.
pub fn platform() -> String {
    // Rust's names of the architectures are FMI's (x86_64, aarch64, x86)
    let arch = std::env::consts::ARCH;
    let os = match std::env::consts::OS {
        "macos" => "darwin",
        other => other,
    };
    format!("{arch}-{os}")
}

/// The shared library's file name on this platform (`libhydropos_fmu.so` as cargo names it).
pub fn built_library_name() -> String {
    format!(
        "{}hydropos_fmu{}",
        std::env::consts::DLL_PREFIX,
        std::env::consts::DLL_SUFFIX
    )
}

/// Where the FMU's shared library is found: `$HYDROPOS_FMU_LIB`, else beside the running
/// executable (where `cargo build -p hydropos-fmu` puts it) or in its `deps/` folder (where
/// cargo puts it when it is built as a dependency of the command line), the newer of the two.
pub fn find_library() -> Result<PathBuf, String> {
    if let Some(p) = std::env::var_os("HYDROPOS_FMU_LIB") {
        let p = PathBuf::from(p);
        return if p.is_file() {
            Ok(p)
        } else {
            Err(format!(
                "HYDROPOS_FMU_LIB = `{}` is not a file: it must name the FMU's shared library ({})",
                p.display(),
                built_library_name()
            ))
        };
    }
    let exe =
        std::env::current_exe().map_err(|e| format!("cannot find the running program: {e}"))?;
    let dir = exe.parent().unwrap_or(Path::new("."));
    let mut tried = Vec::new();
    let mut found: Option<(std::time::SystemTime, PathBuf)> = None;
    // a test binary runs from deps/, the command line from the profile's folder; where both
    // hold one, the newer is this build's (the other is left from an earlier build)
    for d in [dir.to_path_buf(), dir.join("deps"), dir.join("..")] {
        let p = d.join(built_library_name());
        if let Ok(m) = p.metadata().and_then(|m| m.modified()) {
            if found.as_ref().is_none_or(|(t, _)| m > *t) {
                found = Some((m, p.clone()));
            }
        }
        tried.push(p.display().to_string());
    }
    if let Some((_, p)) = found {
        return Ok(p);
    }
    Err(format!(
        "the FMU's shared library {} was not found (looked for {}): build it with `cargo build -p \
         hydropos-fmu` (with --release for a release build of hydropos), or name it with \
         HYDROPOS_FMU_LIB",
        built_library_name(),
        tried.join(", ")
    ))
}

/// The files of the FMU, by their names in the archive.
pub fn files(params: &Params, library: &[u8]) -> Vec<(String, Vec<u8>)> {
    vec![
        (
            "modelDescription.xml".into(),
            model_description(params).into_bytes(),
        ),
        (
            format!(
                "binaries/{}/{MODEL_IDENTIFIER}{}",
                platform(),
                std::env::consts::DLL_SUFFIX
            ),
            library.to_vec(),
        ),
        (
            format!("resources/{PARAMS_RESOURCE}"),
            params.to_toml().into_bytes(),
        ),
    ]
}

/// Writes a zip archive of `files` (deflate) to `w`.
pub fn write_zip(w: &mut dyn Write, files: &[(String, Vec<u8>)]) -> std::io::Result<()> {
    let mut offset: u64 = 0;
    let mut central = Vec::new();
    let too_big =
        || std::io::Error::other("a file of the FMU is over 4 GiB (zip64 is not written)");
    for (name, data) in files {
        let mut enc =
            flate2::write::DeflateEncoder::new(Vec::new(), flate2::Compression::default());
        enc.write_all(data)?;
        let packed = enc.finish()?;
        let crc = crc32fast::hash(data);
        let (csize, usize_) = (
            u32::try_from(packed.len()).map_err(|_| too_big())?,
            u32::try_from(data.len()).map_err(|_| too_big())?,
        );
        let off = u32::try_from(offset).map_err(|_| too_big())?;
        let n = u16::try_from(name.len()).map_err(|_| too_big())?;
        // a fixed date: the same inputs give the same archive (1980-01-01 00:00)
        let (time, date) = (0u16, (1u16 << 5) | 1);
        let mut local = Vec::new();
        local.extend(0x0403_4b50u32.to_le_bytes());
        local.extend(20u16.to_le_bytes()); // version needed
        local.extend(0u16.to_le_bytes()); // flags
        local.extend(8u16.to_le_bytes()); // deflate
        local.extend(time.to_le_bytes());
        local.extend(date.to_le_bytes());
        local.extend(crc.to_le_bytes());
        local.extend(csize.to_le_bytes());
        local.extend(usize_.to_le_bytes());
        local.extend(n.to_le_bytes());
        local.extend(0u16.to_le_bytes()); // extra
        local.extend(name.as_bytes());
        w.write_all(&local)?;
        w.write_all(&packed)?;
        offset += (local.len() + packed.len()) as u64;
        central.extend(0x0201_4b50u32.to_le_bytes());
        central.extend((0x0300u16 | 20).to_le_bytes()); // made by: unix, 2.0
        central.extend(20u16.to_le_bytes());
        central.extend(0u16.to_le_bytes());
        central.extend(8u16.to_le_bytes());
        central.extend(time.to_le_bytes());
        central.extend(date.to_le_bytes());
        central.extend(crc.to_le_bytes());
        central.extend(csize.to_le_bytes());
        central.extend(usize_.to_le_bytes());
        central.extend(n.to_le_bytes());
        central.extend(0u16.to_le_bytes()); // extra
        central.extend(0u16.to_le_bytes()); // comment
        central.extend(0u16.to_le_bytes()); // disk
        central.extend(0u16.to_le_bytes()); // internal attributes
        central.extend((0o100644u32 << 16).to_le_bytes()); // external: a regular file, rw-r--r--
        central.extend(off.to_le_bytes());
        central.extend(name.as_bytes());
    }
    let count = u16::try_from(files.len()).map_err(|_| too_big())?;
    let cd_size = u32::try_from(central.len()).map_err(|_| too_big())?;
    let cd_off = u32::try_from(offset).map_err(|_| too_big())?;
    w.write_all(&central)?;
    let mut end = Vec::new();
    end.extend(0x0605_4b50u32.to_le_bytes());
    end.extend(0u16.to_le_bytes());
    end.extend(0u16.to_le_bytes());
    end.extend(count.to_le_bytes());
    end.extend(count.to_le_bytes());
    end.extend(cd_size.to_le_bytes());
    end.extend(cd_off.to_le_bytes());
    end.extend(0u16.to_le_bytes());
    w.write_all(&end)
}
