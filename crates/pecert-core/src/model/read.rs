//! Reading input files, which are untrusted: a network file, a signals CSV, a certificate, and
//! the files a certificate names.
//!
//! Every read goes through [`read_input`]: the path must be a regular file (a device, FIFO,
//! socket or directory is refused without blocking on it), no larger than a stated cap, and
//! the read itself stops one byte past the cap, so a file that grows while it is read is
//! refused too. [`Confinement`] is the rule for the paths inside a certificate: resolved
//! (symbolic links included) they must lie inside the allowed folders.

use std::io::Read as _;
use std::path::{Component, Path, PathBuf};

use super::error::excerpt;
use super::InputError;

/// The default cap on the size of one input file: 1 GiB, above the largest supported instance
/// (a 400 MB signals CSV). Raised with `--max-input-bytes`.
pub const DEFAULT_MAX_INPUT_BYTES: u64 = 1 << 30;

/// Which input a file is, for the messages (`cannot read the network file: …`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum InputRole {
    /// `network.toml`.
    Network,
    /// The signals CSV named by the network file.
    Signals,
}

impl InputRole {
    /// The role as a certificate writes it (`network`, `signals`).
    pub fn as_str(self) -> &'static str {
        match self {
            InputRole::Network => "network",
            InputRole::Signals => "signals",
        }
    }

    /// The noun used in messages.
    pub fn noun(self) -> &'static str {
        match self {
            InputRole::Network => "the network file",
            InputRole::Signals => "the signals file",
        }
    }
}

/// A source of input for [`super::load_network_from`]: given a path and its role, a stream
/// of the file's bytes or a refusal.
pub type ReadInput<'a> = dyn FnMut(&Path, InputRole) -> Result<InputStream, InputError> + 'a;

/// An opened input file, read as a stream: every byte read is counted against the cap and
/// hashed (SHA-256), so a large signals file is parsed in one pass without being held in
/// memory. Reading past the cap fails (an I/O error naming the cap); [`InputStream::finish`]
/// gives the digest of exactly the bytes read.
pub struct InputStream {
    file: std::io::Take<std::fs::File>,
    path: PathBuf,
    what: String,
    cap: u64,
    read: u64,
    hasher: sha2::Sha256,
}

impl std::fmt::Debug for InputStream {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("InputStream")
            .field("path", &self.path)
            .field("read", &self.read)
            .finish_non_exhaustive()
    }
}

impl InputStream {
    /// The file's length as its metadata gave it when opened (a size hint, not a promise).
    pub fn len_hint(&self) -> u64 {
        self.file.get_ref().metadata().map_or(0, |m| m.len())
    }

    /// Has the file grown past the cap while it was read?
    pub fn over_cap(&self) -> bool {
        self.read > self.cap
    }

    /// Reads the rest of the stream into memory (for the small files: the network file, a
    /// certificate).
    pub fn read_all(mut self) -> Result<(Vec<u8>, String), InputError> {
        let mut bytes = Vec::with_capacity(usize::try_from(self.len_hint()).unwrap_or(0));
        self.read_to_end(&mut bytes).map_err(|e| self.fail(e))?;
        let digest = self.finish()?;
        Ok((bytes, digest))
    }

    /// The SHA-256 (lower-case hex) of every byte read; refused if the file grew past the cap.
    pub fn finish(self) -> Result<String, InputError> {
        use sha2::Digest as _;
        if self.read > self.cap {
            return Err(self.grew());
        }
        Ok(super::signals::hex(&self.hasher.finalize()))
    }

    /// The refusal for an I/O error met while reading (the cap, or the system's reason).
    pub fn fail(&self, e: std::io::Error) -> InputError {
        if self.read > self.cap {
            return self.grew();
        }
        InputError::file(&self.path, format!("cannot read {}: {e}", self.what))
    }

    fn grew(&self) -> InputError {
        InputError::file(
            &self.path,
            format!(
                "cannot read {}: it grew beyond the input limit of {} bytes while it was read \
                 (raise the limit with --max-input-bytes)",
                self.what, self.cap
            ),
        )
    }
}

impl std::io::Read for InputStream {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        use sha2::Digest as _;
        let n = self.file.read(buf)?;
        self.read += n as u64;
        if self.read > self.cap {
            return Err(std::io::Error::other(format!(
                "beyond the input limit of {} bytes",
                self.cap
            )));
        }
        self.hasher.update(&buf[..n]);
        Ok(n)
    }
}

/// Opens the regular file at `path` for reading at most `cap` bytes as an [`InputStream`];
/// `what` names it in messages (`cannot read {what}: …`, e.g. "the network file",
/// "certificate", "input").
///
/// Refused, as an [`InputError`] on `path` (exit 2): anything but a regular file (checked on
/// the path, then again on the opened handle, which is opened non-blocking so that a FIFO
/// without a writer cannot stall it) and a file whose length exceeds `cap`; a file that grows
/// past `cap` while it is read is refused by the stream. Never reads more than `cap + 1` bytes.
pub fn open_input(path: &Path, what: &str, cap: u64) -> Result<InputStream, InputError> {
    let fail = |msg: String| InputError::file(path, format!("cannot read {what}: {msg}"));
    let meta = std::fs::metadata(path).map_err(|e| fail(e.to_string()))?;
    check_regular(&meta, cap).map_err(fail)?;
    let file = open_nonblocking(path).map_err(|e| fail(e.to_string()))?;
    // The path may have been replaced between the two looks: the handle is what is read.
    let meta = file.metadata().map_err(|e| fail(e.to_string()))?;
    check_regular(&meta, cap).map_err(fail)?;
    Ok(InputStream {
        file: file.take(cap.saturating_add(1)),
        path: path.to_path_buf(),
        what: what.to_string(),
        cap,
        read: 0,
        hasher: <sha2::Sha256 as sha2::Digest>::new(),
    })
}

/// Reads the regular file at `path`, at most `cap` bytes, into memory (see [`open_input`] for
/// what is refused).
pub fn read_input(path: &Path, what: &str, cap: u64) -> Result<Vec<u8>, InputError> {
    Ok(open_input(path, what, cap)?.read_all()?.0)
}

/// A regular file of at most `cap` bytes, or why not.
fn check_regular(meta: &std::fs::Metadata, cap: u64) -> Result<(), String> {
    let kind = file_kind(&meta.file_type());
    if kind != "regular file" {
        return Err(format!(
            "it is a {kind}, not a regular file; pecert reads inputs from regular files only"
        ));
    }
    if meta.len() > cap {
        return Err(format!(
            "it is {} bytes, above the input limit of {cap} bytes (raise the limit with \
             --max-input-bytes)",
            meta.len()
        ));
    }
    Ok(())
}

fn file_kind(t: &std::fs::FileType) -> &'static str {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if t.is_fifo() {
            return "FIFO (named pipe)";
        }
        if t.is_char_device() {
            return "character device";
        }
        if t.is_block_device() {
            return "block device";
        }
        if t.is_socket() {
            return "socket";
        }
    }
    if t.is_dir() {
        "directory"
    } else if t.is_file() {
        "regular file"
    } else {
        "special file"
    }
}

#[cfg(unix)]
fn open_nonblocking(path: &Path) -> std::io::Result<std::fs::File> {
    use std::os::unix::fs::OpenOptionsExt;
    // O_NONBLOCK: opening a FIFO does not wait for a writer (the handle is then refused);
    // it has no effect on reading a regular file. O_NOCTTY: a terminal never becomes ours.
    std::fs::OpenOptions::new()
        .read(true)
        .custom_flags(libc::O_NONBLOCK | libc::O_NOCTTY)
        .open(path)
}

#[cfg(not(unix))]
fn open_nonblocking(path: &Path) -> std::io::Result<std::fs::File> {
    std::fs::File::open(path)
}

/// Where the input files named by a certificate may be: inside one of a list of folders
/// (by default the working directory's tree, where CI runs `check`). Paths are compared
/// after resolving `..` and symbolic links, so neither can leave the folders.
#[derive(Clone, Debug)]
pub struct Confinement {
    /// Canonical folders.
    roots: Vec<PathBuf>,
    /// The working directory, to make relative paths absolute.
    cwd: PathBuf,
}

impl Confinement {
    /// The working directory's tree and every folder of `allowed` (relative ones taken from
    /// the working directory). A folder that cannot be resolved, or is not a directory, is an
    /// error on `--allow-inputs`.
    pub fn new(allowed: &[PathBuf]) -> Result<Confinement, InputError> {
        let flag = |dir: &Path, msg: String| {
            InputError::field(
                super::network::COMMAND_LINE,
                "--allow-inputs",
                None,
                format!("{}: {msg}", dir.display()),
            )
        };
        let cwd = std::env::current_dir().map_err(|e| {
            InputError::file(".", format!("cannot resolve the working directory: {e}"))
        })?;
        let cwd = cwd.canonicalize().unwrap_or(cwd);
        let mut roots = vec![cwd.clone()];
        for dir in allowed {
            let canon = cwd
                .join(dir)
                .canonicalize()
                .map_err(|e| flag(dir, format!("cannot resolve the folder: {e}")))?;
            if !canon.is_dir() {
                return Err(flag(dir, "not a directory".to_string()));
            }
            roots.push(canon);
        }
        Ok(Confinement { roots, cwd })
    }

    /// The folders inputs may be in (canonical).
    pub fn roots(&self) -> &[PathBuf] {
        &self.roots
    }

    /// Admits `path` (the certificate's folder joined with what it wrote, `written`) if it
    /// resolves inside one of the folders; otherwise an error on `path` naming the rule.
    /// Touches only the file system's names (no file is opened). The rule is about what a
    /// certificate says; a tree rewritten while `check` runs is not what it guards against.
    pub fn admit(&self, path: &Path, written: &str) -> Result<(), InputError> {
        let absolute = self.cwd.join(path);
        let outside = |how: String| {
            let roots: Vec<String> = self.roots.iter().map(|r| r.display().to_string()).collect();
            InputError::file(
                path,
                format!(
                    "input path `{}` {how}, outside the folders a certificate may name ({}); \
                     run `pecert check` from a folder that contains the inputs, or allow \
                     their folder with --allow-inputs DIR",
                    excerpt(written),
                    roots.join(", ")
                ),
            )
        };
        let inside = |p: &Path| self.roots.iter().any(|r| p.starts_with(r));
        match absolute.canonicalize() {
            Ok(real) if inside(&real) => Ok(()),
            Ok(real) => {
                let lexical = normalize(&absolute);
                if inside(&lexical) {
                    Err(outside(format!(
                        "resolves through a symbolic link to {}",
                        real.display()
                    )))
                } else {
                    Err(outside(format!("resolves to {}", lexical.display())))
                }
            }
            Err(e) => {
                // Whether a file outside the folders exists is not for a certificate to learn.
                let lexical = normalize(&absolute);
                if inside(&lexical) {
                    Err(InputError::file(path, format!("cannot read input: {e}")))
                } else {
                    Err(outside(format!("resolves to {}", lexical.display())))
                }
            }
        }
    }
}

/// `path` (absolute) with `.` dropped and `..` applied to the names before it, without
/// consulting the file system.
pub fn normalize(path: &Path) -> PathBuf {
    let mut out = PathBuf::new();
    for c in path.components() {
        match c {
            Component::CurDir => {}
            Component::ParentDir => {
                out.pop();
            }
            other => out.push(other.as_os_str()),
        }
    }
    out
}

/// How inputs are read: the size cap and, for the files a certificate names, the folders they
/// must be in (`None`: anywhere, as for the paths a user gives on the command line).
#[derive(Clone, Debug)]
pub struct InputPolicy {
    pub max_bytes: u64,
    pub confinement: Option<Confinement>,
}

impl Default for InputPolicy {
    fn default() -> Self {
        InputPolicy {
            max_bytes: DEFAULT_MAX_INPUT_BYTES,
            confinement: None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_a_regular_file_up_to_the_cap() {
        let path = std::env::temp_dir().join(format!("pecert-read-{}", std::process::id()));
        std::fs::write(&path, b"0123456789").unwrap();
        assert_eq!(read_input(&path, "input", 10).unwrap(), b"0123456789");
        let e = read_input(&path, "input", 9).unwrap_err();
        assert!(
            e.message
                .contains("cannot read input: it is 10 bytes, above the input limit of 9 bytes"),
            "{e}"
        );
        std::fs::remove_file(&path).unwrap();
    }

    /// A file whose length says less than it holds (procfs reports 0 bytes) is read only to
    /// one byte past the cap, then refused: the same path a file growing during the read takes.
    #[cfg(target_os = "linux")]
    #[test]
    fn a_read_past_the_cap_is_cut_and_refused() {
        let maps = Path::new("/proc/self/maps");
        assert_eq!(std::fs::metadata(maps).unwrap().len(), 0);
        let e = read_input(maps, "input", 16).unwrap_err();
        assert!(
            e.message
                .contains("grew beyond the input limit of 16 bytes"),
            "{e}"
        );
        assert!(read_input(maps, "input", 1 << 20).unwrap().len() > 16);
    }

    #[test]
    fn normalize_applies_parent_components() {
        assert_eq!(
            normalize(Path::new("/a/b/../c/./d/../../e")),
            PathBuf::from("/a/e")
        );
        assert_eq!(normalize(Path::new("/a/../../..")), PathBuf::from("/"));
    }
}
