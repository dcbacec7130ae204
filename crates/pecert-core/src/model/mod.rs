//! The model: agents, oriented edges, held edge-weight signals, and the network file that
//! names them. Everything here is data as the user wrote it, enclosed exactly (see
//! [`decimal`]); no analysis happens in this module.

pub mod decimal;
pub mod error;
pub mod graph;
pub mod limits;
pub mod network;
pub mod read;
pub mod signals;
pub mod tree;
pub mod weights;

pub use decimal::{parse_decimal, Decimal};
pub use error::{excerpt, list_excerpt, InputError, Location};
pub use graph::{Edge, Graph};
pub use limits::WorkLimits;
pub use network::{
    load_network, load_network_from, load_network_limited, CertifySection, InputFile, Network,
    RequireSection, RequiredNumber, SettleRequirement,
};
pub use read::{
    open_input, read_input, Confinement, InputPolicy, InputRole, InputStream,
    DEFAULT_MAX_INPUT_BYTES,
};
pub use signals::{Hold, Signals};
pub use tree::{TreeCoords, TreePaths};
pub use weights::WeightTable;
