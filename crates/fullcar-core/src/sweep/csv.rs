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
//! lacks is an empty cell. Rows are written and read by the `csv` crate:
//! fields with a comma or quote are quoted; newlines in a field (an error
//! message, a swept string) become spaces, so every row is one line.
//!
//! On open, an existing file must be a regular file this user may write in
//! place, of at most [`MAX_SUMMARY_CSV_BYTES`]; its header must match the
//! sweep and every complete row must be one this module writes (UTF-8, as
//! many fields as the header, status `ok` or `error`, numbers or empty
//! cells in the metric columns, each id once, no second header): anything
//! else is refused with its line number rather than resumed from. Then
//! the file is cut after its last newline (a row cut by a kill is dropped
//! and its run done again), and the ids of its rows are the runs already
//! done.

use crate::error::{Error, Result};
use crate::control::mpc::MPC_STEP_COUNTS;
use crate::io::{read_input, writable_by_bits, MAX_SUMMARY_CSV_BYTES};
use crate::metrics::metric_columns;
use std::collections::BTreeSet;
use std::fs::{File, OpenOptions};
use std::io::Write;
use std::path::{Path, PathBuf};

/// One CSV line (with its newline) of `cells`, written by the `csv` crate:
/// a cell with a comma or a quote is quoted (quotes doubled), and newlines
/// in a cell become spaces first, so that every row is one line.
fn csv_record<'a>(cells: impl IntoIterator<Item = &'a str>) -> Result<String> {
    let mut w = csv::WriterBuilder::new().terminator(csv::Terminator::Any(b'\n')).from_writer(Vec::new());
    let cells: Vec<String> = cells.into_iter().map(|c| c.replace(['\n', '\r'], " ")).collect();
    let internal = |e: String| Error::Io { path: "summary.csv".into(), message: format!("CSV writer: {e}") };
    w.write_record(&cells).map_err(|e| internal(e.to_string()))?;
    let bytes = w.into_inner().map_err(|e| internal(e.to_string()))?;
    String::from_utf8(bytes).map_err(|e| internal(e.to_string()))
}

/// `s` as one CSV cell: quoted when it holds a comma or a quote; newlines become spaces.
pub fn csv_field(s: &str) -> String {
    if s.is_empty() {
        // The csv crate quotes a record that is one empty cell; a cell alone is empty.
        return String::new();
    }
    csv_record([s]).map(|l| l.trim_end_matches('\n').to_string()).unwrap_or_else(|_| s.replace(['\n', '\r'], " "))
}

/// Splits one CSV line into fields, read by the `csv` crate (an empty line
/// is one empty field; a line the crate cannot read is one field, itself).
pub fn parse_csv_line(line: &str) -> Vec<String> {
    let mut r = csv::ReaderBuilder::new().has_headers(false).flexible(true).from_reader(line.as_bytes());
    match r.records().next() {
        None => vec![String::new()],
        Some(Ok(rec)) => rec.iter().map(String::from).collect(),
        Some(Err(_)) => vec![line.to_string()],
    }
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

fn bad_line(path: &Path, line: usize, message: String) -> Error {
    Error::DataLine {
        source_name: path.display().to_string(),
        line,
        message: format!("{message}; this file was not written by one sweep alone: move it away (or fix the line) to resume"),
    }
}

/// Checks the rows after the header (`cols`, the first `fixed` of them the
/// id ... error columns) and returns each row's id and whether its run
/// succeeded. Line numbers count the header as line 1.
fn check_rows<'a>(path: &Path, header: &str, cols: &[String], fixed: usize, lines: impl Iterator<Item = &'a str>) -> Result<Vec<(String, bool)>> {
    let status_col = fixed - 2;
    let mut first_line: std::collections::BTreeMap<String, usize> = std::collections::BTreeMap::new();
    let mut rows = Vec::new();
    for (k, l) in lines.enumerate() {
        let no = k + 2;
        if l == header {
            return Err(bad_line(path, no, "repeats the header (two sweeps wrote into one directory at once?)".into()));
        }
        let f = parse_csv_line(l);
        if f.len() != cols.len() {
            return Err(bad_line(path, no, format!("has {} fields, the header {}", f.len(), cols.len())));
        }
        let ok = match f[status_col].as_str() {
            "ok" => true,
            "error" => false,
            other => return Err(bad_line(path, no, format!("status must be ok or error, got '{other}'"))),
        };
        if f[0].is_empty() {
            return Err(bad_line(path, no, "has an empty id".into()));
        }
        if let Some((c, v)) = cols[fixed..].iter().zip(&f[fixed..]).find(|(_, v)| !v.is_empty() && v.parse::<f64>().is_err()) {
            return Err(bad_line(path, no, format!("column {c} must be a number or empty, got '{v}'")));
        }
        if let Some(first) = first_line.insert(f[0].clone(), no) {
            return Err(bad_line(path, no, format!("records run {} again (first on line {first})", f[0])));
        }
        rows.push((f[0].clone(), ok));
    }
    Ok(rows)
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
        if let Ok(meta) = std::fs::metadata(path) {
            if meta.is_file() && !writable_by_bits(&meta) {
                return Err(Error::Io { path: path.display().to_string(), message: "this user may not write it in place; it is not appended to".into() });
            }
            let bytes = read_input(path, MAX_SUMMARY_CSV_BYTES)?;
            let keep = bytes.iter().rposition(|&b| b == b'\n').map(|i| i + 1).unwrap_or(0);
            let text = std::str::from_utf8(&bytes[..keep]).map_err(|e| {
                let line = 1 + bytes[..e.valid_up_to()].iter().filter(|&&b| b == b'\n').count();
                bad_line(path, line, "is not valid UTF-8 text".into())
            })?;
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
                let recorded = check_rows(path, header, &cols, fixed.len(), lines)?;
                failed = recorded.iter().filter(|(_, ok)| !ok).count();
                done = recorded.into_iter().map(|(id, _)| id).collect();
                metrics = Some(cols[fixed.len()..].to_vec());
            }
            if keep < bytes.len() {
                OpenOptions::new().write(true).open(path).and_then(|f| f.set_len(keep as u64).and_then(|_| f.sync_all())).map_err(io(path))?;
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

    fn line(&self, row: &RunRow, metrics: &[String]) -> Result<String> {
        let mut cells: Vec<String> = vec![row.id.clone()];
        cells.extend(row.params.iter().cloned());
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
                cells.push(msg.clone());
                cells.extend(metrics.iter().map(|_| String::new()));
            }
        }
        csv_record(cells.iter().map(String::as_str))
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
        let line = self.line(&row, &metrics)?;
        self.append(&line)
    }

    fn write_header(&mut self, metrics: Vec<String>) -> Result<()> {
        let mut cols = self.fixed.clone();
        cols.extend(metrics.iter().cloned());
        let mut text = csv_record(cols.iter().map(String::as_str))?;
        for r in &self.held {
            text.push_str(&self.line(r, &metrics)?);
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

#[cfg(test)]
mod tests {
    use super::*;

    const HEADER: &str = "id,road.speed_mps,status,error,heave.rms\n";

    fn open_with(name: &str, text: &[u8]) -> Result<SummaryCsv> {
        let dir = std::env::temp_dir().join(format!("fullcar-csv-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("summary.csv");
        std::fs::write(&p, text).unwrap();
        let r = SummaryCsv::open(&p, &["road.speed_mps".to_string()]);
        // A refused file is left as it was.
        if r.is_err() {
            assert_eq!(std::fs::read(&p).unwrap(), text);
        }
        std::fs::remove_dir_all(&dir).unwrap();
        r
    }

    fn refused(name: &str, rows: &str) -> String {
        open_with(name, format!("{HEADER}{rows}").as_bytes()).err().map(|e| e.to_string()).unwrap_or_default()
    }

    #[test]
    fn rows_this_module_writes_are_resumed() {
        let csv = open_with("good", format!("{HEADER}0000-a,5,ok,,0.5\n0001-b,10,error,\"bad, very\",\n0002-c,15,ok,,NaN\n0003-d,1").as_bytes()).unwrap();
        assert_eq!(csv.done().len(), 3);
        assert_eq!(csv.failed(), 1);
    }

    /// Quoted fields (a comma, a quote, a newline in a swept scenario name and
    /// in an error) are written as before the `csv` crate did it, read back
    /// by it, and the file resumes.
    #[test]
    fn quoted_fields_round_trip_in_the_old_format() {
        let dir = std::env::temp_dir().join(format!("fullcar-csv-{}-quoted", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("summary.csv");
        let params = vec!["scenario".to_string()];
        let mut csv = SummaryCsv::open(&p, &params).unwrap();
        let name = "bump, \"big\"\nsecond line";
        csv.record(RunRow { id: "0000-a".into(), params: vec![name.into()], outcome: Err("bad, \"very\"\r\nbad".into()) }).unwrap();
        csv.record(RunRow { id: "0001-b".into(), params: vec!["plain".into()], outcome: Ok(vec![("heave.rms".into(), 0.5)]) }).unwrap();
        let text = std::fs::read_to_string(&p).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        // The bytes the hand-written quoting wrote: quotes doubled, newlines as spaces.
        assert_eq!(lines[0].split(',').take(4).collect::<Vec<_>>(), ["id", "scenario", "status", "error"]);
        // The failed run was held back until the header, then written first.
        assert_eq!(lines[2].split(",ok,,").next(), Some("0001-b,plain"));
        assert!(lines[1].starts_with("0000-a,\"bump, \"\"big\"\" second line\",error,\"bad, \"\"very\"\"  bad\","), "{}", lines[1]);
        assert_eq!(lines.len(), 3);
        let f = parse_csv_line(lines[1]);
        assert_eq!(f[..4], ["0000-a", "bump, \"big\" second line", "error", "bad, \"very\"  bad"]);
        assert_eq!(csv_field(name), "\"bump, \"\"big\"\" second line\"");
        assert_eq!((csv_field(""), csv_field("x")), (String::new(), "x".to_string()));
        drop(csv);
        let again = SummaryCsv::open(&p, &params).unwrap();
        assert_eq!(again.done().len(), 2);
        assert_eq!(again.failed(), 1);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn garbage_rows_are_refused_with_their_line() {
        let cases = [
            ("fields", "0000-a,5,ok,,0.5\ngarbage\n", "line 3: has 1 fields, the header 5"),
            ("status", "0000-a,5,maybe,,0.5\n", "line 2: status must be ok or error, got 'maybe'"),
            ("number", "0000-a,5,ok,,0.5x\n", "line 2: column heave.rms must be a number or empty, got '0.5x'"),
            ("id", ",5,ok,,0.5\n", "line 2: has an empty id"),
            ("twice", "0000-a,5,ok,,0.5\n0001-b,5,ok,,0.5\n0000-a,5,ok,,0.5\n", "line 4: records run 0000-a again (first on line 2)"),
            ("header", "0000-a,5,ok,,0.5\nid,road.speed_mps,status,error,heave.rms\n", "line 3: repeats the header"),
            ("empty", "0000-a,5,ok,,0.5\n\n", "line 3: has 1 fields"),
        ];
        for (name, rows, want) in cases {
            let e = refused(name, rows);
            assert!(e.contains(&format!("summary.csv {want}")), "{name}: {e}");
            assert!(e.contains("move it away"), "{name}: {e}");
        }
    }

    #[test]
    fn invalid_utf8_is_refused_with_its_line() {
        let e = open_with("utf8", b"id,road.speed_mps,status,error,heave.rms\n0000-a,5,ok,,0.5\n0001-b,\xff,ok,,0.5\n").err().unwrap().to_string();
        assert!(e.contains("summary.csv line 3: is not valid UTF-8 text"), "{e}");
    }

    #[cfg(unix)]
    #[test]
    fn a_summary_csv_that_is_a_fifo_is_refused_without_blocking() {
        let dir = std::env::temp_dir().join(format!("fullcar-csv-{}-fifo", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("summary.csv");
        assert!(std::process::Command::new("mkfifo").arg(&p).status().unwrap().success());
        let (tx, rx) = std::sync::mpsc::channel();
        let q = p.clone();
        std::thread::spawn(move || tx.send(SummaryCsv::open(&q, &[]).err().map(|e| e.to_string())));
        let e = rx.recv_timeout(std::time::Duration::from_secs(10)).expect("blocked on a FIFO").unwrap_or_default();
        assert!(e.contains("summary.csv: is a FIFO, not a regular file"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
