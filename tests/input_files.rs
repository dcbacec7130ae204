//! Input files are untrusted, and so are the paths a certificate names: through the binary,
//! a device, a FIFO without a writer, a directory or an oversized file is refused (exit 2,
//! the path named) promptly and in bounded memory; a certificate's input outside the working
//! directory's tree is refused unless its folder is allowed; error messages quote only a short
//! excerpt of an input, and nothing of a file whose SHA-256 is not the certified one.
//!
//! Every run has a deadline (a blocked open or an endless read fails the test instead of
//! hanging it) and an address-space limit (reading `/dev/zero` into memory cannot pass).
#![cfg(unix)]

use std::os::unix::process::CommandExt as _;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

use serde_json::Value;

const NET: &str = r#"name = "square"
gain = 1.0
nodes = ["a", "b", "c", "d"]
edges = [["a", "b"], ["b", "c"], ["c", "d"], ["d", "a"]]

[signals]
file = "SIGNALS"
hold = "zoh"
end = 3
periodic = false
"#;

const CSV: &str = "t,e1,e2,e3,e4\n0,1,0,1,0\n1,0,1,0,1\n2,1,1,1,1\n";

/// A run that takes longer than this blocks or loops (a normal one takes milliseconds; the
/// margin is for a loaded machine).
const DEADLINE: Duration = Duration::from_secs(30);

/// Address-space limit of every run: far above what these tiny inputs need (about 100 MB),
/// far below what reading an endless device would take.
const MEMORY: u64 = 512 << 20;

/// A fresh folder for `test` (canonical, so paths compare as `check` resolves them).
fn scratch(test: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("pecert-input-{}-{test}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir.canonicalize().unwrap()
}

/// `network.toml` (whose signals file is `signals`) and `w.csv` in `dir`.
fn write_inputs(dir: &Path, signals: &str) -> PathBuf {
    std::fs::create_dir_all(dir).unwrap();
    std::fs::write(dir.join("network.toml"), NET.replace("SIGNALS", signals)).unwrap();
    std::fs::write(dir.join("w.csv"), CSV).unwrap();
    dir.join("network.toml")
}

fn mkfifo(path: &Path) {
    let status = Command::new("mkfifo").arg(path).status().expect("mkfifo");
    assert!(status.success(), "mkfifo {}", path.display());
}

struct Run {
    code: Option<i32>,
    /// stdout and stderr together.
    text: String,
}

/// Runs `pecert ARGS` in `cwd` under [`DEADLINE`] and [`MEMORY`]; kills it and fails the
/// test if it does not finish in time.
fn pecert(cwd: &Path, args: &[&str]) -> Run {
    static RUNS: AtomicUsize = AtomicUsize::new(0);
    let k = RUNS.fetch_add(1, Ordering::Relaxed);
    let log = std::env::temp_dir().join(format!("pecert-input-log-{}-{k}", std::process::id()));
    let file = std::fs::File::create(&log).unwrap();
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_pecert"));
    cmd.args(args)
        .current_dir(cwd)
        .stdin(Stdio::null())
        .stdout(file.try_clone().unwrap())
        .stderr(file);
    // SAFETY: setrlimit is async-signal-safe; the closure allocates nothing.
    unsafe {
        cmd.pre_exec(|| {
            let lim = libc::rlimit {
                rlim_cur: MEMORY as libc::rlim_t,
                rlim_max: MEMORY as libc::rlim_t,
            };
            if libc::setrlimit(libc::RLIMIT_AS, &lim) != 0 {
                return Err(std::io::Error::last_os_error());
            }
            Ok(())
        });
    }
    let mut child = cmd.spawn().expect("run pecert");
    let start = Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait().unwrap() {
            break status;
        }
        if start.elapsed() > DEADLINE {
            let _ = child.kill();
            let _ = child.wait();
            panic!("pecert {args:?} still running after {DEADLINE:?}: it blocks or loops");
        }
        std::thread::sleep(Duration::from_millis(10));
    };
    let text = String::from_utf8_lossy(&std::fs::read(&log).unwrap()).into_owned();
    let _ = std::fs::remove_file(&log);
    assert!(!text.contains("panicked"), "pecert {args:?}: {text}");
    Run {
        code: status.code(),
        text,
    }
}

/// Asserts exit `code` and every phrase in the output.
fn expect(run: &Run, code: i32, phrases: &[&str]) {
    assert_eq!(run.code, Some(code), "{}", run.text);
    for p in phrases {
        assert!(run.text.contains(p), "expected {p:?} in: {}", run.text);
    }
}

fn s(p: &Path) -> &str {
    p.to_str().expect("UTF-8 temp path")
}

/// `pecert certify NET --out cert.json` in `dir`: must fail with exit 2 naming `phrases`,
/// and write no certificate.
fn certify_refused(dir: &Path, net: &Path, extra: &[&str], phrases: &[&str]) {
    let out = dir.join("refused-cert.json");
    let mut args = vec!["certify", s(net), "--out", s(&out)];
    args.extend_from_slice(extra);
    let run = pecert(dir, &args);
    expect(&run, 2, phrases);
    assert!(!out.exists(), "a certificate was written: {}", run.text);
}

/// Certifies `net` to `out` (must succeed).
fn certify(cwd: &Path, net: &Path, out: &Path) {
    let run = pecert(cwd, &["certify", s(net), "--out", s(out)]);
    expect(&run, 0, &["certificate written"]);
}

fn read_json(path: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// Sets the path of the certificate's input with `role`.
fn set_input_path(cert: &Path, role: &str, path: &str) {
    let mut v = read_json(cert);
    let inputs = v["inputs"].as_array_mut().unwrap();
    let input = inputs.iter_mut().find(|i| i["role"] == role).unwrap();
    input["path"] = Value::from(path);
    std::fs::write(cert, serde_json::to_string_pretty(&v).unwrap()).unwrap();
}

// --- devices, FIFOs, directories -------------------------------------------------------------

#[test]
fn dev_zero_as_network_and_as_signals_is_refused() {
    let dir = scratch("zero");
    write_inputs(&dir, "w.csv");
    certify_refused(
        &dir,
        Path::new("/dev/zero"),
        &[],
        &["/dev/zero", "character device", "not a regular file"],
    );
    let net = write_inputs(&dir.join("sig"), "/dev/zero");
    certify_refused(
        &dir,
        &net,
        &[],
        &["/dev/zero", "the signals file", "character device"],
    );
    // compare and simulate read through the same function.
    let run = pecert(&dir, &["compare", s(&net), "--gains", "1"]);
    expect(&run, 2, &["/dev/zero", "character device"]);
    let run = pecert(
        &dir,
        &["simulate", s(&net), "--x0", "1,2,3,4", "--until", "1"],
    );
    expect(&run, 2, &["/dev/zero", "character device"]);
}

#[test]
fn dev_zero_as_certificate_input_is_refused() {
    let dir = scratch("zero_cert");
    let net = write_inputs(&dir, "w.csv");
    let cert = dir.join("cert.json");
    certify(&dir, &net, &cert);
    set_input_path(&cert, "network", "/dev/zero");
    // Outside the working directory's tree: refused before it is opened.
    let run = pecert(&dir, &["check", "cert.json"]);
    expect(&run, 2, &["/dev/zero", "outside the folders"]);
    // Allowed, it is still not a regular file.
    let run = pecert(&dir, &["check", "cert.json", "--allow-inputs", "/dev"]);
    expect(&run, 2, &["/dev/zero", "character device"]);
    // The certificate itself.
    let run = pecert(&dir, &["check", "/dev/zero"]);
    expect(
        &run,
        2,
        &["/dev/zero", "cannot read certificate", "character device"],
    );
}

#[test]
fn fifo_without_writer_is_refused_promptly() {
    let dir = scratch("fifo");
    let net = write_inputs(&dir, "w.csv");
    let cert = dir.join("cert.json");
    certify(&dir, &net, &cert);
    let fifo = dir.join("pipe");
    mkfifo(&fifo);
    // As the network file, the signals file, the certificate and a certificate's input.
    certify_refused(&dir, &fifo, &[], &["pipe", "FIFO", "not a regular file"]);
    let sig = write_inputs(&dir.join("sig"), "../pipe");
    certify_refused(&dir, &sig, &[], &["pipe", "the signals file", "FIFO"]);
    let run = pecert(&dir, &["check", "pipe"]);
    expect(&run, 2, &["pipe", "cannot read certificate", "FIFO"]);
    set_input_path(&cert, "signals", "pipe");
    let run = pecert(&dir, &["check", "cert.json"]);
    expect(&run, 2, &["pipe", "cannot read input", "FIFO"]);
}

#[test]
fn directory_is_refused() {
    let dir = scratch("directory");
    let net = write_inputs(&dir, "w.csv");
    let cert = dir.join("cert.json");
    certify(&dir, &net, &cert);
    std::fs::create_dir_all(dir.join("folder")).unwrap();
    certify_refused(
        &dir,
        &dir.join("folder"),
        &[],
        &["folder", "directory", "not a regular file"],
    );
    let sig = write_inputs(&dir.join("sig"), "../folder");
    certify_refused(
        &dir,
        &sig,
        &[],
        &[
            "folder",
            "the signals file",
            "directory",
            "not a regular file",
        ],
    );
    let run = pecert(&dir, &["check", "folder"]);
    expect(
        &run,
        2,
        &[
            "folder",
            "cannot read certificate",
            "directory",
            "not a regular file",
        ],
    );
    set_input_path(&cert, "network", "folder");
    let run = pecert(&dir, &["check", "cert.json"]);
    expect(
        &run,
        2,
        &[
            "folder",
            "cannot read input",
            "directory",
            "not a regular file",
        ],
    );
}

// --- size cap ---------------------------------------------------------------------------------

#[test]
fn oversized_files_are_refused_under_the_cap() {
    let dir = scratch("oversized");
    let net = write_inputs(&dir, "w.csv");
    let net_len = std::fs::metadata(&net).unwrap().len();
    // A signals file longer than the network file and the certificate (blank lines are
    // skipped): a cap between them refuses only it.
    let csv = format!("{CSV}{}", " \n".repeat(200_000));
    std::fs::write(dir.join("w.csv"), &csv).unwrap();
    let net_path = net;
    let cap = (net_len + 50).to_string();
    assert!(csv.len() as u64 > net_len + 50);
    let limit = format!("above the input limit of {cap} bytes");
    certify_refused(
        &dir,
        &net_path,
        &["--max-input-bytes", &cap],
        &["w.csv", "the signals file", &limit, "--max-input-bytes"],
    );
    certify_refused(
        &dir,
        &net_path,
        &["--max-input-bytes", "10"],
        &["network.toml", "above the input limit of 10 bytes"],
    );
    let run = pecert(
        &dir,
        &[
            "compare",
            s(&net_path),
            "--gains",
            "1",
            "--max-input-bytes",
            &cap,
        ],
    );
    expect(&run, 2, &["w.csv", &limit]);
    let run = pecert(
        &dir,
        &[
            "simulate",
            s(&net_path),
            "--x0",
            "1,2,3,4",
            "--until",
            "1",
            "--max-input-bytes",
            &cap,
        ],
    );
    expect(&run, 2, &["w.csv", &limit]);
    // Without the flag (default 1 GiB) it certifies; check applies the cap to the
    // certificate and to each input it names.
    let cert = dir.join("cert.json");
    certify(&dir, &net_path, &cert);
    let run = pecert(&dir, &["check", "cert.json", "--max-input-bytes", "100"]);
    expect(
        &run,
        2,
        &[
            "cert.json",
            "cannot read certificate",
            "above the input limit of 100 bytes",
        ],
    );
    let cert_len = std::fs::metadata(&cert).unwrap().len();
    let cap = cert_len.max(net_len).to_string();
    assert!(
        csv.len() as u64 > cert_len.max(net_len),
        "certificate of {cert_len} bytes"
    );
    let run = pecert(&dir, &["check", "cert.json", "--max-input-bytes", &cap]);
    expect(
        &run,
        2,
        &["w.csv", "cannot read input", "above the input limit"],
    );
    let run = pecert(&dir, &["check", "cert.json"]);
    expect(&run, 0, &["ok:"]);
    // A cap of 0 or a non-number is a bad argument.
    let run = pecert(&dir, &["check", "cert.json", "--max-input-bytes", "0"]);
    expect(&run, 2, &["--max-input-bytes"]);
}

// --- certificate paths must stay in the tree -------------------------------------------------

/// `outside/` holds the inputs, `tree/` (the working directory) the certificate, written by
/// certify with the relative path `../../outside/…` from `tree/certs`.
fn outside_setup(test: &str) -> (PathBuf, PathBuf, PathBuf) {
    let root = scratch(test);
    let outside = root.join("outside");
    let tree = root.join("tree");
    let net = write_inputs(&outside, "w.csv");
    std::fs::create_dir_all(tree.join("certs")).unwrap();
    let cert = tree.join("certs/cert.json");
    certify(&tree, &net, &cert);
    (outside, tree, cert)
}

#[test]
fn relative_path_leaving_the_tree_is_refused_unless_allowed() {
    let (outside, tree, cert) = outside_setup("dotdot");
    let v = read_json(&cert);
    assert_eq!(v["inputs"][0]["path"], "../../outside/network.toml");
    let run = pecert(&tree, &["check", "certs/cert.json"]);
    expect(
        &run,
        2,
        &[
            "../../outside/network.toml",
            "outside the folders a certificate may name",
            "--allow-inputs",
        ],
    );
    assert!(!run.text.contains("holds"), "{}", run.text);
    let run = pecert(
        &tree,
        &["check", "certs/cert.json", "--allow-inputs", "../outside"],
    );
    expect(&run, 0, &["ok:"]);
    let run = pecert(
        &tree,
        &["check", "certs/cert.json", "--allow-inputs", s(&outside)],
    );
    expect(&run, 0, &["ok:"]);
    // From the common parent both are in the working directory's tree.
    let run = pecert(tree.parent().unwrap(), &["check", "tree/certs/cert.json"]);
    expect(&run, 0, &["ok:"]);
    // An allowed folder must exist.
    let run = pecert(
        &tree,
        &["check", "certs/cert.json", "--allow-inputs", "nowhere"],
    );
    expect(&run, 2, &["--allow-inputs", "nowhere"]);
}

#[test]
fn absolute_path_outside_the_tree_is_refused_unless_allowed() {
    let (outside, tree, cert) = outside_setup("absolute");
    let net = outside.join("network.toml");
    set_input_path(&cert, "network", s(&net));
    set_input_path(&cert, "signals", s(&outside.join("w.csv")));
    let run = pecert(&tree, &["check", "certs/cert.json"]);
    expect(&run, 2, &[s(&net), "outside the folders"]);
    let run = pecert(
        &tree,
        &["check", "certs/cert.json", "--allow-inputs", s(&outside)],
    );
    expect(&run, 0, &["ok:"]);
    // An absolute path that does not exist says the same: whether a file outside exists is
    // not for a certificate to learn.
    set_input_path(&cert, "network", "/nonexistent-pecert/network.toml");
    let run = pecert(&tree, &["check", "certs/cert.json"]);
    expect(
        &run,
        2,
        &["/nonexistent-pecert/network.toml", "outside the folders"],
    );
    assert!(!run.text.contains("No such file"), "{}", run.text);
}

#[test]
fn symlink_escaping_the_tree_is_refused() {
    let (outside, tree, cert) = outside_setup("symlink");
    std::os::unix::fs::symlink(&outside, tree.join("link")).unwrap();
    set_input_path(&cert, "network", "../link/network.toml");
    set_input_path(&cert, "signals", "../link/w.csv");
    let run = pecert(&tree, &["check", "certs/cert.json"]);
    expect(
        &run,
        2,
        &[
            "../link/network.toml",
            "symbolic link",
            "outside the folders",
        ],
    );
    let run = pecert(
        &tree,
        &["check", "certs/cert.json", "--allow-inputs", s(&outside)],
    );
    expect(&run, 0, &["ok:"]);
}

#[test]
fn signals_file_named_by_the_network_must_stay_in_the_tree_too() {
    // The certificate's inputs are in the tree (a copy of the signals), but the certified
    // network file names a signals file outside: check refuses it before reading it.
    let root = scratch("signals_escape");
    let outside = root.join("outside");
    write_inputs(&outside, "w.csv");
    let tree = root.join("tree");
    let net = write_inputs(&tree, s(&outside.join("w.csv")));
    let cert = tree.join("cert.json");
    certify(&tree, &net, &cert);
    std::fs::write(tree.join("copy.csv"), CSV).unwrap();
    set_input_path(&cert, "signals", "copy.csv");
    let run = pecert(&tree, &["check", "cert.json"]);
    expect(&run, 2, &["outside/w.csv", "outside the folders"]);
}

// --- short messages; nothing of an uncertified file ------------------------------------------

/// The longest line of output (an error message is one line).
fn longest_line(text: &str) -> usize {
    text.lines().map(|l| l.chars().count()).max().unwrap_or(0)
}

#[test]
fn long_garbage_line_gives_a_short_message() {
    let dir = scratch("garbage");
    let net = write_inputs(&dir, "w.csv");
    let garbage = "x".repeat(200_000);
    // A CSV cell.
    std::fs::write(dir.join("w.csv"), format!("{CSV}3,{garbage},0,1,0\n")).unwrap();
    let out = dir.join("refused-cert.json");
    let run = pecert(&dir, &["certify", s(&net), "--out", s(&out)]);
    expect(&run, 2, &["w.csv:5", "column `e1`", "is not a number", "…"]);
    assert!(longest_line(&run.text) < 300, "{}", run.text);
    assert!(!out.exists());
    // A CSV header.
    std::fs::write(dir.join("w.csv"), format!("{garbage},e1\n0,1\n")).unwrap();
    let run = pecert(&dir, &["certify", s(&net)]);
    expect(
        &run,
        2,
        &["w.csv:1:1:", "missing t, e2", "unexpected xxx", "…"],
    );
    assert!(longest_line(&run.text) < 300, "{}", run.text);
    // Many header columns.
    let cols: Vec<String> = (0..20_000).map(|i| format!("c{i}")).collect();
    std::fs::write(dir.join("w.csv"), format!("t,{}\n", cols.join(","))).unwrap();
    let run = pecert(&dir, &["certify", s(&net)]);
    expect(&run, 2, &["w.csv:1", "unexpected c0", "(20000 in all)"]);
    assert!(longest_line(&run.text) < 600, "{}", run.text);
    // TOML values and names.
    std::fs::write(dir.join("w.csv"), CSV).unwrap();
    let text = NET
        .replace("SIGNALS", "w.csv")
        .replace("gain = 1.0", &format!("gain = \"{garbage}\""));
    std::fs::write(&net, text).unwrap();
    let run = pecert(&dir, &["certify", s(&net)]);
    expect(
        &run,
        2,
        &["network.toml:2", "gain", "expected a number", "…"],
    );
    assert!(longest_line(&run.text) < 300, "{}", run.text);
    let text = NET
        .replace("SIGNALS", "w.csv")
        .replace("[\"d\", \"a\"]", &format!("[\"d\", \"{garbage}\"]"));
    std::fs::write(&net, text).unwrap();
    let run = pecert(&dir, &["certify", s(&net)]);
    expect(&run, 2, &["network.toml", "unknown node", "…"]);
    assert!(longest_line(&run.text) < 300, "{}", run.text);
    // A certificate: a JSON error quoting a long string, and a long schema name.
    std::fs::write(
        dir.join("bad.json"),
        format!("{{\"inputs\": \"{garbage}\"}}"),
    )
    .unwrap();
    let run = pecert(&dir, &["check", "bad.json"]);
    expect(
        &run,
        2,
        &[
            "bad.json:1",
            "not a pecert certificate",
            "invalid type",
            "…",
        ],
    );
    assert!(longest_line(&run.text) < 400, "{}", run.text);
    write_inputs(&dir, "w.csv");
    let cert = dir.join("cert.json");
    certify(&dir, &net, &cert);
    let mut v = read_json(&cert);
    v["schema"] = Value::from(garbage.as_str());
    std::fs::write(&cert, serde_json::to_string(&v).unwrap()).unwrap();
    let run = pecert(&dir, &["check", "cert.json"]);
    expect(&run, 2, &["cert.json", "field `schema`", "…"]);
    assert!(longest_line(&run.text) < 300, "{}", run.text);
}

#[test]
fn changed_input_is_refused_without_parsing_it() {
    let dir = scratch("sha");
    let net = write_inputs(&dir, "w.csv");
    let cert = dir.join("cert.json");
    certify(&dir, &net, &cert);
    let secret = "SECRET-LINE-THAT-MUST-NOT-BE-ECHOED";
    // Garbage in the signals file: its hash differs, so it is never parsed.
    std::fs::write(dir.join("w.csv"), format!("{secret},{secret}\n{secret}\n")).unwrap();
    let run = pecert(&dir, &["check", "cert.json"]);
    expect(
        &run,
        1,
        &["input w.csv (signals) unchanged: SHA-256 is", "REFUSED"],
    );
    assert!(!run.text.contains(secret), "{}", run.text);
    // The same for the network file.
    std::fs::write(dir.join("w.csv"), CSV).unwrap();
    std::fs::write(&net, format!("{secret} = [\n")).unwrap();
    let run = pecert(&dir, &["check", "cert.json"]);
    expect(
        &run,
        1,
        &["input network.toml (network) unchanged: SHA-256 is"],
    );
    assert!(!run.text.contains(secret), "{}", run.text);
    // The certified network names a signals file that is not the certificate's (whose copy
    // matches): the file it names is read, found uncertified, and not parsed.
    write_inputs(&dir, "w.csv");
    std::fs::write(dir.join("copy.csv"), CSV).unwrap();
    set_input_path(&cert, "signals", "copy.csv");
    std::fs::write(dir.join("w.csv"), format!("{secret}\n")).unwrap();
    let run = pecert(&dir, &["check", "cert.json"]);
    expect(&run, 1, &["REFUSED  inputs parsed are the certified ones"]);
    assert!(!run.text.contains(secret), "{}", run.text);
}

#[test]
fn checked_in_certificates_pass_from_the_repository_root() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut args = vec!["check".to_string()];
    for e in std::fs::read_dir(root.join("certificates")).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_some_and(|x| x == "json") {
            args.push(format!(
                "certificates/{}",
                p.file_name().unwrap().to_str().unwrap()
            ));
        }
    }
    assert!(args.len() > 1, "no checked-in certificates");
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let run = pecert(root, &args);
    expect(&run, 0, &["ok:"]);
    assert!(!run.text.contains("REFUSED"), "{}", run.text);
}
