//! The one reader of comma-separated tables (wind records, measured records, the bridge
//! data package): a header row of column names, then rows of cells. Lines starting with `#`
//! and blank lines are skipped but counted, so every line number in an error is the one an
//! editor shows. Cells are trimmed; quoting is not supported (no shipped or written table
//! needs it). What the columns mean is the caller's business: this layer checks the shape
//! and turns cells into finite numbers with errors that name the file, line and column.

pub use crate::textfile::Location;
use thiserror::Error;

/// Errors of reading a table.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum TableError {
    #[error("{file}: empty (no header row)")]
    Empty { file: String },
    #[error("{at}: column `{column}` appears twice in the header")]
    DuplicateColumn { at: Location, column: String },
    #[error("{at}: {found} cells, the header has {expected}")]
    CellCount {
        at: Location,
        found: usize,
        expected: usize,
    },
    #[error("{file}: missing column `{column}` (the header has: {header})")]
    MissingColumn {
        file: String,
        column: String,
        header: String,
    },
    #[error("{at}: {message}")]
    BadCell { at: Location, message: String },
}

/// One data row: its line in the file and its cells.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// Line number in the file (1-based, comments and blank lines counted).
    pub line: usize,
    pub cells: Vec<String>,
}

/// A parsed table: every row has as many cells as the header has names.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    /// The file (or e.g. `<memory>`) named in errors.
    pub file: String,
    /// Line of the header row.
    pub header_line: usize,
    pub header: Vec<String>,
    pub rows: Vec<Row>,
}

impl Table {
    /// Parse `text`; `file` names it in errors.
    pub fn parse(text: &str, file: &str) -> Result<Self, TableError> {
        let mut lines = text
            .lines()
            .enumerate()
            .map(|(i, l)| (i + 1, l.trim()))
            .filter(|(_, l)| !l.is_empty() && !l.starts_with('#'));
        let (header_line, first) = lines
            .next()
            .ok_or_else(|| TableError::Empty { file: file.into() })?;
        let header: Vec<String> = split(first);
        for (i, name) in header.iter().enumerate() {
            if header[..i].contains(name) {
                return Err(TableError::DuplicateColumn {
                    at: at(file, header_line, None),
                    column: name.clone(),
                });
            }
        }
        let rows = lines
            .map(|(line, l)| {
                let cells = split(l);
                if cells.len() == header.len() {
                    Ok(Row { line, cells })
                } else {
                    Err(TableError::CellCount {
                        at: at(file, line, None),
                        found: cells.len(),
                        expected: header.len(),
                    })
                }
            })
            .collect::<Result<_, _>>()?;
        Ok(Self {
            file: file.into(),
            header_line,
            header,
            rows,
        })
    }

    /// Index of the column `name`, if the header has it.
    pub fn column(&self, name: &str) -> Option<usize> {
        self.header.iter().position(|n| n == name)
    }

    /// Index of the column `name`, or an error naming it and the header.
    pub fn require(&self, name: &str) -> Result<usize, TableError> {
        self.column(name).ok_or_else(|| TableError::MissingColumn {
            file: self.file.clone(),
            column: name.into(),
            header: self.header.join(", "),
        })
    }

    /// The cells of column `index` as finite numbers.
    pub fn numbers(&self, index: usize) -> Result<Vec<f64>, TableError> {
        self.rows.iter().map(|r| self.number(r, index)).collect()
    }

    /// The cell `index` of `row` as a finite number.
    pub fn number(&self, row: &Row, index: usize) -> Result<f64, TableError> {
        let cell = &row.cells[index];
        let bad = |message: String| TableError::BadCell {
            at: self.location(row.line, index),
            message,
        };
        let v: f64 = cell
            .parse()
            .map_err(|_| bad(format!("`{cell}` is not a number")))?;
        if v.is_finite() {
            Ok(v)
        } else {
            Err(bad(format!("`{cell}` is not finite")))
        }
    }

    /// The location of column `index` on `line`.
    pub fn location(&self, line: usize, index: usize) -> Location {
        at(&self.file, line, Some(self.header[index].clone()))
    }
}

fn split(line: &str) -> Vec<String> {
    line.split(',').map(|c| c.trim().to_string()).collect()
}

fn at(file: &str, line: usize, column: Option<String>) -> Location {
    Location {
        file: file.into(),
        line,
        column,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lines_count_comments_and_blanks() {
        let t = Table::parse("# c\n\ntime, u\n0, 1\n# c\n1,2\n", "f.csv").unwrap();
        assert_eq!(t.header, ["time", "u"]);
        assert_eq!(t.header_line, 3);
        assert_eq!(t.rows.iter().map(|r| r.line).collect::<Vec<_>>(), [4, 6]);
        assert_eq!(t.numbers(1).unwrap(), [1.0, 2.0]);
    }

    #[test]
    fn errors_name_file_line_and_column() {
        let t = Table::parse("time,u\n0,1\n1,x\n", "f.csv").unwrap();
        let e = t.numbers(1).unwrap_err().to_string();
        assert_eq!(e, "f.csv:3: column `u`: `x` is not a number");
        let e = Table::parse("time,u\n0,1,2\n", "f.csv").unwrap_err();
        assert_eq!(e.to_string(), "f.csv:2: 3 cells, the header has 2");
        let e = Table::parse("a,a\n", "f.csv").unwrap_err();
        assert!(matches!(e, TableError::DuplicateColumn { .. }), "{e}");
        assert!(matches!(
            Table::parse("# only\n", "f.csv"),
            Err(TableError::Empty { .. })
        ));
        let t = Table::parse("time\n0\n", "f.csv").unwrap();
        assert_eq!(
            t.require("u").unwrap_err().to_string(),
            "f.csv: missing column `u` (the header has: time)"
        );
        let t = Table::parse("v\ninf\n", "f.csv").unwrap();
        assert!(t.numbers(0).unwrap_err().to_string().contains("not finite"));
    }
}
