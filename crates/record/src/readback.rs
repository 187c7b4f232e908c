//! Reads an `.rrd` back with Rerun's own decoder: per entity the components it holds and its
//! scalar series and texts on the `sim_time` timeline. Used by the tests and by anyone who
//! wants to check a recording without a viewer. A file cut short (the writer killed) is read
//! up to its last complete message.

use std::collections::BTreeMap;
use std::io::BufReader;
use std::path::{Path, PathBuf};

use rerun::external::arrow::array::Array;
use rerun::external::re_log_encoding::DecoderApp;
use rerun::external::re_log_types::LogMsg;
use rerun::log::Chunk;

/// What one entity holds.
#[derive(Debug, Clone, Default)]
pub struct EntityData {
    /// Component identifiers seen (e.g. `Scalars:scalars`, `Mesh3D:vertex_positions`).
    pub components: Vec<String>,
    /// Whether any of its data is static.
    pub is_static: bool,
    /// Rows on the `sim_time` timeline, and the chunks that hold them.
    pub rows: usize,
    pub chunks: usize,
    /// `(sim_time [s], value)` of a scalar series, in time order.
    pub scalars: Vec<(f64, f64)>,
    /// Texts (text logs and documents).
    pub texts: Vec<String>,
    /// Per component, the `sim_time` \[s\] of each row that holds it (in file order).
    pub component_times: BTreeMap<String, Vec<f64>>,
}

/// A recording read back.
#[derive(Debug, Clone, Default)]
pub struct Readback {
    /// Entity path (without the leading `/`) → its data.
    pub entities: BTreeMap<String, EntityData>,
    /// Data chunks decoded.
    pub chunks: usize,
    /// Whether a blueprint (layout) came with the recording.
    pub has_blueprint: bool,
    /// The decoding error that ended the file early, if any (a cut-short file).
    pub truncated: Option<String>,
    /// The chunks of the run the file's footer indexes (none: the file has no footer, and
    /// `rerun rrd verify` reports it).
    pub indexed: Option<usize>,
}

impl Readback {
    pub fn entity(&self, path: &str) -> Option<&EntityData> {
        self.entities.get(path)
    }

    /// The `(t, value)` series at `path` (empty if absent).
    pub fn series(&self, path: &str) -> &[(f64, f64)] {
        self.entity(path).map_or(&[], |e| &e.scalars)
    }
}

/// Why a recording could not be read.
#[derive(Debug, thiserror::Error)]
pub enum ReadError {
    #[error("{path}: {source}")]
    Open {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{path}: not a readable .rrd: {reason}")]
    NotRrd { path: PathBuf, reason: String },
    #[error("{path}: a chunk could not be decoded: {source}")]
    Chunk {
        path: PathBuf,
        source: rerun::log::ChunkError,
    },
}

/// Reads the file. Fails only if it is not an `.rrd` at all.
pub fn read_rrd(path: &Path) -> Result<Readback, ReadError> {
    let f = std::fs::File::open(path).map_err(|source| ReadError::Open {
        path: path.to_path_buf(),
        source,
    })?;
    let mut it = DecoderApp::decode_eager(BufReader::new(f)).map_err(|e| ReadError::NotRrd {
        path: path.to_path_buf(),
        reason: e.to_string(),
    })?;
    let mut out = Readback::default();
    let scalars_id = rerun::Scalars::descriptor_scalars().component;
    let log_text_id = rerun::TextLog::descriptor_text().component;
    let doc_text_id = rerun::TextDocument::descriptor_text().component;
    for msg in it.by_ref() {
        let msg = match msg {
            Ok(m) => m,
            Err(e) => {
                out.truncated = Some(e.to_string());
                break;
            }
        };
        let LogMsg::ArrowMsg(store, arrow) = &msg else {
            continue;
        };
        if store.is_blueprint() {
            out.has_blueprint = true;
            continue;
        }
        let chunk = Chunk::from_arrow_msg(arrow).map_err(|source| ReadError::Chunk {
            path: path.to_path_buf(),
            source,
        })?;
        out.chunks += 1;
        let name = chunk.entity_path().to_string();
        let e = out
            .entities
            .entry(name.trim_start_matches('/').to_string())
            .or_default();
        for d in chunk.component_descriptors() {
            let c = d.component.to_string();
            if !e.components.contains(&c) {
                e.components.push(c);
            }
        }
        e.is_static |= chunk.is_static();
        e.chunks += 1;
        let times: Vec<f64> = chunk
            .timelines()
            .get(&rerun::TimelineName::from(super::TIMELINE))
            .map(|tc| tc.times_raw().iter().map(|&ns| ns as f64 * 1e-9).collect())
            .unwrap_or_default();
        e.rows += times.len();
        for col in chunk.components().0.values() {
            let held = e
                .component_times
                .entry(col.descriptor.component.to_string())
                .or_default();
            for (i, t) in times.iter().enumerate() {
                if col.list_array.is_valid(i) {
                    held.push(*t);
                }
            }
        }
        for (t, v) in times.iter().zip(chunk.iter_slices::<f64>(scalars_id)) {
            if let Some(&v) = v.first() {
                e.scalars.push((*t, v));
            }
        }
        for id in [log_text_id, doc_text_id] {
            for texts in chunk.iter_slices::<String>(id) {
                e.texts.extend(texts.iter().map(|s| s.to_string()));
            }
        }
    }
    for e in out.entities.values_mut() {
        e.scalars.sort_by(|a, b| a.0.total_cmp(&b.0));
    }
    out.indexed = it
        .rrd_manifests()
        .map_err(|e| ReadError::NotRrd {
            path: path.to_path_buf(),
            reason: format!("its footer: {e}"),
        })?
        .iter()
        .find(|m| !m.store_id.is_blueprint())
        .map(|m| m.data.num_rows());
    Ok(out)
}
