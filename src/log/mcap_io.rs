//! MCAP plumbing shared by the experience dataset and the rollout log: JSON-encoded messages on
//! channels with JSON Schemas (`message_encoding = "json"`, schema encoding `jsonschema`, the
//! combination the `mcap` CLI and Foxglove read), an atomic writer (temporary file, renamed on
//! success), and a whole-file reader that turns every failure into a [`DatasetError`].

use std::collections::BTreeMap;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

use serde::Serialize;

use super::DatasetError;
use crate::atomic_write::AtomicFile;

/// Writes an MCAP file of JSON messages to a temporary file beside `path`; [`finish`] renames
/// it into place, so `path` is either absent, the previous file, or complete. Dropped without
/// `finish`, the temporary file is removed.
///
/// [`finish`]: JsonMcapWriter::finish
pub struct JsonMcapWriter {
    path: PathBuf,
    tmp: PathBuf,
    writer: Option<mcap::Writer<BufWriter<AtomicFile>>>,
    sequences: BTreeMap<u16, u32>,
}

impl JsonMcapWriter {
    pub fn create(path: &Path) -> Result<JsonMcapWriter, DatasetError> {
        let file = AtomicFile::create(path).map_err(|source| DatasetError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        let tmp = file.temp_path().to_path_buf();
        let options = mcap::WriteOptions::new()
            .compression(Some(mcap::Compression::Zstd))
            .compression_threads(0)
            .library(concat!("gaitforge ", env!("CARGO_PKG_VERSION")));
        let writer =
            options
                .create(BufWriter::new(file))
                .map_err(|source| DatasetError::Write {
                    path: path.to_path_buf(),
                    source,
                })?;
        Ok(JsonMcapWriter {
            path: path.to_path_buf(),
            tmp,
            writer: Some(writer),
            sequences: BTreeMap::new(),
        })
    }

    fn inner(&mut self) -> &mut mcap::Writer<BufWriter<AtomicFile>> {
        self.writer
            .as_mut()
            .expect("JsonMcapWriter used after finish")
    }

    fn fail(&self, source: mcap::McapError) -> DatasetError {
        DatasetError::Write {
            path: self.path.clone(),
            source,
        }
    }

    /// Adds a JSON channel on `topic` whose messages follow the JSON Schema `schema` (named
    /// `schema_name`); returns its id.
    pub fn channel(
        &mut self,
        topic: &str,
        schema_name: &str,
        schema: &str,
    ) -> Result<u16, DatasetError> {
        let w = self.inner();
        let result = w
            .add_schema(schema_name, "jsonschema", schema.as_bytes())
            .and_then(|schema_id| w.add_channel(schema_id, topic, "json", &BTreeMap::new()));
        let id = result.map_err(|e| self.fail(e))?;
        self.sequences.insert(id, 0);
        Ok(id)
    }

    /// Writes `message` as JSON on `channel`, logged at `time_ns`.
    pub fn write<T: Serialize>(
        &mut self,
        channel: u16,
        time_ns: u64,
        message: &T,
    ) -> Result<(), DatasetError> {
        let data = serde_json::to_vec(message).expect("log messages serialize to JSON");
        let seq = self.sequences.entry(channel).or_insert(0);
        let header = mcap::records::MessageHeader {
            channel_id: channel,
            sequence: *seq,
            log_time: time_ns,
            publish_time: time_ns,
        };
        *seq += 1;
        let result = self.inner().write_to_known_channel(&header, &data);
        result.map_err(|e| self.fail(e))
    }

    /// Writes a metadata record (a string map named `name`).
    pub fn metadata(
        &mut self,
        name: &str,
        entries: BTreeMap<String, String>,
    ) -> Result<(), DatasetError> {
        let record = mcap::records::Metadata {
            name: name.into(),
            metadata: entries,
        };
        let result = self.inner().write_metadata(&record);
        result.map_err(|e| self.fail(e))
    }

    /// Finishes the file (summary, footer), flushes it to disk and renames it into place.
    pub fn finish(mut self) -> Result<(), DatasetError> {
        let mut writer = self.writer.take().expect("finish called once");
        writer.finish().map_err(|e| self.fail(e))?;
        let buf = writer.into_inner();
        let file = buf.into_inner().map_err(|e| DatasetError::Io {
            path: self.tmp.clone(),
            source: e.into_error(),
        })?;
        file.commit().map_err(|source| DatasetError::Io {
            path: self.path.clone(),
            source,
        })
    }
}

impl Drop for JsonMcapWriter {
    fn drop(&mut self) {
        // The temporary file removes itself when the unfinished writer drops.
        self.writer.take();
    }
}

/// One message read back: topic, schema name and encodings, log time, payload.
#[derive(Debug, Clone)]
pub struct RawMessage {
    pub topic: String,
    pub schema_name: Option<String>,
    pub schema_encoding: Option<String>,
    pub message_encoding: String,
    pub log_time: u64,
    pub data: Vec<u8>,
}

/// Everything in an MCAP file that gaitforge reads: its metadata records and its messages in
/// file order.
#[derive(Debug, Clone, Default)]
pub struct McapContents {
    pub metadata: Vec<(String, BTreeMap<String, String>)>,
    pub messages: Vec<RawMessage>,
}

impl McapContents {
    /// The first metadata record called `name`.
    pub fn metadata_named(&self, name: &str) -> Option<&BTreeMap<String, String>> {
        self.metadata
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, m)| m)
    }

    /// Message count per topic.
    pub fn topic_counts(&self) -> BTreeMap<String, usize> {
        let mut counts = BTreeMap::new();
        for m in &self.messages {
            *counts.entry(m.topic.clone()).or_insert(0) += 1;
        }
        counts
    }

    /// "topic (schema) x count, ..." for error messages.
    pub fn describe(&self) -> String {
        let mut seen: BTreeMap<(String, String), usize> = BTreeMap::new();
        for m in &self.messages {
            let schema = m.schema_name.clone().unwrap_or_else(|| "no schema".into());
            *seen.entry((m.topic.clone(), schema)).or_insert(0) += 1;
        }
        if seen.is_empty() {
            return "no messages".into();
        }
        seen.iter()
            .map(|((t, s), n)| format!("{t} ({s}) x {n}"))
            .collect::<Vec<_>>()
            .join(", ")
    }
}

/// Reads a whole MCAP file: magic bytes, every record (chunk CRCs checked), metadata and
/// messages. Truncation and corruption are errors, never panics.
pub fn read_mcap(path: &Path) -> Result<McapContents, DatasetError> {
    let bytes = std::fs::read(path).map_err(|source| DatasetError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    if !bytes.starts_with(mcap::MAGIC) {
        return Err(DatasetError::NotMcap {
            path: path.to_path_buf(),
        });
    }
    let corrupt = |source| DatasetError::Corrupt {
        path: path.to_path_buf(),
        source,
    };
    let mut out = McapContents::default();
    for record in mcap::read::LinearReader::new(&bytes).map_err(corrupt)? {
        if let mcap::records::Record::Metadata(m) = record.map_err(corrupt)? {
            out.metadata.push((m.name, m.metadata));
        }
    }
    let options = mcap::read::Options::ValidateChunkCrcs.into();
    for message in mcap::MessageStream::new_with_options(&bytes, options).map_err(corrupt)? {
        let m = message.map_err(corrupt)?;
        let schema = m.channel.schema.as_ref();
        out.messages.push(RawMessage {
            topic: m.channel.topic.clone(),
            schema_name: schema.map(|s| s.name.clone()),
            schema_encoding: schema.map(|s| s.encoding.clone()),
            message_encoding: m.channel.message_encoding.clone(),
            log_time: m.log_time,
            data: m.data.into_owned(),
        });
    }
    Ok(out)
}
