//! What can go wrong while recording: [`Error`], whose every variant names the file or the
//! viewer it is about, so a message alone says what to fix.

use std::path::PathBuf;

/// A recording that could not be made. The messages hold the whole cause (an I/O error is
/// part of the text, not a separate source), so printing a chain does not repeat it.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The file cannot be created: its directory is missing or not writable.
    #[error("{}: cannot create the recording: {io}", path.display())]
    Create { path: PathBuf, io: std::io::Error },
    /// Writing, completing, syncing or renaming the file failed (a full disk, say).
    #[error("{}: cannot write the recording: {reason}", path.display())]
    Write { path: PathBuf, reason: String },
    /// A viewer address that does not resolve.
    #[error("{url}: not a viewer address ({io}); give HOST:PORT or a rerun+http:// URL")]
    Address { url: String, io: std::io::Error },
    /// Nothing listens at the viewer's address.
    #[error("cannot reach the viewer at {url}: {reason} (start one with `rerun`, or write a file instead)")]
    Unreachable { url: String, reason: String },
    /// The stream to a viewer could not be started.
    #[error("cannot stream to the viewer at {url}: {reason}")]
    Stream { url: String, reason: String },
    /// The viewer did not take the rest of the stream in time.
    #[error("{what}: the recording did not get through: {reason}")]
    Undelivered { what: String, reason: String },
    /// rerun refused what was logged, or the stream could not be started; `what` is the
    /// destination.
    #[error("{what}: cannot record: {reason}")]
    Log { what: String, reason: String },
}

/// What a call into rerun fails with inside the recorder, before it is given a destination.
pub(crate) type Fault = Box<dyn std::error::Error + Send + Sync>;
