//! Parquet event tables with columns t, x, y, p (Brisbane-Event-VPR and QCR-Event-VPR as
//! published; UPSTREAM M10: t in µs).
//!
//! Read through the parquet crate's low-level column readers (no arrow): one row group at
//! a time, `max` values per column per call, so memory holds one batch, not the file.
//! Column names are matched case-insensitively (`t`/`ts`/`timestamp`, `x`, `y`,
//! `p`/`pol`/`polarity`); integer and boolean physical types are accepted. A TIMESTAMP
//! logical type gives the unit; plain integers use [`OpenOptions::time_unit`] (default µs).
//! Null values are an error (an event without a coordinate is not an event).

use crate::check::EventCheck;
use crate::error::Ctx;
use crate::{Format, FormatError, OpenOptions};
use eventlab_core::{EventChunk, EventSource, StreamInfo, TimeUnit};
use parquet::basic::{LogicalType, TimeUnit as PqUnit};
use parquet::column::reader::{ColumnReader, ColumnReaderImpl};
use parquet::data_type::{BoolType, Int32Type, Int64Type};
use parquet::file::reader::{FileReader, SerializedFileReader};
use std::fs::File;
use std::path::Path;

const T_NAMES: [&str; 4] = ["t", "ts", "timestamp", "timestamps"];
const X_NAMES: [&str; 1] = ["x"];
const Y_NAMES: [&str; 1] = ["y"];
const P_NAMES: [&str; 4] = ["p", "pol", "polarity", "polarities"];

/// One column, whatever its integer physical type, read into i64 values.
enum IntColumn {
    Bool(ColumnReaderImpl<BoolType>, Vec<bool>),
    I32(ColumnReaderImpl<Int32Type>, Vec<i32>),
    I64(ColumnReaderImpl<Int64Type>, Vec<i64>),
}

impl IntColumn {
    fn new(reader: ColumnReader, name: &str, ctx: &Ctx) -> Result<Self, FormatError> {
        Ok(match reader {
            ColumnReader::BoolColumnReader(r) => IntColumn::Bool(r, Vec::new()),
            ColumnReader::Int32ColumnReader(r) => IntColumn::I32(r, Vec::new()),
            ColumnReader::Int64ColumnReader(r) => IntColumn::I64(r, Vec::new()),
            _ => {
                return Err(ctx.unsupported(format!(
                    "column {name:?} with a non-integer type (t, x, y and p must be integers or booleans)"
                )))
            }
        })
    }

    /// Reads up to `n` values into `out` (cleared first); returns how many.
    fn read(
        &mut self,
        n: usize,
        out: &mut Vec<i64>,
        defs: &mut Vec<i16>,
    ) -> parquet::errors::Result<usize> {
        out.clear();
        defs.clear();
        match self {
            IntColumn::Bool(r, buf) => {
                buf.clear();
                let (_, values, _) = r.read_records(n, Some(&mut *defs), None, buf)?;
                out.extend(buf.iter().take(values).map(|&b| i64::from(b)));
                Ok(values)
            }
            IntColumn::I32(r, buf) => {
                buf.clear();
                let (_, values, _) = r.read_records(n, Some(&mut *defs), None, buf)?;
                out.extend(buf.iter().take(values).map(|&v| i64::from(v)));
                Ok(values)
            }
            IntColumn::I64(r, buf) => {
                buf.clear();
                let (_, values, _) = r.read_records(n, Some(&mut *defs), None, buf)?;
                out.extend_from_slice(&buf[..values]);
                Ok(values)
            }
        }
    }
}

/// Streams events from a Parquet table. `t` is in the declared unit (default µs).
pub struct ParquetReader {
    file: SerializedFileReader<File>,
    check: EventCheck,
    info: StreamInfo,
    /// Column indices of t, x, y, p.
    columns: [usize; 4],
    names: [String; 4],
    row_group: usize,
    current: Option<[IntColumn; 4]>,
    /// Rows of the file consumed so far (for error locations).
    row: u64,
    bufs: [Vec<i64>; 4],
    defs: Vec<i16>,
}

fn find_column(names: &[String], wanted: &[&str]) -> Option<usize> {
    names
        .iter()
        .position(|n| wanted.iter().any(|w| n.eq_ignore_ascii_case(w)))
}

impl ParquetReader {
    /// Opens a Parquet file and locates its t/x/y/p columns.
    pub fn open(path: &Path, opts: &OpenOptions) -> Result<Self, FormatError> {
        let ctx = Ctx::new(path, Format::Parquet);
        let file = File::open(path).map_err(|e| ctx.io(e))?;
        let reader = SerializedFileReader::new(file)
            .map_err(|e| ctx.corrupt(0, format!("not a readable Parquet file: {e}")))?;
        let schema = reader.metadata().file_metadata().schema_descr_ptr();
        let names: Vec<String> = (0..schema.num_columns())
            .map(|i| schema.column(i).name().to_string())
            .collect();
        let mut columns = [0usize; 4];
        for (slot, (wanted, label)) in [
            (&T_NAMES[..], "t"),
            (&X_NAMES[..], "x"),
            (&Y_NAMES[..], "y"),
            (&P_NAMES[..], "p"),
        ]
        .iter()
        .enumerate()
        {
            columns[slot] =
                find_column(&names, wanted).ok_or_else(|| FormatError::InvalidArgument {
                    path: path.to_path_buf(),
                    problem: format!(
                        "no {label} column ({}); the columns are [{}]",
                        wanted.join("/"),
                        names.join(", ")
                    ),
                })?;
            let desc = schema.column(columns[slot]);
            if desc.max_rep_level() > 0 {
                return Err(ctx.unsupported(format!("repeated column {:?}", desc.name())));
            }
            if desc.max_def_level() > 0
                && reader.metadata().row_groups().iter().any(|rg| {
                    rg.column(columns[slot])
                        .statistics()
                        .and_then(|s| s.null_count_opt())
                        .is_none_or(|n| n > 0)
                })
            {
                return Err(ctx.unsupported(format!(
                    "nullable column {:?} that may hold nulls (every event needs t, x, y and p)",
                    desc.name()
                )));
            }
        }
        let unit = match schema.column(columns[0]).logical_type_ref() {
            Some(LogicalType::Timestamp { unit, .. }) => match unit {
                PqUnit::MILLIS => TimeUnit::Ms,
                PqUnit::MICROS => TimeUnit::Us,
                PqUnit::NANOS => TimeUnit::Ns,
            },
            _ => opts.time_unit.unwrap_or(TimeUnit::Us),
        };
        let n_events = u64::try_from(reader.metadata().file_metadata().num_rows()).ok();
        let names = columns.map(|c| names[c].clone());
        Ok(Self {
            file: reader,
            check: EventCheck::new(ctx, opts.time_order, unit, opts.sensor),
            info: StreamInfo {
                time_unit: unit,
                sensor: opts.sensor,
                n_events,
                t_range: None,
            },
            columns,
            names,
            row_group: 0,
            current: None,
            row: 0,
            bufs: Default::default(),
            defs: Vec::new(),
        })
    }

    fn open_row_group(&mut self) -> Result<bool, FormatError> {
        if self.row_group >= self.file.num_row_groups() {
            return Ok(false);
        }
        let ctx = &self.check.ctx;
        let rg = self
            .file
            .get_row_group(self.row_group)
            .map_err(|e| ctx.corrupt(0, format!("row group {}: {e}", self.row_group)))?;
        let mut cols = Vec::with_capacity(4);
        for (slot, &c) in self.columns.iter().enumerate() {
            let r = rg.get_column_reader(c).map_err(|e| {
                ctx.corrupt(
                    0,
                    format!(
                        "row group {}, column {:?}: {e}",
                        self.row_group, self.names[slot]
                    ),
                )
            })?;
            cols.push(IntColumn::new(r, &self.names[slot], ctx)?);
        }
        let mut it = cols.into_iter();
        let (Some(a), Some(b), Some(c), Some(d)) = (it.next(), it.next(), it.next(), it.next())
        else {
            return Ok(false);
        };
        self.current = Some([a, b, c, d]);
        self.row_group += 1;
        Ok(true)
    }
}

impl EventSource for ParquetReader {
    type Error = FormatError;
    fn info(&self) -> &StreamInfo {
        &self.info
    }
    fn next_chunk(&mut self, out: &mut EventChunk, max: usize) -> Result<bool, FormatError> {
        out.clear();
        let max = max.max(1);
        while out.len() < max {
            if self.current.is_none() && !self.open_row_group()? {
                break;
            }
            let want = max - out.len();
            let Some(cols) = self.current.as_mut() else {
                break;
            };
            let mut counts = [0usize; 4];
            for (slot, col) in cols.iter_mut().enumerate() {
                counts[slot] = col
                    .read(want, &mut self.bufs[slot], &mut self.defs)
                    .map_err(|e| {
                        self.check.ctx.corrupt(
                            0,
                            format!(
                                "row group {}, column {:?}, near row {}: {e}",
                                self.row_group - 1,
                                self.names[slot],
                                self.row
                            ),
                        )
                    })?;
            }
            if counts.iter().any(|&c| c != counts[0]) {
                return Err(self.check.ctx.corrupt(
                    0,
                    format!(
                        "row group {}: columns t/x/y/p have different lengths {counts:?}",
                        self.row_group - 1
                    ),
                ));
            }
            if counts[0] == 0 {
                self.current = None;
                continue;
            }
            let [t, x, y, p] = &self.bufs;
            for i in 0..counts[0] {
                let row = self.row + i as u64;
                let bad = |what: &str, v: i64| {
                    self.check
                        .ctx
                        .corrupt(0, format!("row {row}: {what} = {v} is out of range"))
                };
                let xi = u16::try_from(x[i]).map_err(|_| bad("x", x[i]))?;
                let yi = u16::try_from(y[i]).map_err(|_| bad("y", y[i]))?;
                let pi = match p[i] {
                    1 => 1,
                    0 | -1 => 0,
                    v => return Err(bad("p", v)),
                };
                self.check
                    .accept(out, t[i], xi, yi, pi, 0)
                    .map_err(|e| at_row(e, row))?;
            }
            self.row += counts[0] as u64;
        }
        Ok(!out.is_empty())
    }
}

/// Parquet has no meaningful byte offset per event: name the row instead.
fn at_row(e: FormatError, row: u64) -> FormatError {
    match e {
        FormatError::BackwardsTime {
            path,
            format,
            index,
            previous,
            t,
            unit,
            ..
        } => FormatError::BackwardsTime {
            path: row_path(path, row),
            format,
            offset: 0,
            index,
            previous,
            t,
            unit,
        },
        FormatError::OutsideSensor {
            path,
            format,
            index,
            x,
            y,
            width,
            height,
            ..
        } => FormatError::OutsideSensor {
            path: row_path(path, row),
            format,
            offset: 0,
            index,
            x,
            y,
            width,
            height,
        },
        other => other,
    }
}

fn row_path(path: std::path::PathBuf, row: u64) -> std::path::PathBuf {
    std::path::PathBuf::from(format!("{} (row {row})", path.display()))
}

crate::check::impl_format_reader!(ParquetReader);
