//! The one door every chunk goes through ([`Out`]): straight into the file's encoder, on
//! the thread that logs it, or into a live stream to a viewer. A recording that is one side
//! of a comparison pair puts every entity under its side's root (`baseline/…`,
//! `current/…`); the rest of the crate logs the same relative paths either way.
//!
//! A file needs none of what a [`RecordingStream`] adds: its batcher (the recorder already
//! sends whole columns), its forwarding thread, and the waits on both when the recording is
//! flushed and closed. On a busy machine each of those waits is a trip through the
//! scheduler, which costs more than the encoding itself.

use crate::error::Fault;
use crate::sink::FileWriter;
use rerun::external::re_log_types::{BlueprintActivationCommand, SetStoreInfo, StoreId, StoreInfo};
use rerun::log::{Chunk, ChunkId, LogMsg, RowId, TimeColumn};
use rerun::{AsComponents, EntityPath, RecordingStream, SerializedComponentColumn, TimePoint};
use std::sync::Arc;

/// Where chunks go, and under which root. Cloning it gives another handle to the same
/// destination.
#[derive(Clone)]
pub(crate) struct Out {
    pub(crate) to: To,
    /// The entity every path is put under (`baseline`, `current`), or none.
    root: Option<Arc<str>>,
}

/// The destination itself.
#[derive(Clone)]
pub(crate) enum To {
    /// Encoded into the file at once, by the caller.
    File { store: StoreId, writer: FileWriter },
    /// Streamed to a viewer through rerun's batcher and gRPC sink.
    Viewer(RecordingStream),
}

impl Out {
    /// Starts a file's recording store: its info, then its properties (the recording's name
    /// and start time), as a stream would send them.
    pub(crate) fn file(
        writer: FileWriter,
        info: StoreInfo,
        properties: Option<&rerun::RecordingInfo>,
        root: Option<&str>,
    ) -> Result<Out, Fault> {
        let store = info.store_id.clone();
        writer.append(&LogMsg::SetStoreInfo(SetStoreInfo { row_id: *RowId::new(), info }))?;
        let out = Out { to: To::File { store, writer }, root: root.map(Arc::from) };
        if let Some(p) = properties {
            out.log_shared(EntityPath::properties(), p)?;
        }
        Ok(out)
    }

    /// A live stream to a viewer (never one side of a pair).
    pub(crate) fn viewer(rec: RecordingStream) -> Out {
        Out { to: To::Viewer(rec), root: None }
    }

    /// The entity path of `path` in this recording: under the root, if any.
    pub(crate) fn entity(&self, path: &str) -> EntityPath {
        match &self.root {
            Some(root) => EntityPath::from(format!("{root}/{path}")),
            None => EntityPath::from(path),
        }
    }

    fn chunk(&self, chunk: Chunk) -> Result<(), Fault> {
        match &self.to {
            To::File { store, writer } => writer.append(&LogMsg::ArrowMsg(store.clone(), chunk.to_arrow_msg()?)),
            To::Viewer(rec) => {
                rec.send_chunk(chunk);
                Ok(())
            }
        }
    }

    /// Logs `arch` at `path` (under the root) for all times.
    pub(crate) fn log_static(&self, path: &str, arch: &dyn AsComponents) -> Result<(), Fault> {
        self.log_shared(self.entity(path), arch)
    }

    /// Logs `arch` at exactly `path`, outside the root: what both sides of a pair share.
    pub(crate) fn log_shared(&self, path: impl Into<EntityPath>, arch: &dyn AsComponents) -> Result<(), Fault> {
        self.chunk(Chunk::builder(path).with_archetype(RowId::new(), TimePoint::default(), arch).build()?)
    }

    /// Sends columns: row `i` of every column at the times of row `i` of `indexes`.
    pub(crate) fn send_columns(
        &self,
        path: &str,
        indexes: impl IntoIterator<Item = TimeColumn>,
        columns: impl IntoIterator<Item = SerializedComponentColumn>,
    ) -> Result<(), Fault> {
        let indexes = indexes.into_iter().map(|col| (*col.timeline().name(), col)).collect();
        let components = columns.into_iter().map(|c| (c.descriptor, c.list_array)).collect();
        self.chunk(Chunk::from_auto_row_ids(ChunkId::new(), self.entity(path), indexes, components)?)
    }

    /// Sends a blueprint store's messages, then the command that makes it the layout.
    pub(crate) fn send_blueprint(
        &self,
        msgs: Vec<LogMsg>,
        activation: BlueprintActivationCommand,
    ) -> Result<(), Fault> {
        match &self.to {
            To::File { writer, .. } => {
                for msg in &msgs {
                    writer.append(msg)?;
                }
                writer.append(&LogMsg::BlueprintActivationCommand(activation))
            }
            To::Viewer(rec) => {
                rec.send_blueprint(msgs, activation);
                Ok(())
            }
        }
    }
}
