//! Exports of a run: frames as CSV.

pub mod csv;
