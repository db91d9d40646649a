//! Writing and reading checkpoint files: safetensors, f32 little-endian, PyTorch names and
//! layouts (`torch.nn.Linear` weight `[out, in]` row-major; LSTM `weight_ih_l{k}` with gates
//! i, f, g, o), so `safetensors.torch.load_file` gives a state dict PyTorch modules accept.
//!
//! Several parameter stores can share a file, each under a name prefix (e.g. the actor-critic
//! at `""` and the discriminator at `"discriminator."`). Writes are atomic: the file is written
//! to a temporary name in the same folder, synced, and renamed over the target.
//! Reads validate the header against the file length first, so a truncated file reports the
//! tensor it cuts, and a file that is not safetensors at all says so.

use std::borrow::Cow;
use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};

use safetensors::tensor::{Dtype, SafeTensors, View};

use super::error::CheckpointError;
use super::metadata::CheckpointMeta;
use crate::nn::ParamStore;

/// Metadata key under which the gaitforge JSON is stored.
pub const META_KEY: &str = "gaitforge";

struct F32View<'a> {
    shape: &'a [usize],
    values: &'a [f32],
}

impl View for F32View<'_> {
    fn dtype(&self) -> Dtype {
        Dtype::F32
    }
    fn shape(&self) -> &[usize] {
        self.shape
    }
    fn data(&self) -> Cow<'_, [u8]> {
        Cow::Owned(self.values.iter().flat_map(|v| v.to_le_bytes()).collect())
    }
    fn data_len(&self) -> usize {
        self.values.len() * 4
    }
}

fn io<'a>(path: &'a Path, op: &'static str) -> impl FnOnce(std::io::Error) -> CheckpointError + 'a {
    move |source| CheckpointError::Io {
        path: path.to_path_buf(),
        op,
        source,
    }
}

/// Writes `stores` (prefix, store) and `meta` to `path` atomically.
pub fn save(
    path: &Path,
    stores: &[(&str, &ParamStore)],
    meta: &CheckpointMeta,
) -> Result<(), CheckpointError> {
    let mut views = Vec::new();
    for (prefix, store) in stores {
        for t in store.specs() {
            views.push((
                format!("{prefix}{}", t.name),
                F32View {
                    shape: &t.shape,
                    values: store.get(t.id),
                },
            ));
        }
    }
    let json = serde_json::to_string(meta).map_err(|source| CheckpointError::BadMetadata {
        path: path.to_path_buf(),
        key: META_KEY.into(),
        source,
    })?;
    let info = HashMap::from([
        (META_KEY.to_string(), json),
        ("format".to_string(), "pt".to_string()),
    ]);
    let bytes =
        safetensors::serialize(views, Some(info)).map_err(|source| CheckpointError::Format {
            path: path.to_path_buf(),
            source,
        })?;
    crate::atomic_write::write_atomic(path, &bytes).map_err(io(path, "writing"))
}

/// The longest header the safetensors format allows (the library's own limit).
const MAX_HEADER_LEN: u64 = 100_000_000;

/// One tensor's header entry: dtype name and shape.
struct TensorEntry {
    dtype: String,
    shape: Vec<usize>,
}

/// Checks the header against the file length; returns the tensor table by name.
fn validate(path: &Path, bytes: &[u8]) -> Result<BTreeMap<String, TensorEntry>, CheckpointError> {
    let len = bytes.len() as u64;
    if len < 8 {
        return Err(CheckpointError::TruncatedHeader {
            path: path.into(),
            needed: 8,
            len,
        });
    }
    let n = u64::from_le_bytes(bytes[..8].try_into().expect("8 bytes"));
    let foreign = |reason: String| CheckpointError::NotSafetensors {
        path: path.into(),
        reason,
    };
    // A file cut short keeps a sane length and the header's opening brace; anything else
    // that fails here was never a safetensors file.
    if n > MAX_HEADER_LEN {
        return Err(foreign(format!(
            "its first 8 bytes declare a header of {n} bytes, more than a safetensors header \
             may have ({MAX_HEADER_LEN})"
        )));
    }
    if bytes.get(8).is_some_and(|&b| b != b'{') {
        return Err(foreign("the header does not start with `{`".into()));
    }
    if n.saturating_add(8) > len {
        return Err(CheckpointError::TruncatedHeader {
            path: path.into(),
            needed: n.saturating_add(8),
            len,
        });
    }
    let bad = |detail: String| CheckpointError::BadHeader {
        path: path.into(),
        detail,
    };
    let header: serde_json::Value = serde_json::from_slice(&bytes[8..8 + n as usize])
        .map_err(|e| foreign(format!("the header is not JSON: {e}")))?;
    let obj = header
        .as_object()
        .ok_or_else(|| bad("not a JSON object".into()))?;
    let available = len - 8 - n;
    let mut table = BTreeMap::new();
    for (name, info) in obj.iter().filter(|(k, _)| k.as_str() != "__metadata__") {
        let dtype = info["dtype"]
            .as_str()
            .ok_or_else(|| bad(format!("tensor `{name}` has no dtype")))?
            .to_string();
        let shape: Vec<usize> = serde_json::from_value(info["shape"].clone())
            .map_err(|e| bad(format!("tensor `{name}` shape: {e}")))?;
        let off: [u64; 2] = serde_json::from_value(info["data_offsets"].clone())
            .map_err(|e| bad(format!("tensor `{name}` data_offsets: {e}")))?;
        if off[1] > available {
            return Err(CheckpointError::TruncatedTensor {
                path: path.into(),
                name: name.clone(),
                end: off[1],
                available,
            });
        }
        table.insert(name.clone(), TensorEntry { dtype, shape });
    }
    Ok(table)
}

/// Reads `path` into `stores` (prefix, store): every tensor of every store must be present with
/// its shape, and the file may hold nothing else. Returns the metadata.
pub fn load(
    path: &Path,
    stores: &mut [(&str, &mut ParamStore)],
) -> Result<CheckpointMeta, CheckpointError> {
    let bytes = std::fs::read(path).map_err(io(path, "reading"))?;
    let table = validate(path, &bytes)?;
    let st = SafeTensors::deserialize(&bytes).map_err(|source| CheckpointError::Format {
        path: path.into(),
        source,
    })?;
    let mut wanted = std::collections::BTreeSet::new();
    for (prefix, store) in stores.iter_mut() {
        let specs: Vec<_> = store.specs().to_vec();
        for t in specs {
            let name = format!("{prefix}{}", t.name);
            let Some(TensorEntry { dtype, shape }) = table.get(&name) else {
                return Err(CheckpointError::MissingTensor {
                    path: path.into(),
                    name,
                });
            };
            if dtype != "F32" {
                return Err(CheckpointError::Dtype {
                    path: path.into(),
                    name,
                    found: dtype.clone(),
                });
            }
            if *shape != t.shape {
                return Err(CheckpointError::Shape {
                    path: path.into(),
                    name,
                    expected: t.shape.clone(),
                    found: shape.clone(),
                });
            }
            let view = st.tensor(&name).map_err(|source| CheckpointError::Format {
                path: path.into(),
                source,
            })?;
            for (v, c) in store
                .get_mut(t.id)
                .iter_mut()
                .zip(view.data().chunks_exact(4))
            {
                *v = f32::from_le_bytes(c.try_into().expect("4 bytes"));
            }
            wanted.insert(name);
        }
    }
    if let Some(name) = table.keys().find(|k| !wanted.contains(*k)) {
        return Err(CheckpointError::UnexpectedTensor {
            path: path.into(),
            name: name.clone(),
        });
    }
    read_meta(path, &bytes)
}

/// Reads only the metadata of a checkpoint.
pub fn load_metadata(path: &Path) -> Result<CheckpointMeta, CheckpointError> {
    let bytes = std::fs::read(path).map_err(io(path, "reading"))?;
    validate(path, &bytes)?;
    read_meta(path, &bytes)
}

fn read_meta(path: &Path, bytes: &[u8]) -> Result<CheckpointMeta, CheckpointError> {
    let (_, meta) =
        SafeTensors::read_metadata(bytes).map_err(|source| CheckpointError::Format {
            path: path.into(),
            source,
        })?;
    let json = meta
        .metadata()
        .as_ref()
        .and_then(|m| m.get(META_KEY))
        .ok_or_else(|| CheckpointError::MissingMetadata {
            path: path.into(),
            key: META_KEY.into(),
        })?;
    serde_json::from_str(json).map_err(|source| CheckpointError::BadMetadata {
        path: PathBuf::from(path),
        key: META_KEY.into(),
        source,
    })
}

#[cfg(test)]
mod tests {
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    use super::*;

    /// A valid file: one 2 x 3 f32 tensor `w` (24 data bytes) after the header.
    fn one_tensor_file() -> Vec<u8> {
        let values = [1.0f32, 2.0, 3.0, 4.0, 5.0, 6.0];
        let view = F32View {
            shape: &[2, 3],
            values: &values,
        };
        safetensors::serialize([("w", view)], None).unwrap()
    }

    fn check(bytes: &[u8]) -> Result<BTreeMap<String, TensorEntry>, CheckpointError> {
        validate(Path::new("x.safetensors"), bytes)
    }

    #[test]
    fn other_files_are_not_safetensors_and_cut_files_are_truncated() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let random: Vec<u8> = (0..4096).map(|_| rng.random::<u8>()).collect();
        let text = b"robot = \"hexapod\"\niterations = 600\n".to_vec();
        // A plausible length, then a JSON array instead of an object.
        let mut array = 2u64.to_le_bytes().to_vec();
        array.extend_from_slice(b"[]");
        // A plausible length and an opening brace, then no JSON.
        let mut broken = 5u64.to_le_bytes().to_vec();
        broken.extend_from_slice(b"{abc}");
        for (what, bytes) in [
            ("random", &random),
            ("text", &text),
            ("array", &array),
            ("broken", &broken),
        ] {
            let e = check(bytes).err().unwrap();
            assert!(
                matches!(e, CheckpointError::NotSafetensors { .. }),
                "{what}: {e}"
            );
            assert!(
                e.to_string()
                    .contains("x.safetensors: not a safetensors file"),
                "{e}"
            );
        }

        let good = one_tensor_file();
        let table = check(&good).unwrap();
        assert_eq!(table["w"].shape, vec![2, 3]);
        let header_end = good.len() - 24;
        for cut in [0, 7, 8, 9, header_end - 1] {
            let e = check(&good[..cut]).err().unwrap();
            assert!(
                matches!(e, CheckpointError::TruncatedHeader { .. }),
                "cut at {cut}: {e}"
            );
        }
        match check(&good[..good.len() - 4]).err().unwrap() {
            CheckpointError::TruncatedTensor {
                name,
                end,
                available,
                ..
            } => assert_eq!((name.as_str(), end, available), ("w", 24, 20)),
            other => panic!("expected TruncatedTensor, got {other}"),
        }
    }

    #[test]
    fn load_metadata_of_a_random_file_says_what_it_is() {
        let dir = std::env::temp_dir().join(format!("gaitforge-notst-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("x.safetensors");
        std::fs::write(&path, b"not a checkpoint, just some text\n").unwrap();
        let e = load_metadata(&path).unwrap_err().to_string();
        assert!(
            e.contains("not a safetensors file") && !e.contains("truncated"),
            "{e}"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
