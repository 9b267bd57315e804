//! Finding and starting ONNX Runtime. The library comes from the `onnxruntime` wheel that
//! `tools/python-env.sh` installs into `.venv` (ARCHITECTURE: the build cannot download
//! binaries); `ORT_DYLIB_PATH` overrides it. ONNX Runtime allows one environment per process, so
//! it is created once and shared.

use crate::error::{Error, Result};
use ort::environment::Environment;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// The environment variable that names the library explicitly.
pub const DYLIB_ENV: &str = "ORT_DYLIB_PATH";

/// The process's ONNX Runtime environment, loading the library on first use.
pub fn environment() -> Result<&'static Environment> {
    static ENV: OnceLock<std::result::Result<Environment, String>> = OnceLock::new();
    let env = ENV.get_or_init(|| {
        let lib = locate().map_err(|e| e.to_string())?;
        ort::init_from(&lib)
            .map_err(|e| format!("{}: {e}", lib.display()))?
            .with_name("fonav")
            .with_telemetry(false)
            .build()
            .map_err(|e| format!("{}: {e}", lib.display()))
    });
    env.as_ref()
        .map_err(|message| Error::Runtime(message.clone()))
}

/// The library to load: `ORT_DYLIB_PATH` if set, else the newest `libonnxruntime.so*` of the
/// first `.venv` found walking up from the working directory, then from the executable, then
/// from this crate's source directory (a development checkout).
pub fn locate() -> Result<PathBuf> {
    if let Some(p) = std::env::var_os(DYLIB_ENV) {
        let p = PathBuf::from(p);
        return if p.is_file() {
            Ok(p)
        } else {
            Err(Error::RuntimeMissing {
                looked_in: format!("{DYLIB_ENV}={}", p.display()),
            })
        };
    }
    let starts: Vec<PathBuf> = [
        std::env::current_dir().ok(),
        std::env::current_exe().ok(),
        Some(PathBuf::from(env!("CARGO_MANIFEST_DIR"))),
    ]
    .into_iter()
    .flatten()
    .collect();
    for start in &starts {
        for dir in start.ancestors() {
            if let Some(lib) = in_venv(&dir.join(".venv")) {
                return Ok(lib);
            }
        }
    }
    Err(Error::RuntimeMissing {
        looked_in: format!(
            "{DYLIB_ENV} (unset) and .venv/lib/python3*/site-packages/onnxruntime/capi above {}",
            starts
                .iter()
                .map(|p| p.display().to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ),
    })
}

fn in_venv(venv: &Path) -> Option<PathBuf> {
    let lib = std::fs::read_dir(venv.join("lib")).ok()?;
    let mut found: Vec<PathBuf> = lib
        .flatten()
        .filter(|e| e.file_name().to_string_lossy().starts_with("python3"))
        .filter_map(|e| std::fs::read_dir(e.path().join("site-packages/onnxruntime/capi")).ok())
        .flat_map(|d| d.flatten().map(|e| e.path()))
        .filter(|p| {
            p.file_name()
                .is_some_and(|n| n.to_string_lossy().starts_with("libonnxruntime.so"))
        })
        .collect();
    // `libonnxruntime.so.1.31.1` beats a bare `.so` link if both exist.
    found.sort();
    found.pop()
}
