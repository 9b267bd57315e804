//! The metadata JSON beside every shipped model (`<model>.json`): reading it, and the error that
//! names a field that does not match, shared by the U-Net, WTA and SGAN readers.

use crate::error::{Error, Result};
use serde::de::DeserializeOwned;
use std::path::{Path, PathBuf};

/// `<model>.json` beside `onnx`, parsed, with its path for later errors.
pub(crate) fn read<T: DeserializeOwned>(onnx: &Path) -> Result<(PathBuf, T)> {
    let path = onnx.with_extension("json");
    let text = std::fs::read_to_string(&path).map_err(|e| Error::Read {
        path: path.clone(),
        message: format!("cannot read the model's metadata: {e}"),
    })?;
    let meta = serde_json::from_str(&text).map_err(|e| Error::Read {
        path: path.clone(),
        message: format!("bad model metadata: {e}"),
    })?;
    Ok((path, meta))
}

/// The error for `field` of the metadata at `path`: its value and what was expected.
pub(crate) fn mismatch(path: &Path, field: &'static str, found: String, expected: String) -> Error {
    Error::Mismatch {
        path: path.to_path_buf(),
        field,
        found,
        expected,
    }
}

/// Fails unless the metadata's `schema` is `want`, the one this build reads.
pub(crate) fn check_schema(path: &Path, found: &str, want: &str) -> Result<()> {
    if found == want {
        Ok(())
    } else {
        Err(mismatch(
            path,
            "schema",
            found.to_string(),
            format!("this build reads `{want}`"),
        ))
    }
}
