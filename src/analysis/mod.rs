//! TODO
pub mod period;
