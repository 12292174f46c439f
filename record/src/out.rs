//! The one door every chunk goes through ([`Out`]): straight into the file's encoder, on
//! the thread that logs it, or into a live stream to a viewer.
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

/// Where chunks go. Cloning it gives another handle to the same destination.
#[derive(Clone)]
pub(crate) enum Out {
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
    ) -> Result<Out, Fault> {
        let store = info.store_id.clone();
        writer.append(&LogMsg::SetStoreInfo(SetStoreInfo { row_id: *RowId::new(), info }))?;
        let out = Out::File { store, writer };
        if let Some(p) = properties {
            out.log_static(EntityPath::properties(), p)?;
        }
        Ok(out)
    }

    fn chunk(&self, chunk: Chunk) -> Result<(), Fault> {
        match self {
            Out::File { store, writer } => writer.append(&LogMsg::ArrowMsg(store.clone(), chunk.to_arrow_msg()?)),
            Out::Viewer(rec) => {
                rec.send_chunk(chunk);
                Ok(())
            }
        }
    }

    /// Logs `arch` at `path` for all times.
    pub(crate) fn log_static(&self, path: impl Into<EntityPath>, arch: &dyn AsComponents) -> Result<(), Fault> {
        self.chunk(Chunk::builder(path).with_archetype(RowId::new(), TimePoint::default(), arch).build()?)
    }

    /// Sends columns: row `i` of every column at the times of row `i` of `indexes`.
    pub(crate) fn send_columns(
        &self,
        path: impl Into<EntityPath>,
        indexes: impl IntoIterator<Item = TimeColumn>,
        columns: impl IntoIterator<Item = SerializedComponentColumn>,
    ) -> Result<(), Fault> {
        let indexes = indexes.into_iter().map(|col| (*col.timeline().name(), col)).collect();
        let components = columns.into_iter().map(|c| (c.descriptor, c.list_array)).collect();
        self.chunk(Chunk::from_auto_row_ids(ChunkId::new(), path.into(), indexes, components)?)
    }

    /// Sends a blueprint store's messages, then the command that makes it the layout.
    pub(crate) fn send_blueprint(
        &self,
        msgs: Vec<LogMsg>,
        activation: BlueprintActivationCommand,
    ) -> Result<(), Fault> {
        match self {
            Out::File { writer, .. } => {
                for msg in &msgs {
                    writer.append(msg)?;
                }
                writer.append(&LogMsg::BlueprintActivationCommand(activation))
            }
            Out::Viewer(rec) => {
                rec.send_blueprint(msgs, activation);
                Ok(())
            }
        }
    }
}
