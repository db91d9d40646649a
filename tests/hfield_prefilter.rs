//! The heightfield pre-filter (`src/mj/hfield_prefilter.rs`) against MuJoCo's own collision
//! detection: it may only discard pairs that MuJoCo finds no contact for, so contacts and
//! trajectories are the same with it on and off.
//!
//! The filter is a process-wide switch; the tests here that flip it hold `SWITCH`, so they
//! never see each other's setting. (Other test binaries are separate processes.)

use std::sync::Mutex;

use gaitforge::mj::{self, Data, Model, ObjKind};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

static SWITCH: Mutex<()> = Mutex::new(());

/// A 2 x 2 m heightfield (41 x 41 samples, 0.05 m apart, 0..0.3 m high) and one free body per
/// primitive shape; the sphere and the box carry a contact margin.
const SCENE: &str = r#"
<mujoco model="prefilter">
  <option timestep="0.005"/>
  <asset><hfield name="ground" nrow="41" ncol="41" size="1 1 0.3 0.1"/></asset>
  <worldbody>
    <geom name="ground" type="hfield" hfield="ground" contype="0" conaffinity="1"/>
    <body name="sphere" pos="0 0 1"><freejoint/>
      <geom name="sphere" type="sphere" size="0.05" margin="0.01" contype="1" conaffinity="0"/></body>
    <body name="capsule" pos="0 0 1"><freejoint/>
      <geom name="capsule" type="capsule" size="0.03 0.1" contype="1" conaffinity="0"/></body>
    <body name="box" pos="0 0 1"><freejoint/>
      <geom name="box" type="box" size="0.08 0.05 0.03" margin="0.005" contype="1" conaffinity="0"/></body>
    <body name="cylinder" pos="0 0 1"><freejoint/>
      <geom name="cylinder" type="cylinder" size="0.04 0.06" contype="1" conaffinity="0"/></body>
    <body name="ellipsoid" pos="0 0 1"><freejoint/>
      <geom name="ellipsoid" type="ellipsoid" size="0.06 0.04 0.03" contype="1" conaffinity="0"/></body>
  </worldbody>
</mujoco>"#;

const SHAPES: [&str; 5] = ["sphere", "capsule", "box", "cylinder", "ellipsoid"];

fn scene(rng: &mut ChaCha8Rng) -> Model {
    let mut m = Model::from_xml_str(SCENE, "prefilter scene").expect("scene compiles");
    // Rough ground: independent uniform samples in [0, 1] of the 0.3 m elevation.
    for h in m.hfield_data_of_mut(0) {
        *h = rng.random_range(0.0f32..1.0);
    }
    m
}

/// A random pose for every body: over the field or beside it, from 5 cm under the lowest
/// ground to 15 cm over the highest, in any orientation.
fn scatter(d: &mut Data, rng: &mut ChaCha8Rng) {
    let q = d.qpos_mut();
    for b in 0..SHAPES.len() {
        let p = &mut q[7 * b..7 * b + 7];
        p[0] = rng.random_range(-1.15..1.15);
        p[1] = rng.random_range(-1.15..1.15);
        p[2] = rng.random_range(-0.05..0.45);
        let quat: [f64; 4] = std::array::from_fn(|_| rng.random_range(-1.0..1.0));
        let n = quat.iter().map(|v| v * v).sum::<f64>().sqrt().max(1e-9);
        for (dst, v) in p[3..].iter_mut().zip(quat) {
            *dst = v / n;
        }
    }
}

/// The contact list as bits: geoms, distance, position and normal of every contact.
fn contact_bits(d: &Data) -> Vec<[u64; 9]> {
    d.contacts()
        .iter()
        .map(|c| {
            [
                c.geom[0] as u64,
                c.geom[1] as u64,
                c.dist.to_bits(),
                c.pos[0].to_bits(),
                c.pos[1].to_bits(),
                c.pos[2].to_bits(),
                c.frame[0].to_bits(),
                c.frame[1].to_bits(),
                c.frame[2].to_bits(),
            ]
        })
        .collect()
}

#[test]
fn the_prefilter_discards_only_pairs_mujoco_finds_no_contact_for() {
    let _switch = SWITCH.lock().unwrap_or_else(|e| e.into_inner());
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let m = scene(&mut rng);
    let ground = m.id(ObjKind::Geom, "ground").unwrap();
    let geoms: Vec<usize> = SHAPES
        .iter()
        .map(|s| m.id(ObjKind::Geom, s).unwrap())
        .collect();
    let mut d = Data::new(&m);
    let (mut clear, mut touching, mut near_but_kept) = (0, 0, 0);
    for _ in 0..2000 {
        scatter(&mut d, &mut rng);
        mj::set_hfield_prefilter(false);
        d.forward(&m).unwrap();
        let without = contact_bits(&d);
        for &g in &geoms {
            let contacts = d
                .contacts()
                .iter()
                .filter(|c| c.geom.contains(&(g as i32)))
                .count();
            if mj::hfield_pair_is_clear(&m, &d, ground, g) {
                clear += 1;
                assert_eq!(
                    contacts, 0,
                    "geom {g} was judged clear but MuJoCo found a contact"
                );
            } else if contacts > 0 {
                touching += 1;
            } else {
                near_but_kept += 1;
            }
        }
        mj::set_hfield_prefilter(true);
        d.forward(&m).unwrap();
        assert_eq!(
            contact_bits(&d),
            without,
            "contacts differ with the filter on"
        );
    }
    println!("clear {clear}, touching {touching}, near but kept {near_but_kept}");
    // The poses straddle the surface: all three cases must be well represented, or the test
    // would prove nothing.
    assert!(clear > 2000 && touching > 1000 && near_but_kept > 200);
}

#[test]
fn trajectories_on_rough_ground_are_the_same_with_and_without_the_prefilter() {
    let _switch = SWITCH.lock().unwrap_or_else(|e| e.into_inner());
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let m = scene(&mut rng);
    let mut start = Data::new(&m);
    scatter(&mut start, &mut rng);
    // Lift every body 0.3 m and throw it sideways, so it falls, tumbles and slides.
    for b in 0..SHAPES.len() {
        start.qpos_mut()[7 * b + 2] += 0.3;
        start.qpos_mut()[7 * b] *= 0.7;
        start.qpos_mut()[7 * b + 1] *= 0.7;
        for k in 0..6 {
            start.qvel_mut()[6 * b + k] = rng.random_range(-2.0..2.0);
        }
    }
    let run = |enabled: bool| {
        mj::set_hfield_prefilter(enabled);
        let mut d = start.duplicate(&m);
        let mut contacts = 0;
        let mut qpos = Vec::new();
        for _ in 0..600 {
            d.step(&m).unwrap();
            contacts += d.contacts().len();
            qpos.extend(d.qpos().iter().map(|v| v.to_bits()));
        }
        (qpos, contacts)
    };
    let (off, contacts) = run(false);
    let (on, contacts_on) = run(true);
    mj::set_hfield_prefilter(true);
    assert!(
        contacts > 1000,
        "the bodies should land and keep touching: {contacts}"
    );
    assert_eq!(contacts, contacts_on);
    assert!(off == on, "trajectories differ with the filter on");
}

#[test]
fn pairs_without_a_heightfield_keep_mujocos_contype_rule() {
    let _switch = SWITCH.lock().unwrap_or_else(|e| e.into_inner());
    mj::set_hfield_prefilter(true);
    // Two boxes resting on a plane, plus a third box whose contype matches nothing: it must
    // fall through the plane as with MuJoCo's built-in filter, while the other two rest.
    let xml = r#"
    <mujoco>
      <worldbody>
        <geom type="plane" size="2 2 0.1" contype="1" conaffinity="1"/>
        <body name="a" pos="0 0 0.1"><freejoint/><geom type="box" size="0.1 0.1 0.1"/></body>
        <body name="b" pos="0 0 0.35"><freejoint/><geom type="box" size="0.1 0.1 0.1"/></body>
        <body name="ghost" pos="1 1 0.1"><freejoint/>
          <geom type="box" size="0.1 0.1 0.1" contype="2" conaffinity="2"/></body>
      </worldbody>
    </mujoco>"#;
    let m = Model::from_xml_str(xml, "contype scene").unwrap();
    let mut d = Data::new(&m);
    for _ in 0..400 {
        d.step(&m).unwrap();
    }
    let z = |body: &str| d.xpos()[m.id(ObjKind::Body, body).unwrap()][2];
    // Analytic rest heights: 0.1 (half the box) and 0.3 (stacked on the first).
    assert!((z("a") - 0.1).abs() < 0.01, "a at {}", z("a"));
    assert!((z("b") - 0.3).abs() < 0.01, "b at {}", z("b"));
    // The callback must not lose MuJoCo's parent-child exclusion either: an arm overlapping its
    // parent makes no contact, while the same overlap between two unrelated bodies does.
    let xml = r#"
    <mujoco>
      <worldbody>
        <body name="parent" pos="0 0 1"><freejoint/>
          <geom type="sphere" size="0.1"/>
          <body name="child" pos="0.05 0 0"><joint type="hinge"/><geom type="sphere" size="0.1"/></body>
        </body>
        <body name="other" pos="3 0 1"><freejoint/><geom name="other" type="sphere" size="0.1"/></body>
        <body name="stranger" pos="3.05 0 1"><freejoint/><geom name="stranger" type="sphere" size="0.1"/></body>
      </worldbody>
    </mujoco>"#;
    let family = Model::from_xml_str(xml, "parent-child scene").unwrap();
    let mut fd = Data::new(&family);
    fd.forward(&family).unwrap();
    let pairs: Vec<[i32; 2]> = fd.contacts().iter().map(|c| c.geom).collect();
    let other = family.id(ObjKind::Geom, "other").unwrap() as i32;
    let stranger = family.id(ObjKind::Geom, "stranger").unwrap() as i32;
    assert_eq!(pairs.len(), 1, "{pairs:?}");
    assert!(
        pairs[0].contains(&other) && pairs[0].contains(&stranger),
        "{pairs:?}"
    );
    // 400 steps of MuJoCo's default 0.002 s = 0.8 s of free fall: z = 0.1 - 9.81 * 0.8^2 / 2
    // = -3.04 (semi-implicit Euler lands within 1 cm of it).
    assert!((z("ghost") + 3.04).abs() < 0.02, "ghost at {}", z("ghost"));
}
