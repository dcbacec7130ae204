//! Matrix exponential enclosures (issue B).
