//! Where a streamed run's rows go as the engine makes them: a CSV file written line by line, a
//! progress bar on a terminal, the log. Memory stays flat in the length of the run.

use cosim::{LogEntry, Observer, ObserverError, Severity, Value};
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
    pub fn create(path: &Path) -> Result<CsvFile, String> {
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
        }
        let file = std::fs::File::create(path).map_err(|e| format!("{}: {e}", path.display()))?;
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
    pub fn finish(mut self) -> Result<u64, String> {
        self.writer
            .flush()
            .map_err(|e| format!("{}: {e}", self.path.display()))?;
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

/// A streamed run's observer: rows to a CSV file, progress to the terminal, log messages
/// kept (and echoed to stderr with `echo_log`).
pub struct Recorder {
    pub csv: CsvFile,
    pub progress: Progress,
    pub echo_log: bool,
    pub log: Vec<LogEntry>,
    columns: usize,
}

impl Recorder {
    pub fn new(csv: CsvFile, progress: Progress, echo_log: bool) -> Recorder {
        Recorder {
            csv,
            progress,
            echo_log,
            log: Vec::new(),
            columns: 0,
        }
    }

    /// The file flushed and the bar cleared: the rows written and the log.
    pub fn finish(mut self) -> Result<(u64, Vec<LogEntry>), String> {
        self.progress.finish();
        let rows = self.csv.finish()?;
        Ok((rows, self.log))
    }

    pub fn warnings(&self) -> usize {
        self.log
            .iter()
            .filter(|l| l.status == Severity::Warning)
            .count()
    }
}

impl Observer for Recorder {
    fn columns(&mut self, names: &[String]) -> Result<(), ObserverError> {
        self.columns = names.len();
        self.csv.write_cells(names)
    }

    fn row(&mut self, values: &[Value]) -> Result<(), ObserverError> {
        debug_assert_eq!(values.len(), self.columns);
        self.csv.rows += 1;
        self.csv.write_cells(values)
    }

    fn log(&mut self, entry: LogEntry) {
        if self.echo_log {
            eprintln!("{entry}");
        }
        self.log.push(entry);
    }

    fn advanced(&mut self, time: f64) {
        self.progress.advanced(time);
    }
}
