//! Setup-time error reporting: collect every problem in a file, then fail once, naming each.
//!
//! Loading robot models, motion parameters and daemon configs never stops at the first mistake:
//! every unknown key, missing key, wrong type and out-of-range value is collected as a
//! [`Problem`] naming the file, the dotted key path and the offending value.
//!
//! RT contract: setup only; allocates freely. Never used in the tick.

use std::fmt;
use std::path::{Path, PathBuf};

use toml::{Table, Value};

/// One thing wrong with one value in one file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Problem {
    /// The file the value came from.
    pub file: PathBuf,
    /// Dotted key path (e.g. `joints.l_knee.urdf`), or the element name for URDF problems.
    pub key: String,
    /// The offending value as written, or empty when the key is missing.
    pub value: String,
    /// What is wrong and what was expected.
    pub message: String,
}

impl fmt::Display for Problem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.value.is_empty() {
            write!(f, "{}: {}: {}", self.file.display(), self.key, self.message)
        } else {
            write!(
                f,
                "{}: {} = {}: {}",
                self.file.display(),
                self.key,
                self.value,
                self.message
            )
        }
    }
}

/// Every problem found while loading something; `Display` lists them one per line.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub struct Problems(pub Vec<Problem>);

impl fmt::Display for Problems {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} problem(s):", self.0.len())?;
        for p in &self.0 {
            write!(f, "\n  - {p}")?;
        }
        Ok(())
    }
}

/// Reads typed values out of a TOML table, recording a [`Problem`] for each mistake.
#[derive(Debug)]
pub struct Reader {
    file: PathBuf,
    problems: Vec<Problem>,
}

impl Reader {
    /// A reader for values from `file`.
    pub fn new(file: &Path) -> Reader {
        Reader {
            file: file.to_path_buf(),
            problems: Vec::new(),
        }
    }

    /// The file this reader reports against.
    pub fn file(&self) -> &Path {
        &self.file
    }

    /// Records a problem.
    pub fn report(&mut self, key: &str, value: impl fmt::Display, message: impl Into<String>) {
        self.problems.push(Problem {
            file: self.file.clone(),
            key: key.to_string(),
            value: value.to_string(),
            message: message.into(),
        });
    }

    /// Reads and parses the file as TOML; a read or syntax error is recorded.
    pub fn parse_file(&mut self) -> Option<Table> {
        match std::fs::read_to_string(&self.file) {
            Ok(text) => self.parse_str(&text),
            Err(e) => {
                self.report("(file)", "", format!("cannot read file: {e}"));
                None
            }
        }
    }

    /// Parses `text` as TOML; a syntax error is recorded.
    pub fn parse_str(&mut self, text: &str) -> Option<Table> {
        match text.parse::<Table>() {
            Ok(t) => Some(t),
            Err(e) => {
                self.report("(syntax)", "", format!("not valid TOML: {}", e.message()));
                None
            }
        }
    }

    /// Records every key of `table` not in `allowed`.
    pub fn unknown_keys(&mut self, table: &Table, path: &str, allowed: &[&str]) {
        for (k, v) in table {
            if !allowed.contains(&k.as_str()) {
                let expected = allowed.join(", ");
                self.report(
                    &join(path, k),
                    short(v),
                    format!("unknown key (expected one of: {expected})"),
                );
            }
        }
    }

    /// A required sub-table.
    pub fn table<'t>(&mut self, table: &'t Table, path: &str, key: &str) -> Option<&'t Table> {
        match table.get(key) {
            Some(Value::Table(t)) => Some(t),
            Some(v) => {
                self.report(&join(path, key), short(v), "expected a table");
                None
            }
            None => {
                self.report(&join(path, key), "", "missing table");
                None
            }
        }
    }

    /// A required string.
    pub fn string(&mut self, table: &Table, path: &str, key: &str) -> Option<String> {
        match table.get(key) {
            Some(Value::String(s)) => Some(s.clone()),
            Some(v) => {
                self.report(&join(path, key), short(v), "expected a string");
                None
            }
            None => {
                self.report(&join(path, key), "", "missing key");
                None
            }
        }
    }

    /// A required finite number (integers are accepted).
    pub fn number(&mut self, table: &Table, path: &str, key: &str) -> Option<f64> {
        let v = match table.get(key) {
            Some(Value::Float(f)) => *f,
            Some(Value::Integer(i)) => *i as f64,
            Some(v) => {
                self.report(&join(path, key), short(v), "expected a number");
                return None;
            }
            None => {
                self.report(&join(path, key), "", "missing key");
                return None;
            }
        };
        if v.is_finite() {
            Some(v)
        } else {
            self.report(&join(path, key), v, "must be finite");
            None
        }
    }

    /// A required number that must be > 0.
    pub fn positive(&mut self, table: &Table, path: &str, key: &str) -> Option<f64> {
        let v = self.number(table, path, key)?;
        if v > 0.0 {
            Some(v)
        } else {
            self.report(&join(path, key), v, "must be > 0");
            None
        }
    }

    /// A required number that must be ≥ 0.
    pub fn non_negative(&mut self, table: &Table, path: &str, key: &str) -> Option<f64> {
        let v = self.number(table, path, key)?;
        if v >= 0.0 {
            Some(v)
        } else {
            self.report(&join(path, key), v, "must be ≥ 0");
            None
        }
    }

    /// Whether nothing has been reported.
    pub fn is_clean(&self) -> bool {
        self.problems.is_empty()
    }

    /// Takes the problems found so far (to merge readers of several files).
    pub fn take(&mut self) -> Vec<Problem> {
        std::mem::take(&mut self.problems)
    }
}

/// `path.key`, or `key` at top level.
pub fn join(path: &str, key: &str) -> String {
    if path.is_empty() {
        key.to_string()
    } else {
        format!("{path}.{key}")
    }
}

/// A value as written, shortened for messages.
fn short(v: &Value) -> String {
    let s = v.to_string();
    if s.chars().count() > 60 {
        format!("{}…", s.chars().take(60).collect::<String>())
    } else {
        s
    }
}
