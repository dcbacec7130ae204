//! The network file (`network.toml`, DESIGN.md §5) and its loading.

use std::path::{Path, PathBuf};

use super::{Decimal, Graph, InputError, Signals};

/// The optional `[certify]` section.
#[derive(Clone, Debug, Default)]
pub struct CertifySection {
    /// Tree edges by name, as written.
    pub tree: Option<Vec<String>>,
    /// Window length `T`.
    pub window: Option<Decimal>,
}

/// An input file named by a certificate: path (as the user would write it, relative to the
/// network file for the signals) and SHA-256 of its bytes (lower-case hex).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct InputFile {
    pub path: PathBuf,
    pub sha256: String,
}

/// A loaded, validated network.
#[derive(Clone, Debug)]
pub struct Network {
    pub name: String,
    /// The network file as given on the command line.
    pub path: PathBuf,
    /// Gain `k > 0`.
    pub gain: Decimal,
    pub graph: Graph,
    pub signals: Signals,
    pub certify: CertifySection,
    /// The network file, then the signals file.
    pub inputs: Vec<InputFile>,
}

/// Reads and validates `network.toml` and the signals file it names.
pub fn load_network(path: &Path) -> Result<Network, InputError> {
    let _ = path;
    todo!("parse network.toml")
}
