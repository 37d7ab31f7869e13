//! Where a streamed run's rows go as the engine makes them: a CSV file written line by line, a
//! progress bar on a terminal, the log. Memory stays flat in the length of the run.

use crate::error::Error;
use crate::measures::{Measures, RunningMeasures};
use cosim::{LogEntry, Observer, ObserverError, Results, Severity, Value};
use std::io::{BufWriter, IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// A CSV file written as rows arrive.
pub struct CsvFile {
    path: PathBuf,
    writer: BufWriter<std::fs::File>,
    line: String,
    rows: u64,
}

impl CsvFile {
    /// Creates the file (and its folder).
    pub fn create(path: &Path) -> Result<CsvFile, Error> {
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir)
                .map_err(|e| Error::Output(format!("{}: {e}", dir.display())))?;
        }
        let file = std::fs::File::create(path)
            .map_err(|e| Error::Output(format!("{}: {e}", path.display())))?;
        Ok(CsvFile {
            path: path.to_path_buf(),
            writer: BufWriter::with_capacity(1 << 16, file),
            line: String::new(),
            rows: 0,
        })
    }

    fn write_cells<T: std::fmt::Display>(&mut self, cells: &[T]) -> Result<(), ObserverError> {
        use std::fmt::Write as _;
        self.line.clear();
        for (i, cell) in cells.iter().enumerate() {
            if i > 0 {
                self.line.push(',');
            }
            // writing into a String cannot fail
            let _ = write!(self.line, "{cell}");
        }
        self.line.push('\n');
        self.writer
            .write_all(self.line.as_bytes())
            .map_err(|e| ObserverError::new(format!("{}: {e}", self.path.display())))
    }

    /// Flushes the file; the number of rows written.
    pub fn finish(mut self) -> Result<u64, Error> {
        self.writer
            .flush()
            .map_err(|e| Error::Output(format!("{}: {e}", self.path.display())))?;
        Ok(self.rows)
    }
}

/// A progress bar on stderr, shown only on a terminal and only once a run has lasted a
/// second; updated at most every 1024 communication points.
pub struct Progress {
    start: f64,
    stop: f64,
    started: Instant,
    calls: u64,
    bar: Option<indicatif::ProgressBar>,
    enabled: bool,
}

impl Progress {
    pub fn new(start: f64, stop: f64) -> Progress {
        Progress {
            start,
            stop,
            started: Instant::now(),
            calls: 0,
            bar: None,
            enabled: std::io::stderr().is_terminal(),
        }
    }

    fn advanced(&mut self, time: f64) {
        self.calls += 1;
        if !self.enabled || !self.calls.is_multiple_of(1024) {
            return;
        }
        if self.bar.is_none() && self.started.elapsed() > Duration::from_secs(1) {
            let bar = indicatif::ProgressBar::new(1000);
            if let Ok(style) = indicatif::ProgressStyle::with_template(
                "{bar:40} {percent:>3}% t = {msg} s, {elapsed} elapsed, {eta} left",
            ) {
                bar.set_style(style);
            }
            self.bar = Some(bar);
        }
        if let Some(bar) = &self.bar {
            let done = (time - self.start) / (self.stop - self.start);
            bar.set_position((1000.0 * done).clamp(0.0, 1000.0) as u64);
            bar.set_message(format!("{time:.3}"));
        }
    }

    fn finish(&mut self) {
        if let Some(bar) = self.bar.take() {
            bar.finish_and_clear();
        }
    }
}

/// A streamed run's observer: rows to a CSV file (every `csv_every`-th, and the last),
/// progress to the terminal, log messages kept (and echoed to stderr with `echo_log`); the
/// suspension measures taken from every row, and a thinned copy kept for a figure, when asked.
pub struct Recorder {
    pub csv: CsvFile,
    pub progress: Progress,
    pub echo_log: bool,
    /// The latest messages (at most [`KEPT_MESSAGES`]); all of them go to the log file.
    pub log: std::collections::VecDeque<LogEntry>,
    log_file: Option<(PathBuf, BufWriter<std::fs::File>)>,
    log_error: Option<String>,
    warnings: usize,
    csv_every: u64,
    measures: Option<RunningMeasures>,
    /// Every `keep_every`-th row (and the last), for a figure.
    kept: Option<(u64, Results)>,
    seen: u64,
    /// The latest row when the CSV did not take it: written at the end, so the last point is
    /// always in the file.
    pending: Option<Vec<Value>>,
    /// Whether the kept copy's last row is such a stand-in.
    kept_pending: bool,
    columns: usize,
}

impl Recorder {
    pub fn new(csv: CsvFile, progress: Progress, echo_log: bool) -> Recorder {
        Recorder {
            csv,
            progress,
            echo_log,
            log: std::collections::VecDeque::new(),
            log_file: None,
            log_error: None,
            warnings: 0,
            csv_every: 1,
            measures: None,
            kept: None,
            seen: 0,
            pending: None,
            kept_pending: false,
            columns: 0,
        }
    }

    /// Writes every log message to this file as it comes.
    pub fn log_to(mut self, path: &Path) -> Result<Recorder, Error> {
        let file = std::fs::File::create(path)
            .map_err(|e| Error::Output(format!("{}: {e}", path.display())))?;
        self.log_file = Some((path.to_path_buf(), BufWriter::new(file)));
        Ok(self)
    }

    /// Writes every `n`-th row to the CSV (and the last).
    pub fn csv_every(mut self, n: u64) -> Recorder {
        self.csv_every = n.max(1);
        self
    }

    /// Takes the suspension measures from every row.
    pub fn with_measures(mut self) -> Recorder {
        self.measures = Some(RunningMeasures::new(&[]));
        self
    }

    /// Keeps every `n`-th row (and the last) in memory.
    pub fn keeping_every(mut self, n: u64) -> Recorder {
        self.kept = Some((n.max(1), Results::default()));
        self
    }

    /// The file flushed and the bar cleared.
    pub fn finish(mut self) -> Result<Finished, Error> {
        self.progress.finish();
        if let Some(row) = self.pending.take() {
            self.csv.rows += 1;
            self.csv
                .write_cells(&row)
                .map_err(|e| Error::Output(e.detail))?;
        }
        if let Some((path, mut file)) = self.log_file.take() {
            file.flush()
                .map_err(|e| Error::Output(format!("{}: {e}", path.display())))?;
        }
        if let Some(e) = self.log_error.take() {
            return Err(Error::Output(e));
        }
        Ok(Finished {
            rows: self.csv.finish()?,
            log: self.log.into(),
            warnings: self.warnings,
            measures: self.measures.map(|m| m.measures()),
            kept: self.kept.map(|(_, results)| results),
        })
    }

    /// Messages logged with fmi2Warning so far.
    pub fn warnings(&self) -> usize {
        self.warnings
    }
}

/// How many of the latest log messages a [`Recorder`] keeps in memory.
pub const KEPT_MESSAGES: usize = 64;

/// What a [`Recorder`] gathered.
pub struct Finished {
    /// Rows written to the CSV.
    pub rows: u64,
    /// The latest log messages (at most [`KEPT_MESSAGES`]).
    pub log: Vec<LogEntry>,
    pub warnings: usize,
    pub measures: Option<Result<Measures, Error>>,
    /// The thinned rows.
    pub kept: Option<Results>,
}

impl Observer for Recorder {
    fn columns(&mut self, names: &[String]) -> Result<(), ObserverError> {
        self.columns = names.len();
        if self.measures.is_some() {
            self.measures = Some(RunningMeasures::new(names));
        }
        if let Some((_, results)) = &mut self.kept {
            results.columns = names.to_vec();
        }
        self.csv.write_cells(names)
    }

    fn row(&mut self, values: &[Value]) -> Result<(), ObserverError> {
        debug_assert_eq!(values.len(), self.columns);
        let k = self.seen;
        self.seen += 1;
        if let Some(m) = &mut self.measures {
            m.push(values);
        }
        if let Some((every, results)) = &mut self.kept {
            if k.is_multiple_of(*every) {
                match results.rows.last_mut().filter(|_| self.kept_pending) {
                    Some(stand_in) => stand_in.clone_from_slice(values),
                    None => results.rows.push(values.to_vec()),
                }
                self.kept_pending = false;
            } else if self.kept_pending {
                // the latest row stands in for the thinned-out one before it, so the last
                // point is kept
                if let Some(last) = results.rows.last_mut() {
                    last.clone_from_slice(values);
                }
            } else {
                results.rows.push(values.to_vec());
                self.kept_pending = true;
            }
        }
        if k.is_multiple_of(self.csv_every) {
            self.pending = None;
            self.csv.rows += 1;
            self.csv.write_cells(values)
        } else {
            match &mut self.pending {
                Some(row) => row.clone_from_slice(values),
                None => self.pending = Some(values.to_vec()),
            }
            Ok(())
        }
    }

    fn log(&mut self, entry: LogEntry) {
        if self.echo_log {
            eprintln!("{entry}");
        }
        if entry.status == Severity::Warning {
            self.warnings += 1;
        }
        if let Some((path, file)) = &mut self.log_file {
            if let Err(e) = writeln!(file, "{entry}") {
                self.log_error
                    .get_or_insert_with(|| format!("{}: {e}", path.display()));
            }
        }
        if self.log.len() == KEPT_MESSAGES {
            self.log.pop_front();
        }
        self.log.push_back(entry);
    }

    fn advanced(&mut self, time: f64) {
        self.progress.advanced(time);
    }
}
