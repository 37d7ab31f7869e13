//! The master side of the active-suspension package: FMI 2.0 import (whose slaves the
//! `cosim` engine drives), scenarios and roads, measures and reports, and the packager of our
//! FMUs.

pub mod commands;
pub mod error;
pub mod input_file;
pub mod measures;
pub mod package;
pub mod recording;
pub mod report;
pub mod road;
pub mod scenario;
pub mod studies;
pub mod sweep;
pub mod system;

pub use error::{Error, Result};
