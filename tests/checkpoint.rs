//! Checkpoints: PyTorch layout compatibility (against a file written by PyTorch), round trip,
//! and errors that name the tensor or key.

use std::path::{Path, PathBuf};

use gaitforge::checkpoint::{self, CheckpointError, CheckpointMeta};
use gaitforge::nn::gemm::cm;
use gaitforge::nn::{Activation, Lstm, Mlp, Normalizer, ParamStore};
use gaitforge::rl::amp::{AmpConfig, Discriminator};
use gaitforge::rl::{ActorCritic, ActorCriticConfig};

fn tmp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("gaitforge-ckpt-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn floats(v: &serde_json::Value) -> Vec<f32> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap() as f32)
        .collect()
}

// Reference: tests/assets/torch_reference.safetensors, written by make_torch_reference.py with
// torch.nn.Sequential(Linear(5, 4), ELU, Linear(4, 3)) and torch.nn.LSTM(3, 4, num_layers=2);
// the inputs and PyTorch's outputs are in its metadata.
#[test]
fn pytorch_written_weights_give_pytorch_outputs() {
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/assets/torch_reference.safetensors");
    let mut store = ParamStore::new();
    let mlp = Mlp::new(
        &mut store,
        "actor",
        5,
        &[4],
        3,
        Activation::Elu,
        Activation::Identity,
    );
    let lstm = Lstm::new(&mut store, "memory", 3, 4, 2);
    let meta = checkpoint::load(&path, &mut [("", &mut store)]).unwrap();
    let e = &meta.extra;
    let x = floats(&e["x"]);
    let mut tape = mlp.tape(6);
    mlp.forward(store.values(), cm(&x, 5, 6), &mut tape);
    for (a, b) in tape.output().iter().zip(floats(&e["actor_out"])) {
        assert!((a - b).abs() < 1e-5, "actor {a} vs torch {b}");
    }
    let (steps, batch) = (5, 2);
    let seq = floats(&e["seq"]);
    let mut lt = lstm.tape(batch, steps);
    lstm.forward(
        store.values(),
        cm(&seq, 3, steps * batch),
        steps,
        &floats(&e["h0"]),
        &floats(&e["c0"]),
        None,
        &mut lt,
    );
    for (a, b) in lt.output().iter().zip(floats(&e["lstm_out"])) {
        assert!((a - b).abs() < 1e-5, "lstm {a} vs torch {b}");
    }
    let (mut hn, mut cn) = (vec![0f32; 16], vec![0f32; 16]);
    lt.final_state(&mut hn, &mut cn);
    for (a, b) in hn
        .iter()
        .zip(floats(&e["hn"]))
        .chain(cn.iter().zip(floats(&e["cn"])))
    {
        assert!((a - b).abs() < 1e-5, "state {a} vs torch {b}");
    }
}

fn stage1() -> ActorCritic {
    ActorCritic::new(
        &ActorCriticConfig {
            seed: 1,
            ..Default::default()
        },
        66,
        None,
        18,
    )
}

#[test]
fn round_trip_preserves_tensors_and_metadata() {
    let dir = tmp_dir("roundtrip");
    let path = dir.join("policy.safetensors");
    let ac = stage1();
    let disc = Discriminator::new(&AmpConfig {
        seed: 2,
        ..Default::default()
    });
    let mut meta = CheckpointMeta::new(
        "actor_critic",
        &[("", &ac.params), ("discriminator.", &disc.params)],
    );
    meta.observation_layout =
        serde_json::json!({ "blocks": [["base_ang_vel", 3], ["gravity", 3], ["q", 18]] });
    let mut norm = Normalizer::new(42, 1e-4, 10.0);
    norm.update(&(0..42 * 3).map(|i| i as f32 * 0.1).collect::<Vec<_>>());
    meta.normalizers.insert("amp_state".into(), norm);
    meta.config = serde_json::to_value(ac.config()).unwrap();
    checkpoint::save(
        &path,
        &[("", &ac.params), ("discriminator.", &disc.params)],
        &meta,
    )
    .unwrap();
    let leftovers: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(
        leftovers.len(),
        1,
        "temporary file left behind: {leftovers:?}"
    );

    let mut ac2 = ActorCritic::new(
        &ActorCriticConfig {
            seed: 9,
            ..Default::default()
        },
        66,
        None,
        18,
    );
    let mut disc2 = Discriminator::new(&AmpConfig {
        seed: 8,
        ..Default::default()
    });
    assert_ne!(ac.params.values(), ac2.params.values());
    let back = checkpoint::load(
        &path,
        &mut [("", &mut ac2.params), ("discriminator.", &mut disc2.params)],
    )
    .unwrap();
    assert_eq!(ac.params.values(), ac2.params.values());
    assert_eq!(disc.params.values(), disc2.params.values());
    assert_eq!(back, meta);
    assert_eq!(back.shapes["actor.0.weight"], vec![128, 66]);
    assert_eq!(back.shapes["discriminator.trunk.0.weight"], vec![1024, 84]);
    assert_eq!(back.gaitforge_version, env!("CARGO_PKG_VERSION"));
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn truncated_and_mismatched_files_name_the_tensor() {
    let dir = tmp_dir("errors");
    let path = dir.join("p.safetensors");
    let ac = stage1();
    checkpoint::save(
        &path,
        &[("", &ac.params)],
        &CheckpointMeta::new("actor_critic", &[("", &ac.params)]),
    )
    .unwrap();
    let bytes = std::fs::read(&path).unwrap();

    let cut = dir.join("cut.safetensors");
    std::fs::write(&cut, &bytes[..bytes.len() - 1000]).unwrap();
    let mut ac2 = stage1();
    match checkpoint::load(&cut, &mut [("", &mut ac2.params)]) {
        Err(CheckpointError::TruncatedTensor { name, .. }) => {
            assert!(ac.params.find(&name).is_some(), "{name}")
        }
        other => panic!("expected TruncatedTensor, got {other:?}"),
    }
    std::fs::write(&cut, &bytes[..20]).unwrap();
    let e = checkpoint::load(&cut, &mut [("", &mut ac2.params)]).unwrap_err();
    assert!(matches!(e, CheckpointError::TruncatedHeader { .. }), "{e}");

    // A stage-1 file loaded into the stage-2 network.
    let mut teacher = ActorCritic::new(&ActorCriticConfig::stage2(), 292, None, 18);
    let e = checkpoint::load(&path, &mut [("", &mut teacher.params)]).unwrap_err();
    let msg = e.to_string();
    assert!(
        matches!(
            e,
            CheckpointError::MissingTensor { .. } | CheckpointError::Shape { .. }
        ),
        "{msg}"
    );
    assert!(msg.contains('`'), "error should name the tensor: {msg}");
    // Same names, other sizes.
    let mut wide = ActorCritic::new(&ActorCriticConfig::default(), 70, None, 18);
    match checkpoint::load(&path, &mut [("", &mut wide.params)]) {
        Err(CheckpointError::Shape {
            name,
            expected,
            found,
            ..
        }) => {
            assert_eq!(
                (name.as_str(), expected, found),
                ("actor.0.weight", vec![128, 70], vec![128, 66])
            );
        }
        other => panic!("expected Shape, got {other:?}"),
    }
    // A file with more tensors than the network.
    let mut small = ActorCritic::new(
        &ActorCriticConfig {
            actor_hidden: vec![128, 128],
            ..Default::default()
        },
        66,
        None,
        18,
    );
    let e = checkpoint::load(&path, &mut [("", &mut small.params)]).unwrap_err();
    assert!(
        matches!(
            e,
            CheckpointError::Shape { .. } | CheckpointError::UnexpectedTensor { .. }
        ),
        "{e}"
    );
    std::fs::remove_dir_all(dir).unwrap();
}
