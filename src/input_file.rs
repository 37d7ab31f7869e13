//! Input signals from a CSV file: a `time` column and one column per signal, interpolated
//! linearly between rows and held beyond the ends (as fmpy's Input does for continuous inputs).

use crate::error::Error;
use std::path::Path;

/// A CSV of input signals, read and checked.
#[derive(Debug, Clone, PartialEq)]
pub struct InputFile {
    pub times: Vec<f64>,
    /// (column name, values at `times`)
    pub columns: Vec<(String, Vec<f64>)>,
}

impl InputFile {
    /// Reads `path`; every error names the file, and the line or column.
    pub fn read(path: &Path) -> Result<InputFile, Error> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| Error::Scenario(format!("{}: {e}", path.display())))?;
        InputFile::parse(&text).map_err(|e| e.context(path.display()))
    }

    pub fn parse(text: &str) -> Result<InputFile, Error> {
        InputFile::parse_text(text).map_err(Error::Scenario)
    }

    fn parse_text(text: &str) -> Result<InputFile, String> {
        let mut lines = text.lines().filter(|l| !l.trim().is_empty());
        let header: Vec<String> = lines
            .next()
            .ok_or("empty")?
            .split(',')
            .map(|s| s.trim().trim_matches('"').to_string())
            .collect();
        if header.first().map(String::as_str) != Some("time") {
            return Err("the first column must be 'time'".into());
        }
        let mut columns = vec![Vec::new(); header.len()];
        for (n, line) in lines.enumerate() {
            let cells: Vec<&str> = line.split(',').collect();
            if cells.len() != header.len() {
                return Err(format!(
                    "line {} has {} cells, the header {}",
                    n + 2,
                    cells.len(),
                    header.len()
                ));
            }
            for (c, cell) in cells.iter().enumerate() {
                let value = cell
                    .trim()
                    .parse::<f64>()
                    .ok()
                    .filter(|v| v.is_finite())
                    .ok_or_else(|| format!("line {}: '{cell}' is not a finite number", n + 2))?;
                columns[c].push(value);
            }
        }
        let mut columns = header.into_iter().zip(columns);
        let times = columns.next().map(|(_, t)| t).unwrap_or_default();
        if times.is_empty() {
            return Err("no rows".into());
        }
        // every value is finite, so w[1] < w[0] is exactly "backwards"
        if let Some(k) = times.windows(2).position(|w| w[1] < w[0]) {
            return Err(format!("line {}: time goes backwards", k + 3));
        }
        Ok(InputFile {
            times,
            columns: columns.collect(),
        })
    }

    /// Column `i` as a function of time, owning its data.
    pub fn signal(&self, i: usize) -> Option<impl Fn(f64) -> f64 + Send + Sync> {
        let (_, values) = self.columns.get(i)?;
        Some(interpolator(self.times.clone(), values.clone()))
    }

    /// Each column as a function of time.
    pub fn signals(&self) -> impl Iterator<Item = (&String, impl Fn(f64) -> f64)> + '_ {
        self.columns
            .iter()
            .map(|(name, values)| (name, interpolator(self.times.clone(), values.clone())))
    }
}

/// Linear interpolation in a CSV of inputs, held constant beyond its ends.
fn interpolator(times: Vec<f64>, values: Vec<f64>) -> impl Fn(f64) -> f64 {
    move |t| {
        let i = times.partition_point(|&x| x <= t);
        if i == 0 {
            return values[0];
        }
        if i >= times.len() {
            return values[values.len() - 1];
        }
        let (t0, t1) = (times[i - 1], times[i]);
        let w = if t1 > t0 { (t - t0) / (t1 - t0) } else { 1.0 };
        values[i - 1] + w * (values[i] - values[i - 1])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interpolates_between_rows_and_holds_beyond_the_ends() {
        let file = InputFile::parse("time,u\n0,0\n1,10\n3,-10\n").expect("parses");
        let (_, u) = file.signals().next().expect("one column");
        for (t, expected) in [
            (-1.0, 0.0),
            (0.0, 0.0),
            (0.25, 2.5),
            (1.0, 10.0),
            (2.0, 0.0),
            (5.0, -10.0),
        ] {
            assert_eq!(u(t), expected, "t = {t}");
        }
    }

    #[test]
    fn bad_files_are_refused_by_line() {
        for (text, expected) in [
            ("", "empty"),
            ("t,u\n0,1\n", "the first column must be 'time'"),
            ("time,u\n0,1,2\n", "line 2 has 3 cells"),
            ("time,u\n0,x\n", "line 2: 'x' is not a finite number"),
            ("time,u\n0,NaN\n", "line 2: 'NaN' is not a finite number"),
            ("time,u\n", "no rows"),
            ("time,u\n1,0\n0,0\n", "line 3: time goes backwards"),
        ] {
            let e = InputFile::parse(text).expect_err(text);
            assert!(matches!(e, Error::Scenario(_)), "{text:?}: {e:?}");
            assert!(e.to_string().contains(expected), "{text:?}: {e}");
        }
    }
}
