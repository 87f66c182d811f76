//! Loading datasets: the built-in ones embedded from `data/`, or a TOML file on disk.

use super::{Dataset, DatasetError};
use crate::textfile::Location;
use std::path::Path;

/// A built-in dataset: its TOML and, where shipped, its identified RM parameters (written by
/// `aerodeck identify` and checked in under `data/rm/`; a test checks they are reproducible).
struct Builtin {
    name: &'static str,
    dataset: &'static str,
    rm_parameters: Option<&'static str>,
}

/// The one list of built-in datasets.
const BUILTIN: &[Builtin] = &[
    Builtin {
        name: "bb3t",
        dataset: include_str!("../../data/bb3t.toml"),
        rm_parameters: Some(include_str!("../../data/rm/bb3t.toml")),
    },
    Builtin {
        name: "bb3nt",
        dataset: include_str!("../../data/bb3nt.toml"),
        rm_parameters: Some(include_str!("../../data/rm/bb3nt.toml")),
    },
    Builtin {
        name: "flat-plate",
        dataset: include_str!("../../data/flat-plate.toml"),
        rm_parameters: Some(include_str!("../../data/rm/flat-plate.toml")),
    },
    Builtin {
        name: "flat-plate-davenport",
        dataset: include_str!("../../data/flat-plate-davenport.toml"),
        rm_parameters: Some(include_str!("../../data/rm/flat-plate-davenport.toml")),
    },
    Builtin {
        name: "greatbelt",
        dataset: include_str!("../../data/greatbelt.toml"),
        rm_parameters: Some(include_str!("../../data/rm/greatbelt.toml")),
    },
];

fn find(name: &str) -> Option<&'static Builtin> {
    BUILTIN.iter().find(|b| b.name == name)
}

/// Names of the built-in datasets.
pub fn builtin_names() -> Vec<&'static str> {
    BUILTIN.iter().map(|b| b.name).collect()
}

/// The TOML text of a built-in dataset (for `aerodeck cases --export` and the FMU resources).
pub fn builtin(name: &str) -> Option<&'static str> {
    find(name).map(|b| b.dataset)
}

/// The shipped RM parameters (TOML) of a built-in dataset; None for a dataset identified on
/// first use (and cached) or a user dataset.
pub fn builtin_rm_parameters(name: &str) -> Option<&'static str> {
    find(name).and_then(|b| b.rm_parameters)
}

/// Load a dataset by built-in name or path.
pub fn load(name_or_path: &str) -> Result<Dataset, DatasetError> {
    if let Some(text) = builtin(name_or_path) {
        return parse(text, &format!("built-in dataset {name_or_path}"));
    }
    let path = Path::new(name_or_path);
    if path.extension().is_some_and(|e| e == "toml") {
        let text = crate::textfile::read(path).map_err(|message| DatasetError::Io {
            path: path.display().to_string(),
            message,
        })?;
        return parse(&text, &path.display().to_string());
    }
    Err(DatasetError::Unknown(name_or_path.into()))
}

/// Parse, validate and normalise ([`Dataset::normalised`]) a dataset TOML text; `origin`
/// names it in errors, which give the line of the offending field.
pub fn parse(text: &str, origin: &str) -> Result<Dataset, DatasetError> {
    let ds: Dataset = toml::from_str(text).map_err(|e| DatasetError::Parse {
        at: Location::in_toml(origin, text, &e),
        message: e.message().trim().to_string(),
    })?;
    ds.validate(origin).map_err(|e| match e {
        DatasetError::Invalid {
            file,
            field,
            reason,
        } => DatasetError::InvalidAt {
            at: Location::line(&file, field_line(text, &field)),
            field,
            reason,
        },
        e => e,
    })?;
    Ok(ds.normalised())
}

/// Line [1-based] of `field` (`table[k].key`, `table.key` or `key`) in a TOML text: the
/// key's line after the k-th `[[table]]` (or `[table]`) header; 0 when not found.
fn field_line(text: &str, field: &str) -> usize {
    let (table, key) = field.rsplit_once('.').unwrap_or(("", field));
    let (name, index) = match table.split_once('[') {
        Some((n, i)) => (n, i.trim_end_matches(']').parse::<usize>().unwrap_or(0)),
        None => (table, 0),
    };
    let lines: Vec<&str> = text.lines().collect();
    let mut start = 0;
    if !name.is_empty() {
        let headers = [format!("[[{name}]]"), format!("[{name}]")];
        let Some(h) = lines
            .iter()
            .enumerate()
            .filter(|(_, l)| headers.iter().any(|h| l.trim() == h))
            .nth(index)
        else {
            return 0;
        };
        start = h.0 + 1;
    }
    lines[start..]
        .iter()
        .position(|l| {
            l.trim_start()
                .strip_prefix(key)
                .is_some_and(|r| r.trim_start().starts_with('='))
        })
        .map_or(0, |i| start + i + 1)
}
