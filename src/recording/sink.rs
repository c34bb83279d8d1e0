//! A rerun log sink that encodes every message into an `.rrd` file as it arrives.
//!
//! rerun's in-memory sink keeps the messages and encodes them all at the end; this one encodes (and writes through
//! a buffer) on the stream's forwarding thread while the caller goes on — flying, building the next columns — so
//! the encoder's per-chunk cost and the copy into the page cache overlap the work that produces the chunks. The
//! bytes are those rerun's own file sink writes: stream header, one message per chunk, end-of-stream marker and the
//! footer with the chunk manifest.

use std::fs::File;
use std::io::BufWriter;
use std::sync::{Arc, Mutex, MutexGuard, PoisonError};
use std::time::Duration;

use rerun::external::re_log_encoding::{EncodeError, Encoder, EncodingOptions};
use rerun::log::LogMsg;
use rerun::sink::{LogSink, SinkFlushError};

/// Write buffer between the encoder and the file [bytes].
const BUFFER_BYTES: usize = 64 * 1024;

/// Encoder state shared by the sink (on rerun's thread) and its owner.
struct State {
    /// The encoder, until [`EncodingSink::finish`] takes it.
    encoder: Option<Encoder<BufWriter<File>>>,
    /// The first encoding or write error; later messages are dropped and `finish` reports it.
    error: Option<EncodeError>,
    /// A second handle on the file, to sync what is written so far while the encoder goes on.
    sync_handle: Option<File>,
}

/// A [`LogSink`] encoding into a file; clones share the same encoder.
#[derive(Clone)]
pub(super) struct EncodingSink {
    state: Arc<Mutex<State>>,
}

impl EncodingSink {
    /// A sink writing to `file` (this crate's rerun version, LZ4-compressed, with footer — as rerun's files).
    ///
    /// # Errors
    /// rerun's reason when the stream header cannot be written.
    pub(super) fn new(file: File) -> Result<Self, EncodeError> {
        // Without a second handle, `sync_written` does nothing and `finish`'s caller syncs everything.
        let sync_handle = file.try_clone().ok();
        let writer = BufWriter::with_capacity(BUFFER_BYTES, file);
        let encoder =
            Encoder::new_eager(re_build_info::CrateVersion::LOCAL, EncodingOptions::PROTOBUF_COMPRESSED, writer)?;
        Ok(Self { state: Arc::new(Mutex::new(State { encoder: Some(encoder), error: None, sync_handle })) })
    }

    /// Writes out what is encoded so far and syncs it to the disk (`fdatasync`), so that the sync after
    /// [`Self::finish`] has only the rest left to write: called from a background thread while the vehicle
    /// still flies; messages arriving meanwhile wait. Best effort: a write error is kept for `finish` to report,
    /// and a failed sync here fails the caller's last sync of the whole file too.
    pub(super) fn sync_written(&self) {
        let mut state = self.lock();
        let State { encoder, error, sync_handle } = &mut *state;
        let (Some(encoder), Some(handle), None) = (encoder.as_mut(), sync_handle.as_ref(), error.as_ref()) else {
            return;
        };
        match encoder.flush_blocking() {
            Ok(()) => drop(handle.sync_data()),
            Err(e) => *error = Some(e),
        }
    }

    fn lock(&self) -> MutexGuard<'_, State> {
        // A panic while encoding cannot leave the state half-updated in a way that matters: the error or the
        // missing encoder is reported by `finish`.
        self.state.lock().unwrap_or_else(PoisonError::into_inner)
    }

    /// Ends the stream (end-of-stream marker and footer), flushes the buffer and returns the file, not yet synced.
    /// Flush the recording stream first: messages still in flight are not part of the file.
    ///
    /// # Errors
    /// The first error met while encoding or writing a message, or while writing the footer.
    pub(super) fn finish(&self) -> Result<File, EncodeError> {
        let mut state = self.lock();
        if let Some(error) = state.error.take() {
            return Err(error);
        }
        let mut encoder = state.encoder.take().ok_or(EncodeError::AlreadyFinished)?;
        encoder.finish()?;
        encoder.into_inner()?.into_inner().map_err(|e| EncodeError::Write(e.into_error()))
    }
}

impl LogSink for EncodingSink {
    fn send(&self, msg: LogMsg) {
        let mut state = self.lock();
        if state.error.is_some() {
            return;
        }
        // After `finish` (the owner flushed the stream first) nothing belongs to the file any more.
        let Some(encoder) = state.encoder.as_mut() else { return };
        if let Err(error) = encoder.append(&msg) {
            state.error = Some(error);
        }
    }

    fn flush_blocking(&self, _timeout: Duration) -> Result<(), SinkFlushError> {
        Ok(()) // Every message is encoded before `send` returns; the file is flushed by `finish`.
    }
}
