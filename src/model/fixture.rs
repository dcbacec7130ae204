//! Generators of the fixtures shipped in fixtures/.
