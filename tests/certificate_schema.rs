//! `docs/certificate-v1.schema.json` describes the certificates pecert writes and reads.
//!
//! Every checked-in certificate and freshly certified ones (with `--optimize`, and with an
//! uncertainty band, so the optional sections occur) validate against the schema; broken
//! certificates (a missing key, a wrong type, an unknown key, two witness kinds, another
//! schema version) are rejected. The schema is also held against the serde definition
//! (`crates/pecert-core/src/certificate/format.rs`), an independent description of the same format: every key
//! removed, every unknown key added and every value retyped, one at a time, must be accepted
//! or rejected by both alike.

use std::path::{Path, PathBuf};
use std::process::Command;

use pecert::certificate::format::Certificate;
use serde_json::{json, Value};

fn repo() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn validator() -> jsonschema::Validator {
    let text = std::fs::read_to_string(repo().join("docs/certificate-v1.schema.json")).unwrap();
    let schema: Value = serde_json::from_str(&text).unwrap();
    assert!(
        jsonschema::meta::is_valid(&schema),
        "the schema is not a valid JSON Schema"
    );
    jsonschema::draft202012::new(&schema).expect("the schema compiles")
}

fn errors(v: &jsonschema::Validator, cert: &Value) -> Vec<String> {
    v.iter_errors(cert)
        .map(|e| format!("{} at {}", e, e.instance_path()))
        .collect()
}

fn read(path: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn checked_in() -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(repo().join("certificates"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .collect();
    files.sort();
    files
}

/// Runs `pecert certify NET --out OUT [extra…]` and returns the certificate written.
fn certify(net: &Path, out: &Path, extra: &[&str]) -> Value {
    certify_exit(net, out, extra, 0)
}

/// [`certify`], expecting the exit code `code` (1: a requirement is not met).
fn certify_exit(net: &Path, out: &Path, extra: &[&str], code: i32) -> Value {
    let o = Command::new(env!("CARGO_BIN_EXE_pecert"))
        .arg("certify")
        .arg(net)
        .arg("--out")
        .arg(out)
        .args(extra)
        .output()
        .unwrap();
    assert_eq!(
        o.status.code(),
        Some(code),
        "certify failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    read(out)
}

/// The switching fixture with a `[require]` section (a met rate, an unmet settle requirement:
/// its T*(1e-3) is about 19 s, more than the 5 s required) copied into `dir`, certified to
/// `dir/required.json`.
fn with_requirements(dir: &Path) -> Value {
    let fx = dir.join("required");
    std::fs::create_dir_all(&fx).unwrap();
    let src = repo().join("fixtures/switching");
    std::fs::copy(src.join("weights.csv"), fx.join("weights.csv")).unwrap();
    let toml = std::fs::read_to_string(src.join("network.toml")).unwrap()
        + "\n[require]\nrate = 0.3\nsettle = [{ eps = 1e-3, within = 5 }]\n";
    std::fs::write(fx.join("network.toml"), toml).unwrap();
    let cert = certify_exit(&fx.join("network.toml"), &dir.join("required.json"), &[], 1);
    let r = &cert["requirements"];
    assert_eq!(
        (r[0]["met"].clone(), r[1]["met"].clone()),
        (json!(true), json!(false))
    );
    cert
}

fn scratch(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("pecert-schema-{}-{tag}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn every_checked_in_certificate_is_valid() {
    let v = validator();
    let files = checked_in();
    for name in ["paper-4-agents.json", "switching.json", "finite-log.json"] {
        assert!(
            files.iter().any(|f| f.ends_with(name)),
            "certificates/{name} is missing"
        );
    }
    for f in &files {
        let e = errors(&v, &read(f));
        assert!(e.is_empty(), "{}: {e:#?}", f.display());
    }
}

#[test]
fn fresh_certificates_are_valid() {
    let v = validator();
    let dir = scratch("fresh");
    // With the optimiser: the `optimizer` section and `rates.lyapunov` occur.
    let net = repo().join("fixtures/paper-4-agents/network.toml");
    let opt = certify(&net, &dir.join("optimized.json"), &["--optimize"]);
    assert!(opt.get("optimizer").is_some(), "no optimizer section");
    let e = errors(&v, &opt);
    assert!(e.is_empty(), "--optimize certificate: {e:#?}");

    // With a relative band: `assumptions.uncertainty` occurs.
    let fx = dir.join("band");
    std::fs::create_dir_all(&fx).unwrap();
    let src = repo().join("fixtures/paper-4-agents");
    std::fs::copy(src.join("weights.csv"), fx.join("weights.csv")).unwrap();
    let toml = std::fs::read_to_string(src.join("network.toml")).unwrap();
    assert!(toml.contains("[signals]\n"));
    let toml = toml.replace("[signals]\n", "[signals]\nuncertainty = 0.0001\n");
    std::fs::write(fx.join("network.toml"), toml).unwrap();
    let band = certify(&fx.join("network.toml"), &dir.join("band.json"), &[]);
    assert_eq!(band["assumptions"]["uncertainty"], json!(0.0001));
    let e = errors(&v, &band);
    assert!(e.is_empty(), "band certificate: {e:#?}");

    // Some bounds only (`--bounds`): `bounds.asked` and `bounds.unproved` occur.
    let net = repo().join("fixtures/paper-4-agents/network.toml");
    let some = certify(&net, &dir.join("some.json"), &["--bounds", "pe,paper"]);
    assert_eq!(some["bounds"]["asked"], json!(["pe", "paper"]));
    let e = errors(&v, &some);
    assert!(e.is_empty(), "--bounds certificate: {e:#?}");
    let mut unproved = some.clone();
    unproved["bounds"]["unproved"] = json!(["paper"]);
    let e = errors(&v, &unproved);
    assert!(e.is_empty(), "bounds.unproved: {e:#?}");

    // A finite horizon.
    let net = repo().join("fixtures/finite-log/network.toml");
    let fin = certify(&net, &dir.join("finite.json"), &[]);
    assert_eq!(fin["assumptions"]["periodic"], json!(false));
    let e = errors(&v, &fin);
    assert!(e.is_empty(), "finite-horizon certificate: {e:#?}");

    // Requirements, met and unmet: `requirements` with `by` and with `reason`.
    let req = with_requirements(&dir);
    let e = errors(&v, &req);
    assert!(e.is_empty(), "certificate with requirements: {e:#?}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn broken_certificates_are_rejected() {
    let v = validator();
    let good = read(&repo().join("certificates/paper-4-agents.json"));
    assert!(v.is_valid(&good));
    let broken: Vec<(&str, Box<dyn Fn(&mut Value)>)> = vec![
        (
            "missing lambda",
            Box::new(|c| {
                c.as_object_mut().unwrap().remove("lambda");
            }),
        ),
        (
            "missing rate statement",
            Box::new(|c| {
                c["rates"]["paper"]
                    .as_object_mut()
                    .unwrap()
                    .remove("statement");
            }),
        ),
        (
            "μ₁ as a string",
            Box::new(|c| c["pe"]["mu1"]["lower"] = json!("2.03")),
        ),
        (
            "periodic as a string",
            Box::new(|c| c["assumptions"]["periodic"] = json!("true")),
        ),
        (
            "windows negative",
            Box::new(|c| c["rates"]["gramian"]["witness"]["gramian"]["windows"] = json!(-1)),
        ),
        (
            "unknown top-level key",
            Box::new(|c| c["proved_by"] = json!("me")),
        ),
        (
            "unknown rate kind",
            Box::new(|c| c["rates"]["fastest"] = c["rates"]["paper"].clone()),
        ),
        (
            "unknown key in a witness",
            Box::new(|c| c["rates"]["contraction"]["witness"]["contraction"]["note"] = json!("x")),
        ),
        (
            "two witness kinds",
            Box::new(|c| {
                let g = c["rates"]["gramian"]["witness"]["gramian"].clone();
                c["rates"]["contraction"]["witness"]["gramian"] = g;
            }),
        ),
        (
            "unknown witness kind",
            Box::new(|c| c["rates"]["paper"]["witness"] = json!({"oracle": {}})),
        ),
        (
            "bounds.asked as a string",
            Box::new(|c| c["bounds"] = json!({"asked": "pe,paper"})),
        ),
        (
            "bounds without asked",
            Box::new(|c| c["bounds"] = json!({"unproved": []})),
        ),
        (
            "unknown key in bounds",
            Box::new(|c| c["bounds"] = json!({"asked": ["pe"], "skipped": []})),
        ),
        (
            "a requirement of an unknown kind",
            Box::new(|c| {
                c["requirements"] = json!([{
                    "require": {"speed": {"written": "1", "lower": 1.0, "upper": 1.0}},
                    "statement": "", "met": false, "reason": ""
                }])
            }),
        ),
        (
            "a requirement without met",
            Box::new(|c| {
                c["requirements"] = json!([{
                    "require": {"rate": {"written": "1", "lower": 1.0, "upper": 1.0}},
                    "statement": "", "reason": ""
                }])
            }),
        ),
        (
            "another schema version",
            Box::new(|c| c["schema"] = json!("pecert-certificate/2")),
        ),
    ];
    for (what, edit) in &broken {
        let mut c = good.clone();
        edit(&mut c);
        assert!(
            !v.is_valid(&c),
            "the schema accepts a certificate with {what}"
        );
    }
}

/// Every one-step mutation of a certificate: key removed, unknown key added, value retyped.
fn mutations(root: &Value) -> Vec<(String, Value)> {
    fn walk(v: &Value, path: &mut Vec<PathStep>, out: &mut Vec<Vec<PathStep>>) {
        out.push(path.clone());
        match v {
            Value::Object(m) => {
                for (k, x) in m {
                    path.push(PathStep::Key(k.clone()));
                    walk(x, path, out);
                    path.pop();
                }
            }
            Value::Array(a) => {
                // The first item stands for all (every item has one type).
                if let Some(x) = a.first() {
                    path.push(PathStep::Index(0));
                    walk(x, path, out);
                    path.pop();
                }
            }
            _ => {}
        }
    }
    let mut paths = Vec::new();
    walk(root, &mut Vec::new(), &mut paths);
    let mut out = Vec::new();
    for p in paths {
        let node = get(root, &p);
        let name = p
            .iter()
            .map(|s| match s {
                PathStep::Key(k) => k.clone(),
                PathStep::Index(i) => i.to_string(),
            })
            .collect::<Vec<_>>()
            .join(".");
        if let Some(PathStep::Key(k)) = p.last() {
            let mut c = root.clone();
            get_mut(&mut c, &p[..p.len() - 1])
                .as_object_mut()
                .unwrap()
                .remove(k);
            out.push((format!("{name} removed"), c));
        }
        if node.is_object() {
            let mut c = root.clone();
            get_mut(&mut c, &p)
                .as_object_mut()
                .unwrap()
                .insert("zz_unknown".into(), json!(1));
            out.push((format!("{name}.zz_unknown added"), c));
        }
        let retyped = match node {
            Value::Number(_) => json!("1"),
            Value::String(_) => json!(1),
            Value::Bool(_) => json!(0),
            Value::Array(_) => json!({}),
            // Not `[]`: serde's derived reader also takes a struct written as the array of its
            // fields in order (`"rates": []` reads as no rates), a form the format does not
            // define and the schema does not admit (see docs/certificate-v1.md).
            Value::Object(_) => json!("{}"),
            Value::Null => json!(1),
        };
        if !p.is_empty() {
            let mut c = root.clone();
            *get_mut(&mut c, &p) = retyped;
            out.push((format!("{name} retyped"), c));
        }
    }
    out
}

#[derive(Clone)]
enum PathStep {
    Key(String),
    Index(usize),
}

fn get<'a>(v: &'a Value, p: &[PathStep]) -> &'a Value {
    p.iter().fold(v, |v, s| match s {
        PathStep::Key(k) => &v[k.as_str()],
        PathStep::Index(i) => &v[*i],
    })
}

fn get_mut<'a>(v: &'a mut Value, p: &[PathStep]) -> &'a mut Value {
    p.iter().fold(v, |v, s| match s {
        PathStep::Key(k) => &mut v[k.as_str()],
        PathStep::Index(i) => &mut v[*i],
    })
}

#[test]
fn schema_and_serde_agree_on_every_one_step_mutation() {
    let v = validator();
    let dir = scratch("agree");
    let net = repo().join("fixtures/paper-4-agents/network.toml");
    let optimized = certify(&net, &dir.join("optimized.json"), &["--optimize"]);
    let mut certs: Vec<Value> = checked_in().iter().map(|f| read(f)).collect();
    certs.push(optimized);
    certs.push(with_requirements(&dir));
    let mut tried = 0;
    let mut rejected = 0;
    for cert in &certs {
        for (what, c) in mutations(cert) {
            let by_schema = v.is_valid(&c);
            let by_serde = serde_json::from_value::<Certificate>(c.clone()).is_ok();
            assert_eq!(
                by_schema, by_serde,
                "{what}: the schema says {by_schema}, serde says {by_serde}"
            );
            tried += 1;
            rejected += usize::from(!by_schema);
        }
    }
    // The mutations reach every kind of node and most of them break the format.
    assert!(tried > 500, "only {tried} mutations");
    assert!(rejected > tried / 2, "only {rejected} of {tried} rejected");
    let _ = std::fs::remove_dir_all(&dir);
}
