//! Where an instance reads its files: the resource location URI and the configuration file
//! inside the FMU's resources folder.

use super::error::FmuError;
use crate::config::Config;
use crate::section::ModelError;
use std::path::{Path, PathBuf};

/// Local path of an FMU resource location URI: `file:///abs/path`, `file:/abs/path` or
/// `file://localhost/abs/path`, percent-encoded (RFC 3986).
pub fn resource_path(uri: &str) -> Result<PathBuf, FmuError> {
    let rest = uri
        .strip_prefix("file://localhost/")
        .or_else(|| uri.strip_prefix("file:///"))
        .or_else(|| uri.strip_prefix("file:/"))
        .ok_or_else(|| {
            FmuError::Instantiate(format!("resource location `{uri}` is not a file: URI"))
        })?;
    let bytes = rest.as_bytes();
    let mut out = vec![b'/'];
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' {
            let hex = bytes
                .get(i + 1..i + 3)
                .and_then(|h| std::str::from_utf8(h).ok())
                .and_then(|h| u8::from_str_radix(h, 16).ok());
            let byte = hex.ok_or_else(|| {
                FmuError::Instantiate(format!("bad percent-encoding in resource location `{uri}`"))
            })?;
            out.push(byte);
            i += 3;
        } else {
            out.push(bytes[i]);
            i += 1;
        }
    }
    let text = String::from_utf8(out)
        .map_err(|_| FmuError::Instantiate(format!("resource location `{uri}` is not UTF-8")))?;
    Ok(PathBuf::from(text))
}

/// `cfg` with `section.chord` made explicit (the dataset's chord when unset), so every
/// parameter has a value to show.
pub fn resolve_chord(mut cfg: Config) -> Result<Config, FmuError> {
    if cfg.section.chord.is_none() {
        cfg.section.chord = Some(
            crate::dataset::load(&cfg.aero.dataset)
                .map_err(ModelError::from)?
                .chord,
        );
    }
    Ok(cfg)
}

/// Read `file` with the chord made explicit. A relative path is resolved inside
/// `resources` and may not leave it; an absolute path is read as given, on the importer's
/// file system. Only regular files of a bounded size are read ([`crate::textfile`]).
pub fn load_config(resources: &Path, file: &str) -> Result<Config, FmuError> {
    let path = Path::new(file);
    let path = if path.is_absolute() {
        path.to_path_buf()
    } else {
        let joined = resources.join(path);
        let (inside, root) = (joined.canonicalize(), resources.canonicalize());
        match (inside, root) {
            (Ok(p), Ok(root)) if p.starts_with(&root) => p,
            (Ok(_), Ok(_)) => {
                return Err(FmuError::OutOfRange {
                    name: "config_file",
                    value: file.into(),
                    rule: "a relative path must stay inside the FMU's resources folder".into(),
                })
            }
            // the reader names the path and the reason
            _ => joined,
        }
    };
    resolve_chord(Config::from_file(&path)?)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn resource_uris() {
        assert_eq!(
            resource_path("file:///tmp/a%20b/res").unwrap(),
            PathBuf::from("/tmp/a b/res")
        );
        assert_eq!(
            resource_path("file:/tmp/x").unwrap(),
            PathBuf::from("/tmp/x")
        );
        assert_eq!(
            resource_path("file://localhost/tmp/x%2Fy").unwrap(),
            PathBuf::from("/tmp/x/y")
        );
        assert!(resource_path("http://example.com/x").is_err());
        assert!(resource_path("file:///tmp/%zz").is_err());
    }
}
