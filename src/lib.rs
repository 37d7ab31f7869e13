//! The active-suspension master: FMI 2.0 import ([`import`]) and packaging of our own FMUs
//! ([`package`]).

pub mod import;
pub mod package;
