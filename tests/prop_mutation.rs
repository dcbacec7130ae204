//! Mutation suite: every leaf of a certificate, mutated, must be refused by `pecert check`
//! (exit 1 or 2 — never 0, never a panic, never a runaway) unless the mutant is provably
//! weaker than the original, or the field is informational; see [`numeric_rule`] and
//! [`other_rule`] for the reviewed table, by JSON path, of what counts as weaker.
//!
//! Bases: fresh certificates of the three fixtures (the paper's example with `--optimize`, so
//! the Lyapunov claim and the optimiser report are mutated too) and of a seeded random
//! network with an uncertainty band. Every mutant is checked by the `pecert` binary (exit
//! 101 = a panic), under a time and a memory limit.
//!
//! CI runs a fixed-seed sample of the mutants of every base; `PECERT_PROPTEST_CASES=N` runs
//! N/100 mutants of each fixed base (all of them, about 1 000 to 3 200, when N/100 exceeds
//! their number) and N/200 mutants of further random bases (README, "Long tests").

use crate::common;

use std::collections::BTreeMap;
use std::ffi::OsStr;
use std::path::{Path, PathBuf};
use std::time::Duration;

use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde_json::{json, Value};

use common::{cases, certify_out, run_bin, temp, Draw, Net};

// ---------------------------------------------------------------------------------------------
// PENDING: (path, mutation) classes whose *wrong* outcome this suite tolerates for now, each
// with the defect that causes it and the fix that will empty it. A pending mutant is still
// run; its outcome is reported, not asserted. The coordinator removes the entries as the
// fixes merge (issue E); everything not listed here must pass as-is.
//
// Each entry: (path glob, mutation-name glob, defect). Globs: `*` matches any run of
// characters.
const PENDING: &[(&str, &str, &str, &str)] = &[
    // Not a defect, a limit of the oracle: with an uncertainty band the writer's μ₁ lower end
    // (μ₂ upper end) comes from a bisection that stops at a 1e-9 relative gap, so a μ₁.lower
    // raised (μ₂.upper lowered) by 1e-9 relative can still be true and proved — the checker
    // rightly accepts a true claim. A move of 1e-3 must still be refused (not listed).
    (
        "random-*",
        "*/pe/mu1/lower",
        "up-1e-9",
        "stronger but still true: the banded μ₁ bisection stops at 1e-9",
    ),
    (
        "random-*",
        "*/pe/mu2/upper",
        "down-1e-9",
        "stronger but still true: the banded μ₂ bisection stops at 1e-9",
    ),
];

/// Mutants never run: they make the current checker run away (allocate or loop without
/// bound), which a test cannot contain cheaply. Issue E, defect 3 (resource limits) — the
/// limits helper bounds this work; the coordinator then removes this entry and the mutants
/// join the run (refusal expected: a grid of 1e300 windows is beyond any limit).
const SKIP_RUNAWAY: &[(&str, &str, &str)] = &[];

fn glob(pat: &str, s: &str) -> bool {
    let parts: Vec<&str> = pat.split('*').collect();
    if parts.len() == 1 {
        return pat == s;
    }
    let mut rest = s;
    for (i, p) in parts.iter().enumerate() {
        if i == 0 {
            let Some(r) = rest.strip_prefix(p) else {
                return false;
            };
            rest = r;
        } else if i == parts.len() - 1 {
            return rest.ends_with(p);
        } else {
            match rest.find(p) {
                Some(k) => rest = &rest[k + p.len()..],
                None => return false,
            }
        }
    }
    true
}

fn listed<'a>(list: &'a [(&str, &str, &str)], path: &str, m: &str) -> Option<&'a str> {
    list.iter()
        .find(|(p, k, _)| glob(p, path) && glob(k, m))
        .map(|(_, _, why)| *why)
}

fn pending(base: &str, path: &str, m: &str) -> Option<&'static str> {
    PENDING
        .iter()
        .find(|(b, p, k, _)| glob(b, base) && glob(p, path) && glob(k, m))
        .map(|(_, _, _, why)| *why)
}

// ---------------------------------------------------------------------------------------------
// Mutations.

/// One mutation of one place of the certificate JSON.
#[derive(Clone, Debug)]
enum Mut {
    /// Replace a number by `f(x)`; the name says which.
    Num(&'static str),
    /// Replace a string.
    Str(&'static str, String),
    /// A list edit.
    List(&'static str),
    /// Flip a bool.
    Flip,
    /// Remove the member (objects).
    Remove,
    /// Replace by null.
    Null,
    /// Replace by a value of another type.
    WrongType,
    /// Add an unknown member to an object.
    Unknown,
    /// Add the optional `assumptions.uncertainty` where it is absent.
    AddBand,
}

impl Mut {
    fn name(&self) -> String {
        match self {
            Mut::Num(n) => n.to_string(),
            Mut::Str(n, _) => format!("str-{n}"),
            Mut::List(n) => format!("list-{n}"),
            Mut::Flip => "flip".into(),
            Mut::Remove => "remove".into(),
            Mut::Null => "null".into(),
            Mut::WrongType => "wrong-type".into(),
            Mut::Unknown => "unknown-field".into(),
            Mut::AddBand => "add-band".into(),
        }
    }
}

const NUMERIC: &[&str] = &[
    "up-1e-9",
    "down-1e-9",
    "up-1e-3",
    "down-1e-3",
    "double",
    "neg",
    "zero",
    "huge",
    "tiny",
    "max",
    "plus-one",
    "minus-one",
];

fn num_mut(name: &str, x: f64) -> f64 {
    match name {
        "up-1e-9" => x + x.abs() * 1e-9,
        "down-1e-9" => x - x.abs() * 1e-9,
        "up-1e-3" => x + x.abs() * 1e-3,
        "down-1e-3" => x - x.abs() * 1e-3,
        "double" => x * 2.0,
        "neg" => -x,
        "zero" => 0.0,
        "huge" => 1e300,
        "tiny" => 1e-300,
        "max" => 1.797e308,
        "plus-one" => x + 1.0,
        "minus-one" => x - 1.0,
        _ => unreachable!("{name}"),
    }
}

/// Text edits that turn a true statement into another (usually false) one.
const PHRASES: &[(&str, &str)] = &[
    ("all real t₀ ≤ t", "all t_0 ≤ t₀ ≤ t ≤ t_N"),
    ("all t_0 ≤ t₀ ≤ t ≤ t_N", "all real t₀ ≤ t"),
    ("‖δ(t)‖₂", "‖x(t)‖₂"),
    ("‖x_T(t)‖₂", "‖x(t)‖₂"),
    ("≤ C", "≥ C"),
    (".lower", ".upper"),
    ("constant.upper", "constant.lower"),
    ("exp(−r", "exp(r"),
    (
        "every real window start t₀ (the signals repeat with period t_N − t_0)",
        "every window start t₀ in [t_0, t_N − T] (finite horizon)",
    ),
    (
        "every window start t₀ in [t_0, t_N − T] (finite horizon)",
        "every real window start t₀ (the signals repeat with period t_N − t_0)",
    ),
    ("network", "signals"),
    ("signals", "network"),
    ("zoh", "foh"),
];

/// Every mutation of the value at `path` (a JSON pointer) of `v`, given the certificate's
/// edge names (for tree-name swaps) and every string in the certificate by key (siblings).
fn mutations_at(
    v: &Value,
    path: &str,
    edges: &[String],
    strings: &BTreeMap<String, Vec<String>>,
) -> Vec<Mut> {
    let mut out = Vec::new();
    match v {
        Value::Number(n) => {
            let x = n.as_f64().unwrap();
            for m in NUMERIC {
                if (*m == "plus-one" || *m == "minus-one") && !n.is_u64() && !n.is_i64() {
                    continue;
                }
                if num_mut(m, x) != x {
                    out.push(Mut::Num(m));
                }
            }
            out.push(Mut::WrongType);
        }
        Value::String(s) => {
            let mut push = |name: &'static str, t: String| {
                if &t != s && !out.iter().any(|m| matches!(m, Mut::Str(_, u) if *u == t)) {
                    out.push(Mut::Str(name, t));
                }
            };
            push("empty", String::new());
            push("append", format!("{s}x"));
            push("truncate", s.chars().take(s.chars().count() / 2).collect());
            push(
                "unicode",
                format!("é{}", s.chars().skip(1).collect::<String>()),
            );
            for (a, b) in PHRASES {
                if s.contains(a) {
                    push("phrase", s.replacen(a, b, 1));
                }
            }
            if path.ends_with("/path") {
                // The same file by another spelling: an equivalent mutant.
                push("same-file", format!("./{s}"));
            }
            if path.ends_with("/sha256") {
                let mut c: Vec<char> = s.chars().collect();
                c[0] = if c[0] == '0' { '1' } else { '0' };
                push("digit", c.into_iter().collect());
            }
            if edges.contains(s) {
                if let Some(e) = edges.iter().find(|e| *e != s) {
                    push("other-edge", e.clone());
                }
            }
            let key = path.rsplit('/').next().unwrap_or("");
            if let Some(sibs) = strings.get(key) {
                for t in sibs.iter().take(3) {
                    push("sibling", t.clone());
                }
            }
            out.push(Mut::WrongType);
        }
        Value::Bool(_) => {
            out.push(Mut::Flip);
            out.push(Mut::WrongType);
        }
        Value::Array(a) => {
            if !a.is_empty() {
                out.push(Mut::List("drop-first"));
                out.push(Mut::List("dup-first"));
                out.push(Mut::List("append-last"));
                out.push(Mut::List("clear"));
            }
            if a.len() > 1 {
                out.push(Mut::List("drop-last"));
                if a[0] != a[1] {
                    out.push(Mut::List("swap-first-two"));
                }
            }
            out.push(Mut::WrongType);
        }
        Value::Object(o) => {
            out.push(Mut::Unknown);
            if path == "/assumptions" && !o.contains_key("uncertainty") {
                out.push(Mut::AddBand);
            }
        }
        Value::Null => {}
    }
    if !path.is_empty() && !path.ends_with(|c: char| c.is_ascii_digit()) {
        out.push(Mut::Remove);
        out.push(Mut::Null);
    }
    out
}

fn apply(v: &mut Value, path: &str, m: &Mut) {
    if let Mut::Remove = m {
        let (parent, key) = path.rsplit_once('/').unwrap();
        v.pointer_mut(parent)
            .and_then(Value::as_object_mut)
            .unwrap()
            .remove(key);
        return;
    }
    let t = v.pointer_mut(path).unwrap();
    match m {
        Mut::Num(name) => {
            let n = t.as_number().unwrap().clone();
            *t = if (*name == "plus-one" || *name == "minus-one") && n.is_u64() {
                let k = n.as_u64().unwrap() as i64;
                json!(if *name == "plus-one" { k + 1 } else { k - 1 })
            } else {
                json!(num_mut(name, n.as_f64().unwrap()))
            };
        }
        Mut::Str(_, s) => *t = json!(s),
        Mut::List(name) => {
            let a = t.as_array_mut().unwrap();
            match *name {
                "drop-first" => {
                    a.remove(0);
                }
                "drop-last" => {
                    a.pop();
                }
                "dup-first" => {
                    let x = a[0].clone();
                    a.insert(0, x);
                }
                "append-last" => {
                    let x = a[a.len() - 1].clone();
                    a.push(x);
                }
                "swap-first-two" => a.swap(0, 1),
                "clear" => a.clear(),
                _ => unreachable!(),
            }
        }
        Mut::Flip => *t = json!(!t.as_bool().unwrap()),
        Mut::Null => *t = Value::Null,
        Mut::WrongType => {
            *t = match t {
                Value::String(_) => json!(1.5),
                _ => json!("1.5"),
            }
        }
        Mut::Unknown => {
            t.as_object_mut()
                .unwrap()
                .insert("unexpected".into(), json!(1));
        }
        Mut::AddBand => {
            t.as_object_mut()
                .unwrap()
                .insert("uncertainty".into(), json!(0.01));
        }
        Mut::Remove => unreachable!(),
    }
}

/// Every (pointer, value) of the JSON tree, root first.
fn places(v: &Value, path: String, out: &mut Vec<(String, Value)>) {
    out.push((path.clone(), v.clone()));
    match v {
        Value::Object(o) => {
            for (k, x) in o {
                places(x, format!("{path}/{k}"), out);
            }
        }
        Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                places(x, format!("{path}/{i}"), out);
            }
        }
        _ => {}
    }
}

/// The path with every array index replaced by `*` (the rules match on this).
fn class(path: &str) -> String {
    path.split('/')
        .map(|s| {
            if !s.is_empty() && s.chars().all(|c| c.is_ascii_digit()) {
                "*"
            } else {
                s
            }
        })
        .collect::<Vec<_>>()
        .join("/")
}

// ---------------------------------------------------------------------------------------------
// The oracle.

/// What `check` must do with a mutant.
#[derive(Clone, Debug, PartialEq)]
enum Expect {
    /// Exit 1 or 2.
    Refuse,
    /// Exit 0: a weaker or equivalent claim, or an informational field the checker does not
    /// vouch for.
    Accept,
    /// The mutated claim is weaker and its own line holds; the only refused lines (if any) are
    /// the rate claims listed, which are re-derived from the mutated enclosure and whose
    /// claimed enclosure then no longer contains the re-derived one (sound, so exit 0 or 1).
    WeakerWithDependents(&'static [&'static str]),
    /// Either verdict (exit 0, 1 or 2) — but never a panic or a runaway. Only for witnesses
    /// and informational fields where a change leaves every claim as it was, so acceptance
    /// cannot vouch for anything false.
    Either,
}

const PAPER_GRAMIAN: &[&str] = &["rates.paper ∈", "rates.gramian ∈"];
const PAPER: &[&str] = &["rates.paper ∈"];
const BEST: &[&str] = &["rates.paper_best ∈"];

/// Numeric leaves: what a decrease and an increase of the value at `class` mean.
/// Returns `(on decrease, on increase, why)`.
fn numeric_rule(c: &str, raw: &str) -> (Expect, Expect, &'static str) {
    use Expect::*;
    // `…/metric/i/j` (single metric) or `…/metrics/k/i/j` (chain): is it a diagonal entry?
    let diagonal = {
        let s: Vec<&str> = raw.rsplit('/').take(2).collect();
        s.len() == 2 && s[0] == s[1]
    };
    let rate =
        |field: &str| c.starts_with("/rates/") && c.matches('/').count() == 3 && c.ends_with(field);
    let best = c.starts_with("/rates/paper_best/witness/paper_best/");
    let deps = if best { BEST } else { PAPER_GRAMIAN };
    let pe_deps = if best { BEST } else { PAPER };
    let tail = if best {
        &c["/rates/paper_best/witness/paper_best".len()..]
    } else {
        c
    };
    match tail {
        // A rate claim `lower ≤ r ≤ upper` with `constant.lower ≤ C ≤ constant.upper`: the
        // envelope uses r = lower and C = constant.upper, and the checker requires the claimed
        // enclosures to contain the proved ones, so widening either enclosure is weaker and
        // accepted; narrowing is stronger and refused.
        _ if rate("/lower") => (Accept, Refuse, "rate lower bound"),
        _ if rate("/upper") => (Refuse, Accept, "rate enclosure upper end"),
        _ if c.starts_with("/rates/")
            && c.ends_with("/constant/lower")
            && c.matches('/').count() == 4 =>
        {
            (Accept, Refuse, "constant enclosure lower end")
        }
        _ if c.starts_with("/rates/")
            && c.ends_with("/constant/upper")
            && c.matches('/').count() == 4 =>
        {
            (Refuse, Accept, "the envelope constant C")
        }
        // λ(Λ) and μ enclosures: widening is weaker for the claim itself, but the paper's
        // rate (and the gramian rate, for λ) is re-derived from the claimed enclosures.
        "/lambda/min/lower" | "/lambda/max/lower" => {
            (WeakerWithDependents(deps), Refuse, "λ lower ends")
        }
        "/lambda/min/upper" | "/lambda/max/upper" => {
            (Refuse, WeakerWithDependents(deps), "λ upper ends")
        }
        "/pe/mu1/lower" | "/pe/mu2/lower" => {
            (WeakerWithDependents(pe_deps), Refuse, "μ lower ends")
        }
        "/pe/mu1/upper" | "/pe/mu2/upper" => {
            (Refuse, WeakerWithDependents(pe_deps), "μ upper ends")
        }
        // The window start attaining the far side of μ: a witness. Moving it leaves the
        // claimed numbers as they were; the checker re-evaluates λ(M(start)) by interval
        // arithmetic there, so acceptance (a flat stretch of M) is sound.
        "/pe/mu1/start" | "/pe/mu2/start" => (Either, Either, "μ witness start"),
        // The gain and window are what every claim is about: another gain or window is
        // another claim, and every rate is re-derived from them.
        "/assumptions/gain/lower" | "/assumptions/gain/upper" => (Refuse, Refuse, "gain"),
        "/assumptions/window/lower" | "/assumptions/window/upper" => (Refuse, Refuse, "window"),
        "/assumptions/uncertainty" => (Refuse, Refuse, "must equal the network file's band"),
        "/window/lower" | "/window/upper" if best => (Refuse, Refuse, "paper_best window"),
        // Informational counters of the paper_best search (how the pair was found): not
        // claims; the checker ignores them. Non-integers fail to parse (exit 2).
        "/trees_searched" | "/windows_searched" if best => (Either, Either, "search counters"),
        // The Floquet number is labelled an estimate (key `estimate`, note); check prints no
        // line for it and vouches for nothing about it.
        "/limit/floquet/estimate" => (Accept, Accept, "estimate, not a claim"),
        // The optimiser report is informational (format.rs: "no claim rests on it").
        _ if c.starts_with("/optimizer/") => (Either, Either, "optimiser report"),
        // A chain's sandwich constants c₁,ⱼ, c₂,ⱼ: the envelope constant is the maximum over
        // break pairs, so a non-binding c₁,ⱼ lowered or c₂,ⱼ raised (a weaker, still proved
        // sandwich) leaves every claim as it was, and a slightly tighter one may still be
        // proved (the writer keeps margins). The checker re-proves the sandwich, so either
        // verdict is sound.
        _ if c.ends_with("/witness/chain/c1/*") || c.ends_with("/witness/chain/c2/*") => {
            (Either, Either, "chain sandwich constants")
        }
        // Interior chain breaks: moving one by a segment changes the pieces, not the claim
        // (rate −Σ ln ρ_j/τ and the constant come from ρ_j and c₁,ⱼ, c₂,ⱼ); the checker
        // re-proves every link for the pieces given, so a still-proved link is sound.
        _ if c.ends_with("/witness/chain/breaks/*") => (Either, Either, "chain breaks"),
        // A diagonal entry of a metric (P stays symmetric): the claim is unchanged, the
        // checker re-proves the sandwich and every step with the edited P.
        _ if diagonal
            && (c.contains("/witness/chain/metrics/")
                || c.contains("/witness/contraction/metric/")) =>
        {
            (Either, Either, "metric diagonal")
        }
        // Settling times: the checker proves the claimed inequalities themselves (it does not
        // re-derive the numbers), so a weaker claim (a larger ε, a longer time.upper, a
        // shorter time.lower) holds, and a stronger one is accepted only where it is still
        // proved — the proofs keep some slack (docs/certificate-v1.md §3.11).
        // A larger ε weakens the upper end but strengthens the lower end (‖Φ‖ > ε) and every
        // envelope step built on it (factor ≥ Π ε^m).
        "/settle/*/eps" => (
            Either,
            Either,
            "settle ε: larger weakens the upper end only",
        ),
        "/settle/*/time/upper" => (Either, Accept, "settle time: longer is weaker"),
        "/settle/*/time/lower" => (Accept, Either, "settle lower end: shorter is weaker"),
        // The grid and the lower witness: another grid or window is re-proved as given.
        "/settle/*/witness/substeps" | "/settle/*/witness/below/*" => {
            (Either, Either, "settle witness")
        }
        // Envelope steps are written at the enclosures' upper ends (tau = sup Σ m·U, factor =
        // sup Π ε^m): an earlier step or a smaller factor is refused; a later step or a larger
        // factor is weaker, but the rate rests on the steps (and the order must stay strict),
        // so either verdict may be right there.
        "/envelope/points/*/tau" | "/envelope/points/*/factor" => (
            Refuse,
            Either,
            "envelope step: earlier or smaller is stronger",
        ),
        "/envelope/points/*/from/*/*" => (Either, Either, "envelope composition witness"),
        // The rate is written a hair below the last step's own and the constant a hair above
        // the least the steps allow: small moves either way may still be proved.
        "/envelope/rate/rate" => (Either, Either, "envelope rate"),
        "/envelope/rate/constant" => (Either, Accept, "envelope constant: larger is weaker"),
        // Witness numbers (γ, ρ, c₁, c₂, P, chain breaks/metrics/ρ_j, window counts): the
        // rate and constant are re-derived from them, so any change is refused (a changed
        // ρ or c moves the derived enclosure outside the claimed one; a changed count or
        // break does not match the signals).
        _ if c.contains("/witness/") => (Refuse, Refuse, "witness"),
        _ => (Refuse, Refuse, "default: claims and assumptions"),
    }
}

/// Non-numeric mutations: strings, lists, bools, removal, null, types, unknown members.
fn other_rule(c: &str, m: &Mut) -> (Expect, &'static str) {
    use Expect::*;
    let name = m.name();
    let optional_rate = c.starts_with("/rates/") && c.matches('/').count() == 2;
    match (c, m) {
        // Unknown members and wrong types never parse (deny_unknown_fields, typed format).
        (_, Mut::Unknown) | (_, Mut::WrongType) => (Refuse, "malformed"),
        // Dropping a whole rate claim claims less, but every base records the bounds asked
        // for (`bounds.asked`), and a listed bound that is neither claimed nor declared
        // unproved is refused (docs/certificate-v1.md §3.9).
        _ if optional_rate && matches!(m, Mut::Remove | Mut::Null) => (
            Refuse,
            "asked for, so it must be claimed or declared unproved",
        ),
        // One settle claim fewer claims less (the other ε still claim `settle`); none at all
        // leaves `settle` asked for and neither claimed nor declared unproved.
        ("/settle/*", Mut::Remove | Mut::Null) => (Either, "one settle claim fewer"),
        ("/settle", Mut::Remove | Mut::Null) => (Refuse, "asked for, so it must be claimed"),
        // A list edit: one claim fewer is weaker (accepted); a repeat or a swap moves a claim
        // to another index, whose statement names that index (refused).
        ("/settle", Mut::List(_)) => (Either, "settle list edits"),
        // Without the lower witness, time.lower > 0 has no proof.
        ("/settle/*/witness/below", Mut::Remove | Mut::Null) => (Refuse, "lower end unproved"),
        // Without the list, the certificate reads as one written before `--bounds`.
        ("/bounds", Mut::Remove | Mut::Null) => (Accept, "no list: nothing to hold the claims to"),
        // Informational parts: the Floquet estimate, the optimiser report.
        ("/limit", Mut::Remove) | ("/limit/floquet", Mut::Remove | Mut::Null) => {
            (Accept, "estimate, not a claim")
        }
        // Its label is a word the checker vouches for: it must say "estimate".
        ("/limit/floquet/note", Mut::Str(..)) => (Refuse, "the estimate's label is rebuilt"),
        ("/optimizer", Mut::Remove | Mut::Null) | ("/optimizer/mu1", Mut::Remove | Mut::Null) => {
            (Accept, "optimiser report, informational")
        }
        _ if c.starts_with("/optimizer/") && !matches!(m, Mut::Remove | Mut::Null) => {
            (Either, "optimiser report, informational")
        }
        // The notes are words too: the checker rebuilds them (the μ₁ = 0 note) and refuses any
        // other list.
        _ if c.starts_with("/notes") && !matches!(m, Mut::Null) => (Refuse, "notes are rebuilt"),
        // The producer's name and version.
        ("/tool", Mut::Str(..)) => (Accept, "producer label, informational"),
        // How paper_best's pair was found.
        ("/rates/paper_best/witness/paper_best/exhaustive", Mut::Flip) => {
            (Accept, "search report, informational")
        }
        // The same input file, spelled `./path`.
        ("/inputs/*/path", Mut::Str("same-file", _)) => (Accept, "same file"),
        // Reordering or repeating the list of inputs names the same inputs.
        ("/inputs", Mut::List("swap-first-two" | "dup-first" | "append-last")) => {
            (Accept, "same inputs")
        }
        // Tree coordinates in another order: the same tree, the same claims.
        (
            "/assumptions/tree" | "/rates/paper_best/witness/paper_best/tree",
            Mut::List("swap-first-two"),
        ) => (Either, "same tree in another coordinate order"),
        _ => {
            let _ = name;
            (
                Refuse,
                "default: every text, list, flag and presence is part of a claim",
            )
        }
    }
}

fn expectation(path: &str, m: &Mut, old: &Value) -> (Expect, &'static str) {
    let c = class(path);
    match m {
        Mut::Num(name) => {
            let x = old.as_f64().unwrap();
            let (dec, inc, why) = numeric_rule(&c, path);
            // Non-integers in an integer field do not parse.
            (if num_mut(name, x) < x { dec } else { inc }, why)
        }
        _ => other_rule(&c, m),
    }
}

// ---------------------------------------------------------------------------------------------
// Running mutants.

struct Base {
    name: String,
    /// The certificate, in `dir`.
    cert: PathBuf,
    json: Value,
    edges: Vec<String>,
}

/// A certificate of `fixture` (copied into a fresh folder) certified with `--out`.
fn fixture_base(fixture: &str, optimize: bool) -> Base {
    let repo = Path::new(env!("CARGO_MANIFEST_DIR"));
    let dir = temp(&format!("mut-{fixture}"));
    std::fs::create_dir_all(dir.join("in")).unwrap();
    for f in ["network.toml", "weights.csv"] {
        std::fs::copy(
            repo.join("fixtures").join(fixture).join(f),
            dir.join("in").join(f),
        )
        .unwrap();
    }
    base_from(fixture, &dir, &dir.join("in/network.toml"), optimize)
}

fn base_from(name: &str, dir: &Path, network: &Path, optimize: bool) -> Base {
    let cert = dir.join("cert.json");
    let c = certify_out(network, &cert, optimize);
    let json: Value = serde_json::from_str(&std::fs::read_to_string(&cert).unwrap()).unwrap();
    let net = pecert::model::load_network(network).unwrap();
    let edges = net.graph.edges.iter().map(|e| e.name.clone()).collect();
    let _ = c;
    let base = Base {
        name: name.to_string(),
        cert,
        json,
        edges,
    };
    let r = check(&base.cert, 60);
    assert_eq!(
        r.code,
        Some(0),
        "{name}: the unmutated certificate must hold:\n{}",
        r.stdout
    );
    base
}

/// A seeded random network with an uncertainty band (periodic or not by the seed).
fn random_base(seed: u64) -> Base {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let d = Draw {
        nodes: 3..=5,
        extra: 0..=2,
        samples: 3..=8,
        step: (0.25, 1.0),
        p_zero: 0.15,
        weight: (0.2, 2.0),
    };
    let periodic = seed % 2 == 0;
    let gain = rng.gen_range(0.3..3.0);
    let net = Net::random(&mut rng, &d, periodic, gain);
    let dir = temp(&format!("mut-random-{seed}"));
    let path = net.write(&dir.join("in"), &format!("random-{seed}"));
    // The optional band: one more line in [signals] (the file has no [certify] table).
    let mut text = std::fs::read_to_string(&path).unwrap();
    text.push_str("uncertainty = 0.02\n");
    std::fs::write(&path, text).unwrap();
    base_from(&format!("random-{seed}"), &dir, &path, seed % 3 == 0)
}

fn check(cert: &Path, limit_s: u64) -> common::Run {
    run_bin(
        &[OsStr::new("check"), cert.as_os_str()],
        Duration::from_secs(limit_s),
    )
}

/// Every mutant of a base: (pointer, mutation).
fn all_mutants(b: &Base) -> Vec<(String, Mut)> {
    let mut ps = Vec::new();
    places(&b.json, String::new(), &mut ps);
    let mut strings: BTreeMap<String, Vec<String>> = BTreeMap::new();
    for (p, v) in &ps {
        if let Value::String(s) = v {
            let key = p.rsplit('/').next().unwrap_or("").to_string();
            strings.entry(key).or_default().push(s.clone());
        }
    }
    let mut out = Vec::new();
    for (p, v) in &ps {
        for m in mutations_at(v, p, &b.edges, &strings) {
            out.push((p.clone(), m));
        }
    }
    out
}

#[derive(Default)]
struct Tally {
    run: usize,
    accepted: usize,
    refused: usize,
    skipped: usize,
    pending_wrong: BTreeMap<String, usize>,
    failures: Vec<String>,
}

fn run_mutant(b: &Base, k: usize, path: &str, m: &Mut, t: &mut Tally) {
    let c = class(path);
    let name = m.name();
    if listed(SKIP_RUNAWAY, &c, &name).is_some() {
        t.skipped += 1;
        return;
    }
    let old = b.json.pointer(path).unwrap().clone();
    let mut v = b.json.clone();
    apply(&mut v, path, m);
    if v == b.json {
        return;
    }
    let file = b.cert.with_file_name(format!("mutant-{k}.json"));
    std::fs::write(&file, serde_json::to_string_pretty(&v).unwrap() + "\n").unwrap();
    let is_pending = pending(&b.name, &c, &name).is_some();
    let r = check(&file, if is_pending { 10 } else { 60 });
    let _ = std::fs::remove_file(&file);
    t.run += 1;
    let (expect, why) = expectation(path, m, &old);
    let refused_lines: Vec<&str> = r
        .stdout
        .lines()
        .filter_map(|l| l.trim_start().strip_prefix("REFUSED  "))
        .collect();
    let verdict = match (r.code, r.timed_out) {
        (_, true) => Err("ran out of time".to_string()),
        (Some(101), _) => Err(format!("panicked: {}", r.stderr.trim())),
        (None, _) => Err(format!(
            "killed (memory limit or signal): {}",
            r.stderr.trim()
        )),
        (Some(code), _) => {
            if code == 0 {
                t.accepted += 1;
            } else {
                t.refused += 1;
            }
            let ok = match &expect {
                Expect::Refuse => code == 1 || code == 2,
                Expect::Accept => code == 0,
                Expect::Either => matches!(code, 0..=2),
                Expect::WeakerWithDependents(deps) => {
                    (code == 0 || code == 1)
                        && refused_lines
                            .iter()
                            .all(|l| deps.iter().any(|d| l.starts_with(d)))
                }
            };
            if ok {
                Ok(())
            } else {
                Err(format!("exit {code}, expected {expect:?}"))
            }
        }
    };
    if let Err(e) = verdict {
        let what = format!(
            "{}: {path} {name} ({why}): {e}\n    refused lines: {refused_lines:?}",
            b.name
        );
        match pending(&b.name, &c, &name) {
            Some(defect) => {
                *t.pending_wrong
                    .entry(format!("{c} {name}: {defect}"))
                    .or_default() += 1
            }
            None => t.failures.push(what),
        }
    }
}

/// Runs `count` mutants of `b` (all of them when `count` ≥ their number), chosen by a fixed
/// seed, and fails with the list of wrong verdicts.
fn run_base(b: &Base, count: usize) -> usize {
    let mut ms = all_mutants(b);
    let total = ms.len();
    if count < total {
        ms.shuffle(&mut ChaCha8Rng::seed_from_u64(0x5eed));
        ms.truncate(count);
    }
    let mut t = Tally::default();
    for (k, (p, m)) in ms.iter().enumerate() {
        run_mutant(b, k, p, m, &mut t);
    }
    eprintln!(
        "{}: {} of {total} mutants run ({} accepted, {} refused), {} skipped (runaways), \
         pending defects hit: {:?}",
        b.name, t.run, t.accepted, t.refused, t.skipped, t.pending_wrong
    );
    assert!(
        t.failures.is_empty(),
        "{}: {} wrong verdicts:\n{}",
        b.name,
        t.failures.len(),
        t.failures.join("\n")
    );
    t.run
}

/// Mutants per fixed base: 40 in CI; N/100 in a long run (capped by the base's total).
fn per_base(ci: u32) -> usize {
    cases(ci, 100) as usize
}

#[test]
fn mutants_of_the_paper_certificate_with_optimize() {
    run_base(&fixture_base("paper-4-agents", true), per_base(40));
}

#[test]
fn mutants_of_the_switching_certificate() {
    run_base(&fixture_base("switching", false), per_base(40));
}

#[test]
fn mutants_of_the_finite_log_certificate() {
    run_base(&fixture_base("finite-log", false), per_base(40));
}

#[test]
fn mutants_of_a_random_banded_certificate() {
    run_base(&random_base(0), per_base(40));
}

/// The long run's extra bases: random networks (seeds 1, 2, …), exhaustively mutated, until
/// N/200 mutants have run in this test. In CI one small base and a handful of mutants.
#[test]
fn mutants_of_further_random_certificates() {
    let want = cases(20, 200) as usize;
    let mut done = 0;
    let mut seed = 1;
    while done < want {
        done += run_base(&random_base(seed), want - done);
        seed += 1;
    }
}

#[test]
fn glob_matches_paths() {
    assert!(glob("/rates/*/statement", "/rates/paper/statement"));
    assert!(glob(
        "*/pe/mu*/start",
        "/rates/paper_best/witness/paper_best/pe/mu2/start"
    ));
    assert!(!glob("/rates/*/statement", "/rates/paper/witness"));
    assert_eq!(class("/inputs/0/path"), "/inputs/*/path");
}
