//! `summary.csv`: one row per finished run, appended and flushed as each
//! finishes, resumable after an interruption.
//!
//! Columns: `id`, the swept paths, `status` (`ok` or `error`), `error`,
//! then the metrics (`output.metric`, with the MPC step counts
//! `controller.mpc_solved`, `controller.mpc_inaccurate`,
//! `controller.mpc_failed` among them, empty for other controllers). The metric columns are those of the
//! first successful run plus the optional metrics of its outputs
//! ([`crate::metrics::metric_columns`]); rows finished before it are held
//! back until then, so the header is written once, complete. A metric a run
//! lacks is an empty cell. Fields with a comma or quote are quoted; newlines in error
//! messages become spaces, so every row is one line.
//!
//! On open, an existing file is cut after its last newline (a row cut by a
//! kill is dropped and its run done again), its header must match the
//! sweep, and the ids of its rows are the runs already done.

use crate::error::{Error, Result};
use crate::control::mpc::MPC_STEP_COUNTS;
use crate::metrics::metric_columns;
use std::collections::BTreeSet;
use std::fs::{File, OpenOptions};
use std::io::Write;
use std::path::{Path, PathBuf};

/// Quotes `s` for CSV when it holds a comma or a quote; newlines become spaces.
pub fn csv_field(s: &str) -> String {
    let s = s.replace(['\n', '\r'], " ");
    if s.contains(',') || s.contains('"') {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s
    }
}

/// Splits one CSV line into fields (quotes as written by [`csv_field`]).
pub fn parse_csv_line(line: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut cur = String::new();
    let mut quoted = false;
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match (c, quoted) {
            ('"', true) if chars.peek() == Some(&'"') => {
                cur.push('"');
                chars.next();
            }
            ('"', _) => quoted = !quoted,
            (',', false) => out.push(std::mem::take(&mut cur)),
            _ => cur.push(c),
        }
    }
    out.push(cur);
    out
}

/// One finished run, ready to become a row.
#[derive(Debug, Clone, PartialEq)]
pub struct RunRow {
    /// Run id.
    pub id: String,
    /// Swept values, formatted, in column order.
    pub params: Vec<String>,
    /// `Ok(metrics)` or `Err(message)`.
    pub outcome: std::result::Result<Vec<(String, f64)>, String>,
}

/// The metric columns for a first successful run with `values`: its
/// metrics, their optional metrics, and the MPC step counts
/// (`controller.mpc_failed` ...) that any run of the sweep may report.
fn columns(values: &[(String, f64)]) -> Vec<String> {
    let mut cols: BTreeSet<String> = metric_columns(&values.iter().map(|(n, _)| n.clone()).collect::<Vec<_>>()).into_iter().collect();
    cols.extend(MPC_STEP_COUNTS.iter().map(|k| format!("controller.{k}")));
    cols.into_iter().collect()
}

/// The summary file of a sweep.
pub struct SummaryCsv {
    path: PathBuf,
    file: File,
    fixed: Vec<String>,
    metrics: Option<Vec<String>>,
    held: Vec<RunRow>,
    done: BTreeSet<String>,
    failed: usize,
    /// Length of the file after the last complete write.
    len: u64,
    /// The first failed write; set, nothing more is written.
    broken: Option<Error>,
}

fn io(path: &Path) -> impl Fn(std::io::Error) -> Error + '_ {
    move |e| Error::Io { path: path.display().to_string(), message: e.to_string() }
}

impl SummaryCsv {
    /// The fixed leading columns for `params`.
    pub fn fixed_columns(params: &[String]) -> Vec<String> {
        let mut c = vec!["id".to_string()];
        c.extend(params.iter().cloned());
        c.push("status".into());
        c.push("error".into());
        c
    }

    /// Opens (or creates) `path` for a sweep over `params`, truncating a cut
    /// last line and checking the header.
    pub fn open(path: &Path, params: &[String]) -> Result<Self> {
        let fixed = Self::fixed_columns(params);
        let mut metrics = None;
        let mut done = BTreeSet::new();
        let mut failed = 0;
        if path.exists() {
            let bytes = std::fs::read(path).map_err(io(path))?;
            let keep = bytes.iter().rposition(|&b| b == b'\n').map(|i| i + 1).unwrap_or(0);
            if keep < bytes.len() {
                OpenOptions::new().write(true).open(path).and_then(|f| f.set_len(keep as u64).and_then(|_| f.sync_all())).map_err(io(path))?;
            }
            let text = String::from_utf8_lossy(&bytes[..keep]);
            let mut lines = text.lines();
            if let Some(header) = lines.next() {
                let cols = parse_csv_line(header);
                if cols.len() < fixed.len() || cols[..fixed.len()] != fixed[..] {
                    return Err(Error::InapplicableParameter {
                        field: path.display().to_string(),
                        reason: format!(
                            "has header '{}' but this sweep writes '{}...': it belongs to another sweep; use another output directory",
                            header,
                            fixed.join(",")
                        ),
                    });
                }
                metrics = Some(cols[fixed.len()..].to_vec());
                let status_col = fixed.len() - 2;
                for l in lines.filter(|l| !l.is_empty()) {
                    let f = parse_csv_line(l);
                    if f.get(status_col).map(String::as_str) == Some("error") {
                        failed += 1;
                    }
                    done.insert(f[0].clone());
                }
            }
        }
        let file = OpenOptions::new().create(true).append(true).open(path).map_err(io(path))?;
        let len = file.metadata().map_err(io(path))?.len();
        Ok(Self { path: path.to_path_buf(), file, fixed, metrics, held: Vec::new(), done, failed, len, broken: None })
    }

    /// Ids of the rows in the file.
    pub fn done(&self) -> &BTreeSet<String> {
        &self.done
    }

    /// How many recorded rows are errors (held ones included).
    pub fn failed(&self) -> usize {
        self.failed
    }

    fn line(&self, row: &RunRow, metrics: &[String]) -> String {
        let mut cells = vec![csv_field(&row.id)];
        cells.extend(row.params.iter().map(|p| csv_field(p)));
        match &row.outcome {
            Ok(values) => {
                cells.push("ok".into());
                cells.push(String::new());
                for m in metrics {
                    cells.push(values.iter().find(|(n, _)| n == m).map(|(_, v)| format!("{v}")).unwrap_or_default());
                }
            }
            Err(msg) => {
                cells.push("error".into());
                cells.push(csv_field(msg));
                cells.extend(metrics.iter().map(|_| String::new()));
            }
        }
        let mut s = cells.join(",");
        s.push('\n');
        s
    }

    /// Appends `text` and syncs it. A failed write (disk full) is cut off
    /// again, so the file keeps only whole rows, and every later write is
    /// refused: no row can be glued to a partial one.
    fn append(&mut self, text: &str) -> Result<()> {
        if let Some(e) = &self.broken {
            return Err(e.clone());
        }
        let written = self.file.write_all(text.as_bytes()).and_then(|_| self.file.flush()).and_then(|_| self.file.sync_data());
        match written {
            Ok(()) => {
                self.len += text.len() as u64;
                Ok(())
            }
            Err(e) => {
                let _ = self.file.set_len(self.len).and_then(|_| self.file.sync_all());
                let e = io(&self.path)(e);
                self.broken = Some(e.clone());
                Err(e)
            }
        }
    }

    /// Records a finished run: writes it (with the header first, once the
    /// metric columns are known) and flushes it to disk.
    /// A run counts as done once its row is written (or held back).
    pub fn record(&mut self, row: RunRow) -> Result<()> {
        let (id, failed) = (row.id.clone(), row.outcome.is_err());
        self.write_row(row)?;
        self.done.insert(id);
        if failed {
            self.failed += 1;
        }
        Ok(())
    }

    fn write_row(&mut self, row: RunRow) -> Result<()> {
        if self.metrics.is_none() {
            match &row.outcome {
                Ok(values) => self.write_header(columns(values))?,
                Err(_) => {
                    self.held.push(row);
                    return Ok(());
                }
            }
        }
        let metrics = self.metrics.clone().unwrap_or_default();
        let line = self.line(&row, &metrics);
        self.append(&line)
    }

    fn write_header(&mut self, metrics: Vec<String>) -> Result<()> {
        let mut cols = self.fixed.clone();
        cols.extend(metrics.iter().cloned());
        let mut text = cols.iter().map(|c| csv_field(c)).collect::<Vec<_>>().join(",");
        text.push('\n');
        for r in &self.held {
            text.push_str(&self.line(r, &metrics));
        }
        self.held.clear();
        self.metrics = Some(metrics);
        self.append(&text)
    }

    /// Writes rows still held back (every run so far failed): the header
    /// then has no metric columns.
    pub fn finish(&mut self) -> Result<()> {
        if self.metrics.is_none() && !self.held.is_empty() {
            self.write_header(Vec::new())?;
        }
        Ok(())
    }
}
