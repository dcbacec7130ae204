//! Sampled edge-weight signals, held between samples.

use std::path::{Path, PathBuf};

use std::sync::Arc;

use inari::Interval;

use super::decimal::DecimalError;
use super::decimal::SmallDecimal;
use super::error::{excerpt, list_excerpt};
use super::weights::WeightTable;
use super::{parse_decimal, Decimal, InputError};

/// How a sample is extended to the next sample time.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Hold {
    /// Zero-order hold: `w(t) = w(t_i)` on `[t_i, t_{i+1})`.
    Zoh,
}

/// Edge weights `w_e(t)` sampled at `t_0 < … < t_{N−1}`, held until `t_N = end`.
#[derive(Clone, Debug)]
pub struct Signals {
    /// The CSV file, as resolved against the network file's folder.
    pub file: PathBuf,
    pub hold: Hold,
    /// Repeats with period `τ = t_N − t_0`.
    pub periodic: bool,
    /// Sample times `t_0 < … < t_{N−1}`, each enclosed exactly.
    pub times: Vec<Decimal>,
    /// `t_N`: when the last sample stops holding.
    pub end: Decimal,
    /// `h_i = t_{i+1} − t_i`, `i = 0 … N−1`, enclosed (see [`segment_lengths`]).
    pub lengths: Vec<Interval>,
    /// `weights[i][e]` encloses every admissible value of `w_e` on `[t_i, t_{i+1})`: the decimal's
    /// exact value, widened by the uncertainty band (`lo`/`hi` columns or a relative band).
    /// Every lower end is ≥ 0.
    /// Its nominal weights (nearest binary64 of the file's value, or the band's midpoint) are
    /// used only to *propose* (trees, windows, metrics), never to prove.
    pub weights: Arc<WeightTable>,
    /// Relative band from `[signals] uncertainty`, if any (already applied to `weights`).
    pub uncertainty: Option<Decimal>,
}

impl Signals {
    /// Number of samples `N`.
    pub fn len(&self) -> usize {
        self.times.len()
    }

    pub fn is_empty(&self) -> bool {
        self.times.is_empty()
    }
}

/// The samples of a signals CSV as read, before the network file's `[signals]` settings
/// (end time, relative band) are applied. Columns are in the graph's edge order.
#[derive(Clone, Debug)]
pub struct Samples {
    /// Sample times `t_0 < … < t_{N−1}`; consecutive enclosures are disjoint and increasing.
    pub times: Vec<Decimal>,
    /// `weights[i][e]`: the exact value of the cell (or the hull `[lo, hi]`), lower end ≥ 0.
    /// Its nominal values: the nearest binary64 of each cell (or the midpoint of `lo` and
    /// `hi`), never negative.
    pub weights: WeightTable,
    /// True when the file gave `<edge>_lo,<edge>_hi` columns for at least one edge.
    pub banded: bool,
    /// 1-based line of each sample row (for messages about `times[i]`).
    pub lines: Vec<usize>,
    /// Each time's numeral as an exact small decimal, when it is one (for exact segment
    /// lengths, see [`segment_lengths`]).
    pub exact_times: Vec<Option<SmallDecimal>>,
}

/// Lower-case hex SHA-256 of `bytes`.
pub fn sha256_hex(bytes: &[u8]) -> String {
    use sha2::{Digest, Sha256};
    hex(&Sha256::digest(bytes))
}

/// `bytes` in lower-case hex, two digits per byte (the one hex formatter of the crate: input
/// digests in certificates and in `check`).
pub fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

/// Parses a signals CSV (`bytes`, named `file` in errors) for a graph whose edges are called
/// `edges`, in order.
///
/// The header has a column `t` and, for each edge `e`, either one column `e` or the two
/// columns `e_lo,e_hi` (chosen edge by edge), every column once, in any order. Every row has as many cells as the
/// header; cells are decimals (surrounding blanks ignored), weights non-negative and finite,
/// `t` strictly increasing *as enclosures* (`inf t_{i+1} > sup t_i`), `lo ≤ hi`. At least one
/// sample. Blank lines are skipped. Errors name the line (and the column by its header name).
pub fn parse_samples(file: &Path, bytes: &[u8], edges: &[String]) -> Result<Samples, InputError> {
    parse_samples_from(file, bytes, edges, u64::MAX, bytes.len() as u64)
}

/// [`parse_samples`] from a stream (read once, in one pass, never held whole in memory),
/// refusing a row beyond the first `max_samples` (exit 2, naming its line and the limit
/// `samples`) before it is stored. `size_hint` (the file's length, if known) only sizes the
/// tables up front, so that large files do not regrow them.
pub fn parse_samples_from<R: std::io::Read + Send>(
    file: &Path,
    source: R,
    edges: &[String],
    max_samples: u64,
    size_hint: u64,
) -> Result<Samples, InputError> {
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .trim(csv::Trim::All)
        .from_reader(LineLog::new(source));
    let (names, header_line, layout) = read_header(&mut reader, file, edges)?;
    let mut out = Samples {
        times: Vec::new(),
        weights: WeightTable::new(edges.len()),
        banded: layout.banded,
        lines: Vec::new(),
        exact_times: Vec::new(),
    };
    // Rows are split off the stream in batches; the cells of a batch are parsed in parallel
    // (rayon), then checked and stored in file order, so the first error in the file is the
    // one reported, whatever the number of threads.
    let row = RowParser {
        file,
        names: &names,
        layout: &layout,
    };
    let mut rows = RowBatches {
        file,
        header_line,
        columns: names.len(),
        max_samples,
        first_row_bytes: None,
        pending: None,
        at_end: false,
    };
    let mut batch: Vec<(csv::ByteRecord, usize)> = Vec::with_capacity(ROW_BATCH);
    rows.fill(&mut reader, &mut batch, 0)?;
    if !batch.is_empty() {
        // Room for the rows the file's size suggests at the first row's length (the
        // tables still grow if the rows are shorter), so a large file is not regrown.
        let rows = (size_hint / rows.first_row_bytes.unwrap_or(1)).min(max_samples);
        let rows = usize::try_from(rows).unwrap_or(0);
        out.weights.reserve_rows(rows);
        out.times.reserve(rows);
        out.lines.reserve(rows);
        out.exact_times.reserve(rows);
    }
    // The next batch is read (and hashed) while this one is parsed: reading is sequential,
    // parsing parallel, and the two overlap. An error among this batch's rows comes before
    // any in the next, so it is the one reported.
    let mut next: Vec<(csv::ByteRecord, usize)> = Vec::with_capacity(ROW_BATCH);
    while !rows.at_end {
        let stored = out.times.len() + batch.len();
        let (filled, kept) = rayon::join(
            || rows.fill(&mut reader, &mut next, stored),
            || store_batch(&mut out, &row, &batch),
        );
        kept?;
        filled?;
        std::mem::swap(&mut batch, &mut next);
    }
    store_batch(&mut out, &row, &batch)?;
    if let Some(e) = rows.pending {
        return Err(e);
    }
    if out.times.is_empty() {
        return Err(InputError::file(
            file,
            "no samples: expected at least one row after the header",
        ));
    }
    Ok(out)
}

/// A CSV error, located at its line when the reader knows it.
fn csv_error(file: &Path, e: csv::Error) -> InputError {
    match e.position() {
        Some(p) => InputError::line(
            file,
            p.line() as usize,
            None,
            format!("unreadable CSV: {e}"),
        ),
        None => InputError::file(file, format!("unreadable CSV: {e}")),
    }
}

/// The header row: the column names, its line, and the layout of time, weight and band
/// columns it gives for `edges` (an error names the column).
fn read_header<R: std::io::Read>(
    reader: &mut csv::Reader<LineLog<R>>,
    file: &Path,
    edges: &[String],
) -> Result<(Vec<String>, usize, Layout), InputError> {
    let mut header = csv::ByteRecord::new();
    if !reader
        .read_byte_record(&mut header)
        .map_err(|e| csv_error(file, e))?
    {
        return Err(InputError::file(
            file,
            "the file is empty; expected a header row `t,<edge names>`",
        ));
    }

    let header_line = reader.get_ref().line_of(&header, 1);
    let mut names = Vec::with_capacity(header.len());
    for (k, cell) in header.iter().enumerate() {
        let s = std::str::from_utf8(cell).map_err(|_| {
            InputError::line(
                file,
                header_line,
                None,
                format!("header column {} is not valid UTF-8", k + 1),
            )
        })?;
        names.push(s.to_string());
    }
    let layout = Layout::from_header(&names, edges).map_err(|(k, msg)| {
        let col = k.and_then(|k| {
            reader
                .get_ref()
                .header_columns(header_line)?
                .get(k)
                .copied()
        });
        InputError::line(file, header_line, col, msg)
    })?;
    Ok((names, header_line, layout))
}

/// Splits rows off the stream in batches of at most [`ROW_BATCH`], skipping blank lines;
/// stops at the end, or before a row beyond the limit `samples` or with the wrong number of
/// columns (that error is `pending`, reported after the rows before it are checked).
struct RowBatches<'a> {
    file: &'a Path,
    header_line: usize,
    columns: usize,
    max_samples: u64,
    /// The first row's length in bytes (for the tables' initial room).
    first_row_bytes: Option<u64>,
    pending: Option<InputError>,
    at_end: bool,
}

impl RowBatches<'_> {
    /// Replaces `batch` by the next rows with their lines (`stored` rows are already kept).
    fn fill<R: std::io::Read>(
        &mut self,
        reader: &mut csv::Reader<LineLog<R>>,
        batch: &mut Vec<(csv::ByteRecord, usize)>,
        stored: usize,
    ) -> Result<(), InputError> {
        let (file, max_samples) = (self.file, self.max_samples);
        batch.clear();
        while batch.len() < ROW_BATCH {
            let mut rec = csv::ByteRecord::new();
            if !reader
                .read_byte_record(&mut rec)
                .map_err(|e| csv_error(file, e))?
            {
                self.at_end = true;
                break;
            }
            let line = reader
                .get_ref()
                .line_of(&rec, self.header_line + stored + batch.len() + 1);
            if rec.len() == 1 && rec.get(0).is_some_and(|c| c.is_empty()) {
                continue; // a line holding only blanks
            }
            if self.first_row_bytes.is_none() {
                let start = rec.position().map_or(0, |p| p.byte());
                self.first_row_bytes = Some(reader.position().byte().saturating_sub(start).max(1));
            }
            if (stored + batch.len()) as u64 >= max_samples {
                self.pending = Some(InputError::line(
                    file,
                    line,
                    None,
                    format!(
                        "more than {max_samples} samples, the limit samples; raise it with \
                         --limit samples=N if this work is really wanted"
                    ),
                ));
            } else if rec.len() != self.columns {
                self.pending = Some(InputError::line(
                    file,
                    line,
                    None,
                    format!(
                        "expected {} columns as in the header, found {}",
                        self.columns,
                        rec.len()
                    ),
                ));
            }
            if self.pending.is_some() {
                self.at_end = true;
                break;
            }
            batch.push((rec, line));
        }
        Ok(())
    }
}

/// Parses a batch's cells in parallel, then checks (times strictly increasing) and stores
/// the rows in file order: the first error in the file is the one reported.
fn store_batch(
    out: &mut Samples,
    row: &RowParser<'_>,
    batch: &[(csv::ByteRecord, usize)],
) -> Result<(), InputError> {
    let (file, layout) = (row.file, row.layout);
    let parsed: Vec<_> = {
        use rayon::prelude::*;
        batch
            .par_iter()
            .map(|(rec, line)| {
                // The record's bytes checked as UTF-8 once (its cells are cut at ASCII
                // delimiters, so each is then a `str` too); cell by cell only to name a
                // column that is not.
                let all = std::str::from_utf8(rec.as_slice()).ok();
                let exact = rec
                    .range(layout.t)
                    .and_then(|r| all.map(|a| &a[r]))
                    .and_then(SmallDecimal::parse);
                (
                    row.time(rec, all, *line),
                    exact,
                    row.weights(rec, all, *line),
                )
            })
            .collect()
    };
    for ((rec, line), (t, exact, w)) in batch.iter().zip(parsed) {
        let t = t?;
        if let (Some(prev), Some(&prev_line)) = (out.times.last(), out.lines.last()) {
            if t.enclosure.inf() <= prev.enclosure.sup() {
                return Err(InputError::line(
                    file,
                    *line,
                    None,
                    format!(
                        "t = {} is not strictly after t = {} at line {prev_line}; \
                             times must increase strictly (distinctly, at binary64 precision)",
                        cell_text(rec, layout.t),
                        prev.nearest,
                    ),
                ));
            }
        }
        let (w, nom) = w?;
        out.times.push(t);
        out.weights.push_row(&w, &nom);
        out.lines.push(*line);
        out.exact_times.push(exact);
    }
    Ok(())
}

/// The lengths `h_i = t_{i+1} − t_i` of the held segments (`t_N` = `end`), enclosed: the
/// exact decimal difference of the two numerals enclosed by one ulp when both are small
/// decimals ([`SmallDecimal`]), intersected with the difference of the enclosures (both
/// contain `h_i`); just that difference otherwise; clamped at ≥ 0 (times increase). Exact
/// differences keep sums of many segments tight: `Σ h_i` stays within a few ulps of
/// `t_N − t_0`, where differences of enclosures would add up two ulps of `t` per segment.
pub fn segment_lengths(
    times: &[Decimal],
    exact: &[Option<SmallDecimal>],
    end: Decimal,
    end_exact: Option<SmallDecimal>,
) -> Vec<Interval> {
    let n = times.len();
    (0..n)
        .map(|i| {
            let (b, b_exact) = if i + 1 < n {
                (times[i + 1], exact.get(i + 1).copied().flatten())
            } else {
                (end, end_exact)
            };
            let diff = b.enclosure - times[i].enclosure;
            let tight = exact
                .get(i)
                .copied()
                .flatten()
                .zip(b_exact)
                .and_then(|(a, b)| b.minus(a)?.enclose())
                .map(|d| d.enclosure.intersection(diff))
                .filter(|d| !d.is_empty())
                .unwrap_or(diff);
            clamp_nonneg(tight)
        })
        .collect()
}

/// Rows parsed per batch (see [`parse_samples_from`]).
const ROW_BATCH: usize = 256;

/// Parses the cells of one row (shared by the threads of a batch).
struct RowParser<'a> {
    file: &'a Path,
    names: &'a [String],
    layout: &'a Layout,
}

impl RowParser<'_> {
    /// Cell `k` of `rec` (at `line`) as a time or weight.
    /// `all`: the record's bytes as a `str`, when they are valid UTF-8.
    fn cell(
        &self,
        rec: &csv::ByteRecord,
        all: Option<&str>,
        line: usize,
        k: usize,
    ) -> Result<Decimal, InputError> {
        let text = match (all, rec.range(k)) {
            (Some(all), Some(r)) => &all[r],
            (Some(_), None) => "",
            (None, _) => std::str::from_utf8(rec.get(k).unwrap_or_default()).map_err(|_| {
                InputError::line(
                    self.file,
                    line,
                    None,
                    format!("column `{}` is not valid UTF-8", excerpt(&self.names[k])),
                )
            })?,
        };
        parse_cell(text, k == self.layout.t).map_err(|msg| {
            InputError::line(
                self.file,
                line,
                None,
                format!("column `{}`: {msg}", excerpt(&self.names[k])),
            )
        })
    }

    /// The row's time.
    fn time(
        &self,
        rec: &csv::ByteRecord,
        all: Option<&str>,
        line: usize,
    ) -> Result<Decimal, InputError> {
        self.cell(rec, all, line, self.layout.t)
    }

    /// The row's weight enclosures and nominal weights, in edge order.
    #[allow(clippy::type_complexity)]
    fn weights(
        &self,
        rec: &csv::ByteRecord,
        all: Option<&str>,
        line: usize,
    ) -> Result<(Vec<Interval>, Vec<f64>), InputError> {
        let edges = self.layout.cols.len();
        let mut w = Vec::with_capacity(edges);
        let mut nom = Vec::with_capacity(edges);
        for cols in &self.layout.cols {
            match *cols {
                Cols::One(k) => {
                    let d = self.cell(rec, all, line, k)?;
                    w.push(clamp_nonneg(d.enclosure));
                    nom.push(d.nearest.max(0.0) + 0.0);
                }
                Cols::LoHi(klo, khi) => {
                    let (lo, hi) = (
                        self.cell(rec, all, line, klo)?,
                        self.cell(rec, all, line, khi)?,
                    );
                    // Rounding to nearest is monotone, so nearest(lo) > nearest(hi) proves
                    // lo > hi; when the nearest values tie, the hull below still holds both.
                    if lo.nearest > hi.nearest {
                        return Err(InputError::line(
                            self.file,
                            line,
                            None,
                            format!(
                                "column `{}` = {} is above column `{}` = {}; need lo ≤ hi",
                                excerpt(&self.names[klo]),
                                cell_text(rec, klo),
                                excerpt(&self.names[khi]),
                                cell_text(rec, khi)
                            ),
                        ));
                    }
                    let hull = lo.enclosure.convex_hull(hi.enclosure);
                    w.push(clamp_nonneg(hull));
                    nom.push((0.5 * lo.nearest + 0.5 * hi.nearest).max(0.0) + 0.0);
                }
            }
        }
        Ok((w, nom))
    }
}

/// Widens a non-negative weight `w` by the relative band `r ≥ 0` to `[w(1−r), w(1+r)]`, with
/// outward rounding (inari) and the lower end clamped at 0.
pub fn relative_band(w: Interval, r: Interval) -> Interval {
    let one = Interval::try_from((1.0, 1.0)).expect("point");
    let r = clamp_nonneg(r);
    let lo = (w * (one - r)).inf().max(0.0);
    let hi = (w * (one + r)).sup();
    Interval::try_from((lo, hi.max(lo))).unwrap_or(w)
}

/// Intersects an enclosure of a non-negative value with `[0, ∞)`.
fn clamp_nonneg(x: Interval) -> Interval {
    if x.inf() < 0.0 {
        Interval::try_from((0.0, x.sup().max(0.0))).unwrap_or(x)
    } else {
        x
    }
}

/// Is the decimal `d` certainly negative (its exact value below zero)? A numeral that
/// underflowed to `-0.0` without being zero counts as negative.
pub fn is_negative(d: &Decimal) -> bool {
    d.enclosure.sup() < 0.0
        || (d.nearest == 0.0 && d.nearest.is_sign_negative() && !d.enclosure.is_singleton())
}

/// The largest magnitude a time or weight may have: far beyond any physical signal, and small
/// enough that sums over the samples and products with the gain stay finite in binary64.
pub const MAX_MAGNITUDE: f64 = 1e100;

/// Parses one cell; weights (not `time`) must be non-negative.
fn parse_cell(text: &str, time: bool) -> Result<Decimal, String> {
    let what = if time { "time" } else { "weight" };
    let d = match parse_decimal(text) {
        Ok(d) => d,
        Err(e) => return Err(cell_error(text, what, e)),
    };
    if !time && is_negative(&d) {
        return Err(format!(
            "weight `{}` is negative; weights must be ≥ 0",
            excerpt(text)
        ));
    }
    if d.nearest.abs() > MAX_MAGNITUDE {
        return Err(format!(
            "`{}` is too large: {what}s must be at most 1e100 in magnitude (rescale the \
             signals or the gain), so that integrals and transition matrices stay finite",
            excerpt(text)
        ));
    }
    Ok(d)
}

/// Why a cell that [`parse_decimal`] refused is not a time or weight (`what`).
fn cell_error(text: &str, what: &str, e: DecimalError) -> String {
    let bare = text
        .trim()
        .trim_start_matches(['+', '-'])
        .to_ascii_lowercase();
    if bare == "nan" {
        return format!("NaN is not a {what}; expected a decimal");
    }
    if bare == "inf" || bare == "infinity" {
        return format!("an infinite {what} is not allowed; expected a finite decimal");
    }
    match e {
        DecimalError::NotANumber if text.is_empty() => {
            format!("empty cell; expected a {what} (a decimal number)")
        }
        DecimalError::NotANumber => format!(
            "`{}` is not a number; expected a {what} (a decimal number)",
            excerpt(text)
        ),
        DecimalError::NotFinite => format!(
            "`{}` overflows binary64: the {what} must be finite",
            excerpt(text)
        ),
    }
}

/// Cell `k` of `rec` as an excerpt for a message.
fn cell_text(rec: &csv::ByteRecord, k: usize) -> String {
    excerpt(&String::from_utf8_lossy(rec.get(k).unwrap_or_default()))
}

/// A reader that notes where lines end as the CSV parser pulls bytes through it, so that
/// records can be given their line numbers without holding the file (the parser's own
/// position of a record that follows blank lines points at the first blank line, so records
/// are located by their first byte): the offsets of every
/// `\n` and of every `\n` or `\r` (a few bytes per line), and the file's first bytes (for the
/// columns of the header's cells).
struct LineLog<R> {
    inner: R,
    offset: u64,
    newlines: Vec<u64>,
    terminators: Vec<u64>,
    head: Vec<u8>,
    at_end: bool,
}

/// How many leading bytes [`LineLog`] keeps for header messages.
const HEAD_BYTES: usize = 1 << 20;

impl<R: std::io::Read> std::io::Read for LineLog<R> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let n = self.inner.read(buf)?;
        if n == 0 && !buf.is_empty() {
            self.at_end = true;
        }
        for i in memchr::memchr2_iter(b'\n', b'\r', &buf[..n]) {
            let at = self.offset + i as u64;
            self.terminators.push(at);
            if buf[i] == b'\n' {
                self.newlines.push(at);
            }
        }
        let keep = HEAD_BYTES.saturating_sub(self.head.len()).min(n);
        self.head.extend_from_slice(&buf[..keep]);
        self.offset += n as u64;
        Ok(n)
    }
}

impl<R> LineLog<R> {
    fn new(inner: R) -> Self {
        LineLog {
            inner,
            offset: 0,
            newlines: Vec::new(),
            terminators: Vec::new(),
            head: Vec::new(),
            at_end: false,
        }
    }

    /// The 1-based line where `rec` starts (its first byte that is not a line terminator);
    /// `fallback` when the parser gave no position.
    fn line_of(&self, rec: &csv::ByteRecord, fallback: usize) -> usize {
        let Some(pos) = rec.position() else {
            return fallback;
        };
        let mut at = pos.byte();
        while self.terminators.binary_search(&at).is_ok() {
            at += 1;
        }
        1 + self.newlines.partition_point(|&nl| nl < at)
    }

    /// [`cell_columns`] of line `line` when the kept head holds that whole line.
    fn header_columns(&self, line: usize) -> Option<Vec<usize>> {
        let whole = self.newlines.len() >= line && self.newlines[line - 1] < self.head.len() as u64
            || self.at_end && self.offset as usize <= HEAD_BYTES;
        whole.then(|| cell_columns(&self.head, line)).flatten()
    }
}

#[derive(Clone, Copy)]
enum Cols {
    One(usize),
    LoHi(usize, usize),
}

/// Which CSV columns hold the time and which hold each edge.
struct Layout {
    /// The column of `t`.
    t: usize,
    cols: Vec<Cols>,
    /// Some edge has a `_lo`/`_hi` pair.
    banded: bool,
}

/// A header problem: the message and the 0-based column it is about, if one.
type HeaderError = (Option<usize>, String);

impl Layout {
    /// The header's layout: a column `t` anywhere, and for each edge `e` either one column
    /// `e` or the two columns `e_lo`, `e_hi` (any positions, chosen edge by edge). A column
    /// named like an edge is that edge's plain column, before it is read as `<edge>_lo`.
    fn from_header(names: &[String], edges: &[String]) -> Result<Layout, HeaderError> {
        no_duplicate_column(names)?;
        let t = names.iter().position(|c| c == "t");
        let mut used = vec![false; names.len()];
        if let Some(k) = t {
            used[k] = true;
        }
        let mut cols = Vec::with_capacity(edges.len());
        let mut missing: Vec<&str> = Vec::new();
        if t.is_none() {
            missing.push("t");
        }
        // Per edge: one plain column or a whole pair, not both, not half a pair.
        let mut conflict: Option<HeaderError> = None;
        for e in edges {
            let (found, columns) = edge_columns(names, edges, e);
            for k in columns {
                used[k] = true;
            }
            match found {
                EdgeCols::Found(c) => cols.push(c),
                EdgeCols::Missing => missing.push(e),
                EdgeCols::Conflict(c) => {
                    conflict.get_or_insert(c);
                }
            }
        }
        if let Some(c) = conflict {
            return Err(c);
        }
        columns_match(names, &missing, &used)?;
        let banded = cols.iter().any(|c| matches!(c, Cols::LoHi(..)));
        Ok(Layout {
            t: t.expect("checked"),
            cols,
            banded,
        })
    }
}

/// Refuses a header that names a column twice.
fn no_duplicate_column(names: &[String]) -> Result<(), HeaderError> {
    for (k, c) in names.iter().enumerate() {
        if let Some(j) = names[..k].iter().position(|d| d == c) {
            return Err((
                Some(k),
                format!(
                    "column `{}` appears more than once in the header (columns {} and {}); \
                     give each column once",
                    excerpt(c),
                    j + 1,
                    k + 1
                ),
            ));
        }
    }
    Ok(())
}

/// What the header gives for one edge.
enum EdgeCols {
    Found(Cols),
    Missing,
    Conflict(HeaderError),
}

/// The columns of edge `e`: a plain column `e`, or both `e_lo` and `e_hi` (which count as
/// `e`'s band only when they are not themselves edges' names); a plain column with a band
/// column, or half a pair, is a conflict. Also every column it claims.
fn edge_columns(names: &[String], edges: &[String], e: &str) -> (EdgeCols, Vec<usize>) {
    let index = |name: &str| names.iter().position(|c| c == name);
    let plain = index(e);
    let (lo_name, hi_name) = (format!("{e}_lo"), format!("{e}_hi"));
    let band = |n: &str| index(n).filter(|_| !edges.iter().any(|d| d == n));
    let (lo, hi) = (band(&lo_name), band(&hi_name));
    let claimed = [plain, lo, hi].into_iter().flatten().collect();
    let found = match (plain, lo, hi) {
        (Some(k), None, None) => EdgeCols::Found(Cols::One(k)),
        (None, Some(kl), Some(kh)) => EdgeCols::Found(Cols::LoHi(kl, kh)),
        (None, None, None) => EdgeCols::Missing,
        (Some(k), l, h) => {
            // `l` or `h` is set (the plain-only case matched above).
            let (kb, nb) = match l {
                Some(kl) => (kl, &lo_name),
                None => (h.unwrap_or(k), &hi_name),
            };
            EdgeCols::Conflict((
                Some(k.max(kb)),
                format!(
                    "edge `{e}` has both a plain column `{e}` and a band column `{nb}`: \
                         give one column {e}, or both {lo_name} and {hi_name}, not both",
                    e = excerpt(e),
                    nb = excerpt(nb),
                    lo_name = excerpt(&lo_name),
                    hi_name = excerpt(&hi_name),
                ),
            ))
        }
        (None, Some(k), None) | (None, None, Some(k)) => {
            let (have, lack) = if lo.is_some() {
                (&lo_name, &hi_name)
            } else {
                (&hi_name, &lo_name)
            };
            EdgeCols::Conflict((
                Some(k),
                format!(
                    "{} without {}: give both {} and {}, or one column {}",
                    excerpt(have),
                    excerpt(lack),
                    excerpt(&lo_name),
                    excerpt(&hi_name),
                    excerpt(e)
                ),
            ))
        }
    };
    (found, claimed)
}

/// Refuses a header with a missing column (`t` or an edge's) or a column no edge claims,
/// naming them.
fn columns_match(names: &[String], missing: &[&str], used: &[bool]) -> Result<(), HeaderError> {
    let unexpected: Vec<usize> = (0..names.len()).filter(|&k| !used[k]).collect();
    if !missing.is_empty() || !unexpected.is_empty() {
        let mut parts = Vec::new();
        if !missing.is_empty() {
            parts.push(format!("missing {}", list_excerpt(missing.iter().copied())));
        }
        if !unexpected.is_empty() {
            parts.push(format!(
                "unexpected {}",
                list_excerpt(unexpected.iter().map(|&k| names[k].as_str()))
            ));
        }
        return Err((
            unexpected.first().copied(),
            format!(
                "header columns do not match the edges ({}); expected `t` and, per edge, \
                 `<edge>` or `<edge>_lo,<edge>_hi`",
                parts.join("; ")
            ),
        ));
    }
    Ok(())
}

/// The 1-based character column where each cell of line `line` (1-based) of `bytes` starts,
/// when the line is plain (no quotes, valid UTF-8; a byte-order mark is not counted).
fn cell_columns(bytes: &[u8], line: usize) -> Option<Vec<usize>> {
    let text = bytes.split(|&b| b == b'\n').nth(line.checked_sub(1)?)?;
    let text = std::str::from_utf8(text).ok()?;
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    if text.contains('"') {
        return None;
    }
    let mut out = vec![1];
    let mut col = 1;
    for ch in text.chars() {
        col += 1;
        if ch == ',' {
            out.push(col);
        }
    }
    Some(out)
}
