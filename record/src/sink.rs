//! The `.rrd` file: [`RrdFile`] encodes through our own file handle, so every write error is
//! ours to report with the file's name, writes under a temporary name ([`temp_path`]) and
//! renames only once the file is complete (footer written, synced).

use crate::Error;
use crate::error::Fault;
use rerun::external::re_build_info::CrateVersion;
use rerun::log::LogMsg;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex, MutexGuard};

/// The temporary name a file is written under until it is complete: hidden, in the same
/// directory (so the rename stays on one file system), unique to this process. The one
/// definition for every output of coati: this crate's recordings and the binary's other
/// files alike.
pub fn temp_path(path: &Path) -> PathBuf {
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    path.with_file_name(format!(".{name}.tmp{}", std::process::id()))
}

/// The file's encoder, shared by the writers (the recorder, the thread that logs the map)
/// and the [`RrdFile`] that finishes it.
struct FileState {
    encoder: Option<re_log_encoding::Encoder<BufWriter<File>>>,
    /// The first write error; nothing more is written after it.
    error: Option<String>,
}

fn lock(state: &Mutex<FileState>) -> MutexGuard<'_, FileState> {
    state.lock().unwrap_or_else(|poisoned| poisoned.into_inner())
}

fn encode_error_text(e: &re_log_encoding::EncodeError) -> String {
    match e {
        re_log_encoding::EncodeError::Write(io) => io.to_string(),
        other => other.to_string(),
    }
}

/// A handle that appends messages to a recording file (cloned for the thread that logs the
/// map). The first error stops all writing and is returned again by every later append.
#[derive(Clone)]
pub(crate) struct FileWriter(Arc<Mutex<FileState>>);

impl FileWriter {
    /// Encodes `msg` into the file.
    pub(crate) fn append(&self, msg: &LogMsg) -> Result<(), Fault> {
        let mut st = lock(&self.0);
        if let Some(e) = &st.error {
            return Err(e.clone().into());
        }
        let Some(enc) = st.encoder.as_mut() else {
            return Err("the recording was already finished".into());
        };
        enc.append(msg).map(|_| ()).map_err(|e| {
            let text = encode_error_text(&e);
            st.error = Some(text.clone());
            text.into()
        })
    }
}

/// A recording file being written under a temporary name.
/// Dropped unfinished (an error, a panic), it removes the temporary file.
pub(crate) struct RrdFile {
    path: PathBuf,
    tmp: PathBuf,
    state: Arc<Mutex<FileState>>,
    renamed: bool,
}

impl RrdFile {
    /// Creates the temporary file and writes the stream's header.
    pub(crate) fn create(path: &Path) -> Result<RrdFile, Error> {
        let tmp = temp_path(path);
        let file = File::create(&tmp).map_err(|io| Error::Create { path: path.to_path_buf(), io })?;
        let encoder = re_log_encoding::Encoder::new_eager(
            CrateVersion::LOCAL,
            re_log_encoding::EncodingOptions::PROTOBUF_COMPRESSED,
            BufWriter::new(file),
        );
        let encoder = match encoder {
            Ok(enc) => enc,
            Err(e) => {
                let _ = std::fs::remove_file(&tmp);
                return Err(Error::Write { path: path.to_path_buf(), reason: encode_error_text(&e) });
            }
        };
        Ok(RrdFile {
            path: path.to_path_buf(),
            tmp,
            state: Arc::new(Mutex::new(FileState { encoder: Some(encoder), error: None })),
            renamed: false,
        })
    }

    /// A handle that appends to this file.
    pub(crate) fn writer(&self) -> FileWriter {
        FileWriter(self.state.clone())
    }

    /// Writes the footer, syncs and renames; on any failure (an earlier write's included)
    /// removes the temporary file.
    pub(crate) fn finish(mut self) -> Result<(), Error> {
        let result = (|| -> Result<(), String> {
            let mut st = lock(&self.state);
            if let Some(e) = st.error.take() {
                return Err(e);
            }
            let mut enc = st.encoder.take().ok_or("the recording was already finished")?;
            enc.finish().map_err(|e| encode_error_text(&e))?;
            let writer = enc.into_inner().map_err(|e| encode_error_text(&e))?;
            let file = writer.into_inner().map_err(|e| e.error().to_string())?;
            file.sync_all().map_err(|e| e.to_string())?;
            drop(file);
            std::fs::rename(&self.tmp, &self.path).map_err(|e| e.to_string())
        })();
        match result {
            Ok(()) => {
                self.renamed = true;
                Ok(())
            }
            Err(reason) => Err(Error::Write { path: self.path.clone(), reason }),
        }
    }
}

impl Drop for RrdFile {
    /// Removes the temporary file unless it became the recording; the final name is never
    /// touched.
    fn drop(&mut self) {
        if self.renamed {
            return;
        }
        if let Some(enc) = lock(&self.state).encoder.take() {
            // Unwrapped, it writes nothing more when dropped.
            let _ = enc.into_inner();
        }
        let _ = std::fs::remove_file(&self.tmp);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_temporary_name_is_hidden_beside_the_file() {
        let tmp = temp_path(Path::new("out/x.rrd"));
        assert_eq!(tmp, PathBuf::from(format!("out/.x.rrd.tmp{}", std::process::id())));
    }

    #[test]
    fn a_file_dropped_unfinished_leaves_nothing_and_a_finished_one_its_final_name() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("a.rrd");
        let file = RrdFile::create(&path).unwrap();
        assert!(temp_path(&path).is_file(), "written under its temporary name");
        drop(file);
        assert!(!temp_path(&path).exists() && !path.exists(), "nothing is left");

        let file = RrdFile::create(&path).unwrap();
        file.finish().unwrap();
        assert!(path.is_file() && !temp_path(&path).exists());
        let e = RrdFile::create(&dir.path().join("no/such/dir/b.rrd")).err().expect("an error");
        assert!(e.to_string().contains("no/such/dir/b.rrd: cannot create the recording"), "{e}");
    }
}
