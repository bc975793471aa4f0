//! Result CSV (one row per communication point, flushed as it is written so that a run that
//! fails part-way leaves what it computed) and the input CSV of `ghv simulate` (a time column,
//! then one column per input by name, zero-order hold between rows).

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

#[derive(Debug, thiserror::Error)]
pub enum CsvError {
    #[error("cannot write {}: {source}", path.display())]
    Write {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("cannot read {}: {source}", path.display())]
    Read {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{}, line {line}: {message}", path.display())]
    Parse {
        path: PathBuf,
        line: usize,
        message: String,
    },
}

/// A number in the shortest text that reads back to the same `f64`: plain decimals in the
/// usual range, exponent notation for very small or large magnitudes.
pub fn format_number(x: f64) -> String {
    let mut s = String::new();
    push_number(&mut s, x);
    s
}

/// [`format_number`] appended to `out`, without a temporary string per value (a CSV row has
/// dozens of them and a flight tens of thousands of rows). The digits come from `zmij`
/// (shortest round trip, about five times faster than `std::fmt`: the rows were a seventh of a
/// paper-case flight), which switches to exponent notation at the same magnitudes; its
/// "3026.0" and "1e+16" are written "3026" and "1e16", as `std::fmt` has them.
fn push_number(out: &mut String, x: f64) {
    let mut digits = zmij::Buffer::new();
    let s = digits.format(x);
    if let Some(integer) = s.strip_suffix(".0") {
        out.push_str(integer);
    } else if let Some(e) = s.find('e').filter(|&e| s[e + 1..].starts_with('+')) {
        // A char search, not `split_once("e+")`: the substring searcher it sets up for every
        // number was a third of the formatting.
        out.push_str(&s[..=e]);
        out.push_str(&s[e + 2..]);
    } else {
        out.push_str(s);
    }
}

/// A text field as RFC 4180 has it: quoted, with its quotes doubled, when it holds a comma,
/// a quote or a line break (structured names such as `a[1,2]` do), or starts or ends with
/// blanks that a reader would trim.
fn push_text(out: &mut String, text: &str) {
    let quote = text.contains([',', '"', '\n', '\r']) || text.trim() != text;
    if quote {
        out.push('"');
        out.push_str(&text.replace('"', "\"\""));
        out.push('"');
    } else {
        out.push_str(text);
    }
}

/// Writes `t` and one column per value, flushing every row.
pub struct CsvWriter {
    out: BufWriter<File>,
    path: PathBuf,
    line: String,
}

impl CsvWriter {
    /// Creates (truncates) `path` and writes the header `time_column,names...`.
    pub fn create(path: &Path, time_column: &str, names: &[String]) -> Result<Self, CsvError> {
        let write_err = |source| CsvError::Write {
            path: path.to_path_buf(),
            source,
        };
        // As `ghv run --out` creates its folder, a result file's missing folders are made.
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(write_err)?;
        }
        let file = File::create(path).map_err(write_err)?;
        let mut w = CsvWriter {
            out: BufWriter::new(file),
            path: path.to_path_buf(),
            line: String::new(),
        };
        let mut header = String::new();
        push_text(&mut header, time_column);
        for name in names {
            header.push(',');
            push_text(&mut header, name);
        }
        w.emit(&header)?;
        Ok(w)
    }

    /// Appends one row and flushes it to the file.
    pub fn write_row(&mut self, t: f64, values: &[f64]) -> Result<(), CsvError> {
        self.write_row_with_text(t, values, &[])
    }

    /// [`Self::write_row`], then one column per text.
    pub fn write_row_with_text(
        &mut self,
        t: f64,
        values: &[f64],
        texts: &[String],
    ) -> Result<(), CsvError> {
        let mut line = std::mem::take(&mut self.line);
        line.clear();
        push_number(&mut line, t);
        for v in values {
            line.push(',');
            push_number(&mut line, *v);
        }
        for text in texts {
            line.push(',');
            push_text(&mut line, text);
        }
        let r = self.emit(&line);
        self.line = line;
        r
    }

    fn emit(&mut self, line: &str) -> Result<(), CsvError> {
        writeln!(self.out, "{line}")
            .and_then(|()| self.out.flush())
            .map_err(|source| CsvError::Write {
                path: self.path.clone(),
                source,
            })
    }
}

/// Input signals by name, sampled at given times and held constant until the next row.
#[derive(Debug, Clone, PartialEq)]
pub struct InputTable {
    /// The first column's header, the time's (its name is not prescribed).
    pub time_name: String,
    /// The other columns' headers: the inputs they drive.
    pub names: Vec<String>,
    /// The file read, and each row's line in it, for messages about its values.
    pub path: PathBuf,
    lines: Vec<usize>,
    times: Vec<f64>,
    rows: Vec<Vec<f64>>,
}

impl InputTable {
    pub fn read(path: &Path) -> Result<Self, CsvError> {
        let text = std::fs::read_to_string(path).map_err(|source| CsvError::Read {
            path: path.to_path_buf(),
            source,
        })?;
        Self::parse(&text, path)
    }

    /// Parses CSV text: header `time,<input>...` (each input once), then rows of finite numbers
    /// (`true`/`false` read as 1/0) with non-decreasing time. Fields may be quoted as RFC 4180
    /// has it (names such as `"a[1,2]"`, as the result CSV writes them); blank lines are
    /// skipped.
    pub fn parse(text: &str, path: &Path) -> Result<Self, CsvError> {
        let err = |line: u64, message: String| CsvError::Parse {
            path: path.to_path_buf(),
            line: line as usize,
            message,
        };
        let mut reader = ::csv::ReaderBuilder::new()
            .has_headers(false)
            .flexible(true)
            .trim(::csv::Trim::All)
            .from_reader(text.as_bytes());
        let bytes = text.as_bytes();
        // From the byte offset, past the blank lines the record starts with: the reader's own
        // line count leaves out the blank lines it skips. The records come in order, so the
        // newlines are counted on from the last offset asked for (a count from the start each
        // time would make a long table quadratic).
        let counted = std::cell::Cell::new((0_usize, 1_u64));
        let line_at = |from: u64| {
            let from = (from as usize).min(bytes.len());
            let blank = bytes[from..]
                .iter()
                .take_while(|b| b"\r\n".contains(b))
                .count();
            let start = from + blank;
            let (at, line) = match counted.get() {
                (at, line) if at <= start => (at, line),
                _ => (0, 1),
            };
            let line = line + bytes[at..start].iter().filter(|&&b| b == b'\n').count() as u64;
            counted.set((start, line));
            line
        };
        let mut record = ::csv::StringRecord::new();
        // The next record and its first line, or `None` at the end. The reader takes a quote
        // that is never closed to run to the end of the file; quotes balance in any record
        // whose quoted fields are closed, so an odd count is that mistake (or a stray quote,
        // which no number has either).
        let mut next = |record: &mut ::csv::StringRecord| -> Result<Option<u64>, CsvError> {
            let from = reader.position().byte();
            let more = reader.read_record(record).map_err(|e| {
                err(
                    line_at(e.position().map_or(from, |p| p.byte())),
                    e.to_string(),
                )
            })?;
            let line = line_at(from);
            let to = (reader.position().byte() as usize).min(bytes.len());
            let quotes = bytes[from as usize..to]
                .iter()
                .filter(|&&b| b == b'"')
                .count();
            if quotes % 2 == 1 {
                return Err(err(
                    line,
                    "unterminated quote: a quoted field is not closed".into(),
                ));
            }
            Ok(more.then_some(line))
        };
        if next(&mut record)?.is_none() {
            return Err(err(1, "empty file: expected a header".into()));
        }
        let time_name = record.get(0).unwrap_or_default().to_string();
        let names: Vec<String> = record.iter().skip(1).map(str::to_string).collect();
        if names.is_empty() {
            return Err(err(
                1,
                "expected a time column and at least one input column".into(),
            ));
        }
        if let Some(twice) = names
            .iter()
            .enumerate()
            .find_map(|(i, n)| names[..i].contains(n).then_some(n))
        {
            return Err(err(
                1,
                format!("the column {twice:?} appears more than once"),
            ));
        }
        let (mut lines, mut times, mut rows) = (Vec::new(), Vec::new(), Vec::new());
        while let Some(n) = next(&mut record)? {
            let cells = record.len();
            if cells != names.len() + 1 {
                let plural = if cells == 1 { "" } else { "s" };
                return Err(err(
                    n,
                    format!("{cells} cell{plural}, expected {}", names.len() + 1),
                ));
            }
            let nums = record
                .iter()
                .map(|c| match crate::value::number(c) {
                    Some(x) if x.is_finite() => Ok(x),
                    Some(_) => Err(err(n, format!("{c:?} is not a finite number"))),
                    None => Err(err(n, format!("{c:?} is not a number"))),
                })
                .collect::<Result<Vec<f64>, _>>()?;
            let t = nums[0];
            if times.last().is_some_and(|&last| t < last) {
                return Err(err(
                    n,
                    format!("time {t} is before the row above's: times must be non-decreasing"),
                ));
            }
            lines.push(n as usize);
            times.push(t);
            rows.push(nums[1..].to_vec());
        }
        if rows.is_empty() {
            return Err(err(2, "no data rows".into()));
        }
        Ok(InputTable {
            time_name,
            names,
            path: path.to_path_buf(),
            lines,
            times,
            rows,
        })
    }

    /// The first value in column `col` (0 = the first after `time`) that `fits` refuses, with
    /// its line in the file.
    pub fn misfit(&self, col: usize, fits: impl Fn(f64) -> bool) -> Option<(usize, f64)> {
        self.rows
            .iter()
            .zip(&self.lines)
            .find(|(r, _)| !fits(r[col]))
            .map(|(r, &line)| (line, r[col]))
    }

    /// The values held at `t`: the last row whose time is at or before `t` (within a relative
    /// 1e-9, so a row meant for a communication point is not missed by rounding), or the first
    /// row before it starts.
    pub fn at(&self, t: f64) -> &[f64] {
        let tol = 1e-9 * t.abs().max(1.0);
        let i = self.times.partition_point(|&ti| ti <= t + tol);
        &self.rows[i.saturating_sub(1)]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn texts_are_quoted_only_where_a_reader_needs_it() {
        let quoted = |t: &str| {
            let mut s = String::new();
            push_text(&mut s, t);
            s
        };
        assert_eq!(quoted("alpha"), "alpha");
        assert_eq!(quoted("der(x)"), "der(x)");
        assert_eq!(quoted("a[1,2]"), "\"a[1,2]\"");
        assert_eq!(quoted("say \"hi\""), "\"say \"\"hi\"\"\"");
        assert_eq!(quoted("two\nlines"), "\"two\nlines\"");
        assert_eq!(quoted(" padded"), "\" padded\"");
        assert_eq!(quoted(""), "");
    }

    #[test]
    fn numbers_round_trip_in_short_form() {
        for x in [
            0.0,
            1.0,
            -2.5,
            0.1,
            1.0 / 3.0,
            3026.0,
            1e-7,
            6.02e23,
            -1e-300,
        ] {
            let s = format_number(x);
            assert_eq!(s.parse::<f64>().unwrap(), x, "{s}");
        }
        assert_eq!(format_number(3026.0), "3026");
        assert_eq!(format_number(1e-7), "1e-7");
    }

    /// The text is as short as `std::fmt`'s (Display in 1e-5 ≤ |x| < 1e16, LowerExp outside,
    /// both shortest round trip), in the same notation, and reads back to the same bits; it is
    /// `std::fmt`'s text except where two 17-digit texts both read back (the last digit may
    /// then differ). Over magnitudes from subnormal to huge, the switching points and the
    /// special values.
    #[test]
    fn numbers_are_written_as_std_writes_them() {
        let reference = |x: f64| {
            if x == 0.0 || !x.is_finite() || (1e-5..1e16).contains(&x.abs()) {
                format!("{x}")
            } else {
                format!("{x:e}")
            }
        };
        let mut state = 0x9e37_79b9_7f4a_7c15_u64;
        let mut values = vec![
            0.0,
            -0.0,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::MIN_POSITIVE,
            5e-324,
            f64::MAX,
            1e-5,
            9.999999999999999e-6,
            1e16,
            9999999999999998.0,
            3026.0,
            -30000.0,
        ];
        for _ in 0..20_000 {
            // xorshift: every bit pattern's magnitude, and round numbers too.
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            let x = f64::from_bits(state);
            values.extend([x, (x * 1e3).round(), (state % 100_000) as f64 / 8.0]);
        }
        let mut differ = 0;
        for x in values {
            let (ours, theirs) = (format_number(x), reference(x));
            if ours == theirs {
                continue;
            }
            differ += 1;
            let back: f64 = ours.parse().unwrap();
            assert_eq!(back.to_bits(), x.to_bits(), "{ours} for {theirs}");
            assert_eq!(ours.len(), theirs.len(), "{ours} for {theirs}");
            assert_eq!(
                ours.contains('e'),
                theirs.contains('e'),
                "{ours} for {theirs}"
            );
            let digits = |s: &str| s.chars().filter(char::is_ascii_digit).count();
            assert!(digits(&ours) >= 16, "{ours} for {theirs}");
        }
        assert!(differ < 1_000, "{differ} texts differ from std's");
    }

    #[test]
    fn input_table_holds_values_between_rows() {
        let t =
            InputTable::parse("time,u,w\n0,1,10\n0.5,2,20\n1,3,30\n", Path::new("in.csv")).unwrap();
        assert_eq!(t.names, ["u", "w"]);
        assert_eq!(t.at(-1.0), [1.0, 10.0]);
        assert_eq!(t.at(0.0), [1.0, 10.0]);
        assert_eq!(t.at(0.49), [1.0, 10.0]);
        assert_eq!(t.at(50.0 * 0.01), [2.0, 20.0]);
        assert_eq!(t.at(0.5 - 1e-12), [2.0, 20.0]);
        assert_eq!(t.at(7.0), [3.0, 30.0]);
    }

    #[test]
    fn input_table_rejects_bad_text_with_the_line() {
        let p = Path::new("in.csv");
        let e = InputTable::parse("time,u\n0,1\n1,x\n", p).unwrap_err();
        assert!(e.to_string().contains("line 3"), "{e}");
        let e = InputTable::parse("time,u\n1,1\n0,2\n", p).unwrap_err();
        assert!(e.to_string().contains("non-decreasing"), "{e}");
        assert!(InputTable::parse("time,u\n0,1,2\n", p).is_err());
        assert!(InputTable::parse("time\n0\n", p).is_err());
        assert!(InputTable::parse("", p).is_err());
        let e = InputTable::parse("time,u\n0,1\n\n1,\"2,3\"\n", p).unwrap_err();
        assert!(e.to_string().contains("line 4"), "{e}");
        // A long table, blank lines among its rows: the lines are counted on, not restarted.
        let mut long = String::from("time,u\n");
        for k in 0..20_000 {
            long += &format!("{k},1\n");
            if k % 1000 == 0 {
                long += "\n";
            }
        }
        long += "20000,x\n";
        let e = InputTable::parse(&long, p).unwrap_err();
        assert!(e.to_string().contains("line 20022:"), "{e}");
    }

    #[test]
    fn input_table_refuses_duplicates_infinities_and_open_quotes() {
        let p = Path::new("in.csv");
        let message = |text: &str| InputTable::parse(text, p).unwrap_err().to_string();
        assert_eq!(
            message("time,u,u\n0,1,2\n"),
            "in.csv, line 1: the column \"u\" appears more than once"
        );
        assert_eq!(
            message("time,u\n0,1\n1,1e400\n"),
            "in.csv, line 3: \"1e400\" is not a finite number"
        );
        assert!(message("time,u\n0,nan\n").contains("not a finite number"));
        assert!(message("time,u\ninf,1\n").contains("not a finite number"));
        assert_eq!(
            message("time,u\n0,1\n1,\"2\n"),
            "in.csv, line 3: unterminated quote: a quoted field is not closed"
        );
        assert!(message("time,\"u\n0,1\n").contains("line 1: unterminated quote"));
        assert_eq!(message("time,u\n0\n"), "in.csv, line 2: 1 cell, expected 2");
        assert_eq!(
            message("time,u\n0,1,2\n"),
            "in.csv, line 2: 3 cells, expected 2"
        );
        let t = InputTable::parse("time,u\n0,1\n\n2,3e0\n", p).unwrap();
        assert_eq!(t.misfit(0, |x| x < 2.0), Some((4, 3.0)), "with its line");
        assert_eq!(t.misfit(0, |x| x < 5.0), None);
    }

    #[test]
    fn input_table_reads_quoted_fields_as_the_writer_writes_them() {
        let t = InputTable::parse(
            "time,\"a[1,2]\", b \n\n0,\"1.5\",true\n 1 ,-2,FALSE\n",
            Path::new("in.csv"),
        )
        .unwrap();
        assert_eq!(t.names, ["a[1,2]", "b"]);
        assert_eq!(t.at(0.0), [1.5, 1.0]);
        assert_eq!(t.at(1.0), [-2.0, 0.0]);
    }

    #[test]
    fn writer_reports_unwritable_paths() {
        // A folder in the path that is a file: no folder can be made there, even by root.
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("file"), "").unwrap();
        let p = dir.path().join("file/out.csv");
        let e = CsvWriter::create(&p, "time", &[]).err();
        assert!(e.unwrap().to_string().contains("file/out.csv"));
    }

    #[test]
    fn writer_writes_header_and_rows() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("o.csv");
        let mut w = CsvWriter::create(&p, "t", &["a".into(), "b".into()]).unwrap();
        w.write_row(0.5, &[1.0, 0.25]).unwrap();
        assert_eq!(std::fs::read_to_string(&p).unwrap(), "t,a,b\n0.5,1,0.25\n");
    }
}
