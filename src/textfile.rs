//! Reading the small text files of a run (configurations, datasets, RM parameters): only
//! regular files, at most [`MAX_TEXT_FILE_BYTES`], so a FIFO, a device or a huge file named
//! by mistake is refused at once instead of blocking or exhausting the host (an FMU reads
//! these inside its importer's process). [`Location`] is where in such a file something is,
//! for every file the tool reads (TOML files and CSV tables).

use std::io::Read;
use std::path::Path;

/// Where in a text file something is: `file:line` (1-based), and the column when known
/// (shown as `file:line: column `name``).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Location {
    pub file: String,
    pub line: usize,
    pub column: Option<String>,
}

impl Location {
    /// Line `line` of `file`, no column.
    pub fn line(file: &str, line: usize) -> Self {
        Self {
            file: file.into(),
            line,
            column: None,
        }
    }

    /// Column `column` of line `line` of `file` (a table's cell).
    pub fn cell(file: &str, line: usize, column: &str) -> Self {
        Self {
            column: Some(column.into()),
            ..Self::line(file, line)
        }
    }

    /// Where the TOML error `e` in `text` (the contents of `file`) is: its line, 0 when the
    /// error has no position (a value missing from the whole document).
    pub fn in_toml(file: &str, text: &str, e: &toml::de::Error) -> Self {
        let line = e
            .span()
            .map(|s| text[..s.start.min(text.len())].matches('\n').count() + 1)
            .unwrap_or(0);
        Self::line(file, line)
    }
}

impl std::fmt::Display for Location {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}:{}", self.file, self.line)?;
        if let Some(c) = &self.column {
            write!(f, ": column `{c}`")?;
        }
        Ok(())
    }
}

/// Largest text file read \[bytes\]: 16 MiB, 100 times the largest shipped dataset.
pub const MAX_TEXT_FILE_BYTES: u64 = 16 << 20;

/// The UTF-8 text of the regular file `path`; `Err` says why not, without its contents.
pub fn read(path: &Path) -> Result<String, String> {
    let meta = std::fs::metadata(path).map_err(describe)?;
    if !meta.is_file() {
        return Err("not a regular file (FIFOs, devices and directories are not read)".into());
    }
    if meta.len() > MAX_TEXT_FILE_BYTES {
        return Err(format!(
            "{} bytes, more than the limit of {MAX_TEXT_FILE_BYTES} bytes",
            meta.len()
        ));
    }
    let mut text = String::new();
    std::fs::File::open(path)
        .map_err(describe)?
        // a file grown since the size check is still cut at the limit
        .take(MAX_TEXT_FILE_BYTES + 1)
        .read_to_string(&mut text)
        .map_err(describe)?;
    if text.len() as u64 > MAX_TEXT_FILE_BYTES {
        return Err(format!("more than {MAX_TEXT_FILE_BYTES} bytes"));
    }
    Ok(text)
}

/// An I/O error as a person reads it: "No such file or directory", without "(os error 2)".
fn describe(e: std::io::Error) -> String {
    let text = e.to_string();
    match text.find(" (os error") {
        Some(i) => text[..i].to_string(),
        None => text,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn refuses_what_is_not_a_regular_file() {
        assert!(read(Path::new("/dev/zero")).is_err());
        assert!(read(Path::new("/tmp")).is_err());
        assert!(read(Path::new("/nonexistent/file.toml")).is_err());
        let dir = std::env::temp_dir().join(format!("aerodeck-textfile-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let big = dir.join("big.toml");
        std::fs::File::create(&big)
            .unwrap()
            .set_len(MAX_TEXT_FILE_BYTES + 1)
            .unwrap();
        assert!(read(&big).unwrap_err().contains("limit"));
        let small = dir.join("small.toml");
        std::fs::write(&small, "a = 1\n").unwrap();
        assert_eq!(read(&small).unwrap(), "a = 1\n");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
