//! Input fuzz: random bytes and structured garbage in `network.toml` and `weights.csv` →
//! `certify` either accepts (the edit left a valid input) or returns an input error (exit 2)
//! that names the file and a line or a field — never a panic.
//!
//! The bases are small valid inputs (3 agents, 4 samples), so a mutant that stays valid is
//! certified in about a millisecond. CI runs a fixed seed (4 000 inputs);
//! `PECERT_PROPTEST_CASES=N` runs N inputs in all, N/3 per fuzz test (README, "Long tests").

use crate::common;

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};

use proptest::prelude::*;
use proptest::test_runner::TestCaseError;

use common::{cases, prop_runner, temp};
use pecert::app::{certify, CertifyArgs};
use pecert::model::error::Location;

// ---------------------------------------------------------------------------------------------
// PENDING: garbage the generators leave out for now, with the defect and the fix that lets
// it in (the coordinator empties this list as the fixes merge, issue E).
//
// Issue E, defects 2 and 3: `certify` panics on `uncertainty = 1e308` or `end = 1e308`, and
// runs away (time or memory) on `end = 1e100`, sample times near 1e99, a window of 1e-320,
// a window ≥ 1e100 on periodic inputs, or `uncertainty = 1e10` — there is no magnitude limit
// on times, `end`, the window or the band yet. Fixed by the limits helper; then set
// `PENDING_MAGNITUDES` to `false` and these values join the pools of those fields.
const PENDING_MAGNITUDES: bool = false;

// NEW (found by this suite): a TOML syntax error whose `toml` message is empty — e.g. a
// network file that ends in `edges =` — is reported as `network.toml:4:8: ` with no words
// (crates/pecert-core/src/model/network.rs, `Source::toml_error`, uses `e.message()` alone). Fix: fall back to
// a description ("invalid TOML: expected a value") when the message is empty; then set this
// to `false`. While `true`, an empty message is tolerated only for a located network-file
// syntax error.
const PENDING_EMPTY_TOML_MESSAGE: bool = false;

/// Values out of range for times, `end`, `window` and `uncertainty` (see above).
const MAGNITUDES: &[&str] = &[
    "1e99",
    "1e100",
    "1.5e100",
    "1e300",
    "1.797e308",
    "1e-320",
    "4.9e-324",
    "1e10",
    "1e-300",
];

/// Number-like garbage: non-decimals, non-finite values, overflow, underflow, signs, other
/// notations, unicode digits, empty.
const NUMBERS: &[&str] = &[
    "NaN",
    "nan",
    "inf",
    "-inf",
    "+inf",
    "1e400",
    "-1e400",
    "1e-400",
    "-1",
    "-0",
    "0",
    "-0.0",
    "0x10",
    "1_000",
    "1,5",
    "٣",
    "１",
    "1e",
    "e5",
    ".5",
    "5.",
    "+.5",
    "",
    " ",
    "1.0.0",
    "--1",
    "1e+",
    "0.1e-2",
    "1E3",
    "7",
    "0.000001",
    "2.5",
    "1e100",
    "1.5e100",
    "1e101",
    "99999999999999999999",
    "\"1\"",
    "true",
    "[1]",
    "{a = 1}",
    "1 2",
    "½",
    "1e-5",
    "12345678901234567890.5",
];

/// A small valid network (3 agents, 3 edges, 4 samples).
const NETWORK: &str = r#"name = "fuzz"
gain = 1.5
nodes = ["a", "b", "c"]
edges = [["a", "b"], ["b", "c"], { name = "ac", head = "a", tail = "c" }]
[signals]
file = "w.csv"
hold = "zoh"
end = 2.0
periodic = true
[certify]
tree = ["e1", "e2"]
window = 2.0
"#;

const WEIGHTS: &str = "t,e1,e2,ac\n0,1,0.5,0\n0.5,0,1,0.25\n1,2,0,1\n1.5,0.5,0.5,0.5\n";

/// The same network with a band per sample and a finite horizon.
const NETWORK_BANDED: &str = r#"name = "fuzz-band"
gain = 0.5
nodes = 3
edges = [["1", "2"], ["2", "3"], ["1", "3"]]
[signals]
file = "w.csv"
end = 3
periodic = false
"#;

const WEIGHTS_BANDED: &str =
    "t,e1_lo,e1_hi,e2_lo,e2_hi,e3_lo,e3_hi\n0,0.9,1.1,0,0,1,1\n1,0.5,0.5,1,2,0,0.5\n2,1,1,1,1,0,0\n";

/// TOML keys (top level and in tables) whose values the structured fuzz replaces.
const TOML_KEYS: &[&str] = &[
    "name",
    "gain",
    "nodes",
    "edges",
    "file",
    "hold",
    "end",
    "periodic",
    "tree",
    "window",
    "uncertainty",
];

/// Keys whose values are times or the band (left out of the magnitude pool while pending).
fn magnitude_pending(key: &str) -> bool {
    PENDING_MAGNITUDES && matches!(key, "end" | "window" | "uncertainty" | "t")
}

/// One edit of a text file.
#[derive(Clone, Debug)]
enum Edit {
    /// Keep the first `n` bytes (at a char boundary).
    Truncate(usize),
    DeleteLine(usize),
    DuplicateLine(usize),
    SwapLines(usize, usize),
    /// Insert a line of garbage before line `i`.
    InsertLine(usize, String),
    /// Replace the value of TOML key `k` (index into [`TOML_KEYS`]) by garbage.
    TomlValue(usize, String),
    /// Replace CSV cell (row, column) by garbage (row 0 is the header).
    Cell(usize, usize, String),
    /// Drop CSV column `c` from every row, or only from the header.
    DropColumn(usize, bool),
    /// Duplicate CSV column `c`.
    DuplicateColumn(usize),
    /// Insert raw bytes at a position.
    Bytes(usize, Vec<u8>),
    /// Windows line ends, a byte-order mark, or a trailing blank line.
    Crlf,
    Bom,
    TrailingBlank,
}

fn garbage_value(key: &'static str) -> impl Strategy<Value = String> {
    let numbers = proptest::sample::select(NUMBERS).prop_map(str::to_string);
    let magnitudes = proptest::sample::select(MAGNITUDES).prop_map(str::to_string);
    let structured = prop_oneof![
        Just("\"\"".to_string()),
        Just("\"é ✓ 日本\"".to_string()),
        Just("[]".to_string()),
        Just("[[]]".to_string()),
        Just("{}".to_string()),
        Just("[\"e1\", \"e1\"]".to_string()),
        Just("[\"e9\"]".to_string()),
        Just("[[\"a\", \"a\"]]".to_string()),
        Just("[[\"a\", \"z\"]]".to_string()),
        Just("[[\"a\", \"b\", \"c\"]]".to_string()),
        Just("\"foh\"".to_string()),
        Just("\"../w.csv\"".to_string()),
        Just("\"/nonexistent/w.csv\"".to_string()),
        Just("\"network.toml\"".to_string()),
        Just("0".to_string()),
        Just("-5".to_string()),
        Just("1000001".to_string()),
        Just("9223372036854775807".to_string()),
        Just(format!("{}1{}", "[".repeat(200), "]".repeat(200))),
        Just(format!("{}1{}", "{a=".repeat(200), "}".repeat(200))),
        "[a-z0-9 \\[\\]{}\",.=é]{0,12}",
    ];
    if magnitude_pending(key) {
        prop_oneof![3 => numbers, 2 => structured].boxed()
    } else {
        prop_oneof![3 => numbers, 1 => magnitudes, 2 => structured].boxed()
    }
}

fn toml_edit() -> impl Strategy<Value = Edit> {
    prop_oneof![
        1 => (0usize..400).prop_map(Edit::Truncate),
        1 => (0usize..14).prop_map(Edit::DeleteLine),
        1 => (0usize..14).prop_map(Edit::DuplicateLine),
        1 => (0usize..14, 0usize..14).prop_map(|(a, b)| Edit::SwapLines(a, b)),
        1 => (0usize..14, "[a-z\\[\\]=\" .0-9é]{0,20}").prop_map(|(i, s)| Edit::InsertLine(i, s)),
        6 => (0..TOML_KEYS.len())
            .prop_flat_map(|k| (Just(k), garbage_value(TOML_KEYS[k])))
            .prop_map(|(k, v)| Edit::TomlValue(k, v)),
        1 => (0usize..400, proptest::collection::vec(any::<u8>(), 1..6)).prop_map(|(i, b)| Edit::Bytes(i, b)),
        1 => Just(Edit::Crlf),
        1 => Just(Edit::Bom),
        1 => Just(Edit::TrailingBlank),
    ]
}

fn csv_edit() -> impl Strategy<Value = Edit> {
    let cell = (0usize..5, 0usize..7).prop_flat_map(|(r, c)| {
        // Column 0 is the times.
        let v = if PENDING_MAGNITUDES {
            proptest::sample::select(NUMBERS)
                .prop_map(str::to_string)
                .boxed()
        } else {
            prop_oneof![
                proptest::sample::select(NUMBERS).prop_map(str::to_string),
                proptest::sample::select(MAGNITUDES).prop_map(str::to_string)
            ]
            .boxed()
        };
        (Just(r), Just(c), v)
    });
    prop_oneof![
        1 => (0usize..120).prop_map(Edit::Truncate),
        1 => (0usize..6).prop_map(Edit::DeleteLine),
        1 => (0usize..6).prop_map(Edit::DuplicateLine),
        1 => (0usize..6, 0usize..6).prop_map(|(a, b)| Edit::SwapLines(a, b)),
        1 => (0usize..6, "[0-9a-z,.\\-eé ]{0,16}").prop_map(|(i, s)| Edit::InsertLine(i, s)),
        6 => cell.prop_map(|(r, c, v)| Edit::Cell(r, c, v)),
        1 => (0usize..7, any::<bool>()).prop_map(|(c, h)| Edit::DropColumn(c, h)),
        1 => (0usize..7).prop_map(Edit::DuplicateColumn),
        1 => (0usize..120, proptest::collection::vec(any::<u8>(), 1..6)).prop_map(|(i, b)| Edit::Bytes(i, b)),
        1 => Just(Edit::Crlf),
        1 => Just(Edit::Bom),
        1 => Just(Edit::TrailingBlank),
    ]
}

fn apply(text: &[u8], e: &Edit) -> Vec<u8> {
    let s = String::from_utf8_lossy(text).into_owned();
    let mut lines: Vec<String> = s.lines().map(str::to_string).collect();
    let n = lines.len().max(1);
    let join = |l: &[String]| {
        let mut t = l.join("\n");
        t.push('\n');
        t.into_bytes()
    };
    match e {
        Edit::Truncate(k) => {
            let mut k = (*k).min(s.len());
            while !s.is_char_boundary(k) {
                k -= 1;
            }
            s[..k].as_bytes().to_vec()
        }
        Edit::DeleteLine(i) => {
            if !lines.is_empty() {
                lines.remove(i % n);
            }
            join(&lines)
        }
        Edit::DuplicateLine(i) => {
            if !lines.is_empty() {
                let l = lines[i % n].clone();
                lines.insert(i % n, l);
            }
            join(&lines)
        }
        Edit::SwapLines(a, b) => {
            if !lines.is_empty() {
                lines.swap(a % n, b % n);
            }
            join(&lines)
        }
        Edit::InsertLine(i, g) => {
            lines.insert(i % (lines.len() + 1), g.clone());
            join(&lines)
        }
        Edit::TomlValue(k, v) => {
            let key = TOML_KEYS[*k];
            for l in lines.iter_mut() {
                if l.starts_with(&format!("{key} =")) {
                    *l = format!("{key} = {v}");
                    return join(&lines);
                }
            }
            // Absent key: add it at the top level (or under the last table).
            lines.push(format!("{key} = {v}"));
            join(&lines)
        }
        Edit::Cell(r, c, v) => {
            if let Some(l) = lines.get_mut(r % n) {
                let mut cells: Vec<String> = l.split(',').map(str::to_string).collect();
                let m = cells.len();
                cells[c % m] = v.clone();
                *l = cells.join(",");
            }
            join(&lines)
        }
        Edit::DropColumn(c, header_only) => {
            for (i, l) in lines.iter_mut().enumerate() {
                if *header_only && i > 0 {
                    break;
                }
                let mut cells: Vec<&str> = l.split(',').collect();
                let m = cells.len();
                cells.remove(c % m);
                *l = cells.join(",");
            }
            join(&lines)
        }
        Edit::DuplicateColumn(c) => {
            for l in lines.iter_mut() {
                let mut cells: Vec<&str> = l.split(',').collect();
                let m = cells.len();
                let x = cells[c % m];
                cells.insert(c % m, x);
                *l = cells.join(",");
            }
            join(&lines)
        }
        Edit::Bytes(i, b) => {
            let mut t = text.to_vec();
            let k = (*i).min(t.len());
            t.splice(k..k, b.iter().copied());
            t
        }
        Edit::Crlf => s.replace('\n', "\r\n").into_bytes(),
        Edit::Bom => {
            let mut t = vec![0xef, 0xbb, 0xbf];
            t.extend_from_slice(text);
            t
        }
        Edit::TrailingBlank => {
            let mut t = text.to_vec();
            t.extend_from_slice(b"\n\n");
            t
        }
    }
}

/// Outcomes so far (all tests of this file): inputs still valid, inputs refused.
static VALID: AtomicUsize = AtomicUsize::new(0);
static REFUSED: AtomicUsize = AtomicUsize::new(0);

/// Which file the fuzz edits.
#[derive(Clone, Copy, Debug)]
enum Target {
    Network,
    Signals,
}

/// Writes the inputs, runs `certify` in-process, and judges the outcome.
fn judge(dir: &Path, network: &[u8], weights: &[u8], target: Target) -> Result<(), TestCaseError> {
    std::fs::create_dir_all(dir).unwrap();
    let net = dir.join("network.toml");
    let csv = dir.join("w.csv");
    std::fs::write(&net, network).unwrap();
    std::fs::write(&csv, weights).unwrap();
    let res = catch_unwind(AssertUnwindSafe(|| {
        certify(&CertifyArgs {
            network: net.clone(),
            ..Default::default()
        })
    }));
    let res = match res {
        Ok(r) => r,
        Err(p) => {
            let msg = p
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_default();
            return Err(TestCaseError::fail(format!(
                "certify panicked: {msg}\nnetwork.toml:\n{}\nw.csv:\n{}",
                String::from_utf8_lossy(network),
                String::from_utf8_lossy(weights)
            )));
        }
    };
    let Err(e) = res else {
        VALID.fetch_add(1, Ordering::Relaxed);
        return Ok(()); // still a valid input
    };
    REFUSED.fetch_add(1, Ordering::Relaxed);
    let text = e.to_string();
    // The file is one of the two inputs — or, when `signals.file` was edited, the file it
    // now names, which cannot be read.
    prop_assert!(
        e.file == net
            || e.file == csv
            || (matches!(target, Target::Network) && text.contains("cannot read")),
        "the error names no input file: {text}"
    );
    let located = match &e.location {
        Location::Line { .. } | Location::Field { .. } => true,
        // A whole-file error is only right when the file cannot be read at all (a missing
        // or unreadable file has no line), has no content to point into, or a whole-file
        // property fails (no window fits the horizon).
        Location::File => {
            text.contains("cannot read")
                || e.message.starts_with("the file is empty")
                || e.message.starts_with("no samples")
                || e.message.starts_with("no window fits the horizon")
        }
    };
    prop_assert!(
        located,
        "the error names neither a line nor a field: {text}"
    );
    let toml_syntax = e.file == net
        && matches!(
            e.location,
            Location::Line {
                column: Some(_),
                ..
            }
        );
    prop_assert!(
        !e.message.trim().is_empty() || (PENDING_EMPTY_TOML_MESSAGE && toml_syntax),
        "empty message: {text}"
    );
    Ok(())
}

fn fuzz(tag: &str, edits: impl Strategy<Value = Vec<Edit>>, target: Target, default_cases: u32) {
    let dir = temp(tag);
    let mut runner = prop_runner(cases(default_cases, 3));
    runner
        .run(&(any::<bool>(), edits), |(banded, edits)| {
            let (mut n, mut w) = if banded {
                (
                    NETWORK_BANDED.as_bytes().to_vec(),
                    WEIGHTS_BANDED.as_bytes().to_vec(),
                )
            } else {
                (NETWORK.as_bytes().to_vec(), WEIGHTS.as_bytes().to_vec())
            };
            for e in &edits {
                match target {
                    Target::Network => n = apply(&n, e),
                    Target::Signals => w = apply(&w, e),
                }
            }
            judge(&dir, &n, &w, target)
        })
        .unwrap();
    let (v, r) = (
        VALID.load(Ordering::Relaxed),
        REFUSED.load(Ordering::Relaxed),
    );
    eprintln!("{tag}: so far {v} inputs still valid, {r} refused with a located error");
    assert!(r > 0, "the fuzz produced no bad input");
}

#[test]
fn structured_garbage_in_the_network_file() {
    fuzz(
        "fuzz-toml",
        proptest::collection::vec(toml_edit(), 1..4),
        Target::Network,
        1500,
    );
}

#[test]
fn structured_garbage_in_the_signals_file() {
    fuzz(
        "fuzz-csv",
        proptest::collection::vec(csv_edit(), 1..4),
        Target::Signals,
        1500,
    );
}

#[test]
fn random_bytes_as_either_file() {
    let dir = temp("fuzz-bytes");
    let mut runner = prop_runner(cases(1000, 3));
    let bytes = prop_oneof![
        proptest::collection::vec(any::<u8>(), 0..200),
        "[ -~\\n]{0,200}".prop_map(String::into_bytes),
    ];
    runner
        .run(&(any::<bool>(), bytes), |(as_network, b)| {
            if as_network {
                judge(&dir, &b, WEIGHTS.as_bytes(), Target::Network)
            } else {
                judge(&dir, NETWORK.as_bytes(), &b, Target::Signals)
            }
        })
        .unwrap();
}

#[test]
fn the_bases_are_valid() {
    for (n, w) in [(NETWORK, WEIGHTS), (NETWORK_BANDED, WEIGHTS_BANDED)] {
        let dir = temp("fuzz-bases");
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("network.toml"), n).unwrap();
        std::fs::write(dir.join("w.csv"), w).unwrap();
        let c = certify(&CertifyArgs {
            network: dir.join("network.toml"),
            ..Default::default()
        })
        .unwrap_or_else(|e| panic!("base refused: {e}"));
        assert!(c.certificate.rates.paper.is_some() || !c.certificate.notes.is_empty());
    }
}
