//! Cache of identified RM parameters for user datasets: a dataset is identified once and
//! the parameter file reused, keyed by a hash of the dataset's content, the identification
//! options and [`IDENTIFICATION_REVISION`].
//!
//! Directory: `$AERODECK_CACHE_DIR`, else `$XDG_CACHE_HOME/aerodeck/rm`, else
//! `$HOME/.cache/aerodeck/rm`; with none of them set there is no cache. Files are
//! `<dataset name>-<16 hex digits>.toml`, ordinary parameter files (`aero.rm.parameters`).

use super::from_dataset::identify_dataset;
use super::identify::{FitOptions, IdentifyError};
use super::RmParameters;
use crate::dataset::Dataset;
use std::path::{Path, PathBuf};

/// Revision of the identification algorithm: part of the key, so parameters identified by
/// an older algorithm (other bounds, other constraints) are not reused.
pub const IDENTIFICATION_REVISION: u32 = 2;

/// Whether the parameters came from the cache.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CacheOutcome {
    Hit,
    /// Identified now and stored.
    Stored,
    /// Identified now; there is no cache directory or the file could not be written.
    NotCached,
}

/// The cache directory (see the module documentation), None when none is configured.
pub fn default_dir() -> Option<PathBuf> {
    let var = |k: &str| {
        std::env::var_os(k)
            .filter(|v| !v.is_empty())
            .map(PathBuf::from)
    };
    var("AERODECK_CACHE_DIR")
        .or_else(|| var("XDG_CACHE_HOME").map(|d| d.join("aerodeck").join("rm")))
        .or_else(|| var("HOME").map(|d| d.join(".cache").join("aerodeck").join("rm")))
}

/// 64-bit FNV-1a of `bytes` (stable across platforms and compiler versions, unlike std's
/// hasher).
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ u64::from(*b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

/// The cache key of `ds` identified with `options`: a hash of the dataset's TOML, the
/// options and the revision.
pub fn key(ds: &Dataset, options: &FitOptions) -> String {
    let text = toml::to_string(ds).unwrap_or_else(|_| format!("{ds:?}"));
    let material = format!("{IDENTIFICATION_REVISION}\n{options:?}\n{text}");
    format!("{:016x}", fnv1a(material.as_bytes()))
}

/// The cache file of `ds` with `options` in `dir`.
pub fn path_in(dir: &Path, ds: &Dataset, options: &FitOptions) -> PathBuf {
    let name: String = ds
        .name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' {
                c
            } else {
                '_'
            }
        })
        .collect();
    dir.join(format!("{name}-{}.toml", key(ds, options)))
}

/// The identified parameters of `ds`: from the cache in `dir` if there, else identified
/// (calling `done(k, n)` per term) and stored there. An unreadable cache file is identified
/// again and overwritten.
pub fn identify_cached_in(
    dir: Option<&Path>,
    ds: &Dataset,
    options: &FitOptions,
    done: &mut dyn FnMut(usize, usize),
) -> Result<(RmParameters, CacheOutcome), IdentifyError> {
    let path = dir.map(|d| path_in(d, ds, options));
    if let Some(p) = path.as_deref().filter(|p| p.is_file()) {
        if let Ok(params) = RmParameters::load(p) {
            return Ok((params, CacheOutcome::Hit));
        }
    }
    let (params, _, _) = identify_dataset(ds, options, done)?;
    let outcome = match path.as_deref().map(|p| store(p, &params)) {
        Some(Ok(())) => CacheOutcome::Stored,
        _ => CacheOutcome::NotCached,
    };
    Ok((params, outcome))
}

/// Write `params` to `path` through a temporary file and a rename, so that a concurrent
/// reader never sees half a file.
fn store(path: &Path, params: &RmParameters) -> Result<(), String> {
    let dir = path.parent().ok_or("no parent directory")?;
    std::fs::create_dir_all(dir).map_err(|e| e.to_string())?;
    let tmp = path.with_extension(format!("tmp{}", std::process::id()));
    params.save(&tmp).map_err(|e| e.to_string())?;
    std::fs::rename(&tmp, path).map_err(|e| e.to_string())
}
