//! The command line's error kinds, shared by its commands and mapped to exit codes by `main`.

/// Error kinds mapped to exit codes by `main`.
#[derive(Debug, thiserror::Error)]
pub enum CliError {
    /// Bad input: exit code 2.
    #[error(transparent)]
    Input(anyhow::Error),
    /// Interrupted by SIGINT/SIGTERM after writing a checkpoint: exit code 130.
    #[error("interrupted at t = {t:.6} s (step {step}); checkpoint written: continue with `sphflume run --resume {dir}`")]
    Interrupted {
        /// Time reached (s).
        t: f64,
        /// Step reached.
        step: u64,
        /// Job directory.
        dir: String,
    },
}
