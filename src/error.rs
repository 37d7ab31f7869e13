//! The application's error: one line for the user (the CLI prints `error: {e}`), and whose
//! fault it is, so that a caller (the Python package) need not guess from the text.

/// Why a command, a run or a file could not be done. Every variant's message is the whole
/// line the user reads; the variant says whose fault it is.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Error {
    /// A scenario file, a command-line or a Python argument breaks a rule: not found, not
    /// parsed, a value out of its range, a name the FMUs do not have.
    #[error("{0}")]
    Scenario(String),
    /// An FMU or SSP system that cannot be loaded or instantiated, or lacks what a run needs
    /// of it (the road input, the outputs the measures read).
    #[error("{0}")]
    Fmu(String),
    /// A run that stopped (an FMU's failure, the engine's error) or recorded too little to be
    /// measured.
    #[error("{0}")]
    Simulation(String),
    /// A file or folder that cannot be written, a figure that cannot be drawn.
    #[error("{0}")]
    Output(String),
}

/// A result of the application.
pub type Result<T> = std::result::Result<T, Error>;

impl Error {
    /// An FMU's or a system's fault, in the words of `e`.
    pub fn fmu(e: impl std::fmt::Display) -> Error {
        Error::Fmu(e.to_string())
    }

    /// A file that cannot be written, in the words of `e`.
    pub fn output(e: impl std::fmt::Display) -> Error {
        Error::Output(e.to_string())
    }

    /// The message, whatever the variant.
    pub fn message(&self) -> &str {
        match self {
            Error::Scenario(m) | Error::Fmu(m) | Error::Simulation(m) | Error::Output(m) => m,
        }
    }

    /// The same fault, its message after `prefix` and `": "` (the file, the flag or the run
    /// it happened in).
    pub fn context(self, prefix: impl std::fmt::Display) -> Error {
        self.map(|m| format!("{prefix}: {m}"))
    }

    /// The same fault with its message rewritten by `f`.
    pub fn map(self, f: impl FnOnce(String) -> String) -> Error {
        match self {
            Error::Scenario(m) => Error::Scenario(f(m)),
            Error::Fmu(m) => Error::Fmu(f(m)),
            Error::Simulation(m) => Error::Simulation(f(m)),
            Error::Output(m) => Error::Output(f(m)),
        }
    }
}

/// An FMU that does not load, or lacks a variable asked of it.
impl From<fmi2_import::ImportError> for Error {
    fn from(e: fmi2_import::ImportError) -> Error {
        Error::Fmu(e.to_string())
    }
}

/// A run that stopped: the engine's message (`stopped at t = ... s: ...`).
impl From<cosim::Failure> for Error {
    fn from(f: cosim::Failure) -> Error {
        Error::Simulation(f.to_string())
    }
}

impl From<cosim::Interrupted> for Error {
    fn from(i: cosim::Interrupted) -> Error {
        Error::Simulation(i.to_string())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn context_keeps_the_variant_and_the_message_reads_as_before() {
        let e = Error::Fmu("cannot load".into()).context("scenario.toml");
        assert_eq!(e, Error::Fmu("scenario.toml: cannot load".into()));
        assert_eq!(e.to_string(), "scenario.toml: cannot load");
        assert_eq!(e.message(), "scenario.toml: cannot load");
    }
}
