//! The exact terrain collider (`src/mj/terrain_collider/`) against MuJoCo's own heightfield
//! collider on the same model and state, and against closed-form depths.

use gaitforge::mj::{Contact, Data, Model, ObjKind, TerrainCollider};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A 2 x 2 m heightfield of 41 x 41 samples (0.05 m apart, up to 0.4 m high) and one free body
/// per shape; `MARGIN` is replaced by each geom's margin attribute.
const SCENE: &str = r#"
<mujoco model="collider">
  <option timestep="0.002"/>
  <asset><hfield name="ground" nrow="41" ncol="41" size="1 1 0.4 0.1"/></asset>
  <worldbody>
    <geom name="ground" type="hfield" hfield="ground" contype="0" conaffinity="1"/>
    <body name="sphere" pos="0 0 1"><freejoint/>
      <geom name="sphere" type="sphere" size="0.05" MARGIN contype="1" conaffinity="0"/></body>
    <body name="capsule" pos="0 0 1"><freejoint/>
      <geom name="capsule" type="capsule" size="0.03 0.1" MARGIN contype="1" conaffinity="0"/></body>
    <body name="box" pos="0 0 1"><freejoint/>
      <geom name="box" type="box" size="0.08 0.05 0.03" MARGIN contype="1" conaffinity="0"/></body>
    <body name="cylinder" pos="0 0 1"><freejoint/>
      <geom name="cylinder" type="cylinder" size="0.04 0.06" MARGIN contype="1" conaffinity="0"/></body>
  </worldbody>
</mujoco>"#;

const SHAPES: [&str; 4] = ["sphere", "capsule", "box", "cylinder"];
const SIZE_Z: f64 = 0.4;
const N: usize = 41;
const STEP: f64 = 0.05;

#[derive(Clone, Copy, Debug)]
enum Ground {
    Rough,
    Slope,
    Stairs,
    Waves,
}

impl Ground {
    const ALL: [Ground; 4] = [Ground::Rough, Ground::Slope, Ground::Stairs, Ground::Waves];

    /// The stored sample at (r, c) (x = 0.05 c - 1, y = 0.05 r - 1), as a fraction of the
    /// 0.4 m elevation.
    fn sample(self, r: usize, c: usize, rng: &mut ChaCha8Rng) -> f32 {
        match self {
            // Dyadic fractions, exact in single precision: the stored slope is a true plane.
            Ground::Slope => (0.125 + c as f64 / 64.0 + r as f64 / 512.0) as f32,
            _ => (self.height(r, c, rng) / SIZE_Z) as f32,
        }
    }

    /// Height in metres at sample (r, c).
    fn height(self, r: usize, c: usize, rng: &mut ChaCha8Rng) -> f64 {
        let (x, y) = (STEP * c as f64 - 1.0, STEP * r as f64 - 1.0);
        match self {
            Ground::Rough => 0.1 + rng.random_range(0.0..0.04),
            Ground::Slope => f64::from(self.sample(r, c, rng)) * SIZE_Z,
            // 0.15 m risers every 0.25 m along x: one sample-wide slanted riser each.
            Ground::Stairs => 0.05 + 0.15 * ((x + 1.0) / 0.25).floor().min(2.0),
            Ground::Waves => {
                0.15 + 0.05
                    * (std::f64::consts::TAU * x / 0.6).sin()
                    * (std::f64::consts::TAU * y / 0.8).cos()
            }
        }
    }
}

fn scene(ground: Ground, margin: f64, seed: u64) -> (Model, Model) {
    let attr = if margin > 0.0 {
        format!("margin=\"{margin}\"")
    } else {
        String::new()
    };
    let xml = SCENE.replace("MARGIN", &attr);
    let mut m = Model::from_xml_str(&xml, "collider scene").expect("scene compiles");
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let data = m.hfield_data_of_mut(0);
    for r in 0..N {
        for c in 0..N {
            data[r * N + c] = ground.sample(r, c, &mut rng);
        }
    }
    let mut exact = m.clone();
    exact
        .set_terrain_collider(TerrainCollider::Exact)
        .expect("registry has room");
    (m, exact)
}

/// The triangulated height at (x, y), as MuJoCo splits cells (diagonal from (r, c) to
/// (r+1, c+1)), with the face's unit normal.
fn surface(m: &Model, x: f64, y: f64) -> (f64, [f64; 3]) {
    let data = m.hfield(0).data;
    let z = |r: usize, c: usize| f64::from(data[r * N + c]) * SIZE_Z;
    let fx = ((x + 1.0) / STEP).clamp(0.0, (N - 1) as f64 - 1e-9);
    let fy = ((y + 1.0) / STEP).clamp(0.0, (N - 1) as f64 - 1e-9);
    let (c, r) = (fx as usize, fy as usize);
    let (u, v) = (fx - c as f64, fy - r as f64);
    let (z00, z10, z01, z11) = (z(r, c), z(r, c + 1), z(r + 1, c), z(r + 1, c + 1));
    // Slopes dz/dx, dz/dy of the face holding (u, v).
    let (gx, gy, h) = if u >= v {
        let (gx, gy) = ((z10 - z00) / STEP, (z11 - z10) / STEP);
        (gx, gy, z00 + (z10 - z00) * u + (z11 - z10) * v)
    } else {
        let (gx, gy) = ((z11 - z01) / STEP, (z01 - z00) / STEP);
        (gx, gy, z00 + (z01 - z00) * v + (z11 - z01) * u)
    };
    let n = (gx * gx + gy * gy + 1.0).sqrt();
    (h, [-gx / n, -gy / n, 1.0 / n])
}

fn random_quat(rng: &mut ChaCha8Rng) -> [f64; 4] {
    let q: [f64; 4] = std::array::from_fn(|_| rng.random_range(-1.0..1.0));
    let n = q.iter().map(|v| v * v).sum::<f64>().sqrt().max(1e-9);
    q.map(|v| v / n)
}

/// Places every body at a random spot over the field, its centre between 3 cm under and
/// 2 cm over the height that would make its lowest point touch the ground below its centre.
fn scatter(m: &Model, d: &mut Data, rng: &mut ChaCha8Rng) {
    for b in 0..SHAPES.len() {
        let x = rng.random_range(-0.8..0.8);
        let y = rng.random_range(-0.8..0.8);
        let quat = random_quat(rng);
        let q = &mut d.qpos_mut()[7 * b..7 * b + 7];
        q[0] = x;
        q[1] = y;
        q[2] = 1.0;
        q[3..].copy_from_slice(&quat);
    }
    // Kinematics first: the geom's orientation decides how far below its centre it reaches.
    d.forward(m).expect("forward");
    for (b, shape) in SHAPES.iter().enumerate() {
        let g = m.id(ObjKind::Geom, shape).unwrap();
        let lowest = lowest_offset(m, d, g);
        let q = &mut d.qpos_mut()[7 * b..7 * b + 7];
        let (h, _) = surface(m, q[0], q[1]);
        q[2] = h + lowest + rng.random_range(-0.03..0.02);
    }
}

/// The same random poses in both models' data, kinematics and collisions computed.
fn scatter_both(mujoco: (&Model, &mut Data), exact: (&Model, &mut Data), rng: &mut ChaCha8Rng) {
    scatter(mujoco.0, mujoco.1, rng);
    exact.1.qpos_mut().copy_from_slice(mujoco.1.qpos());
    mujoco.1.forward(mujoco.0).unwrap();
    exact.1.forward(exact.0).unwrap();
}

/// How far the geom reaches below its centre, from its size and orientation.
fn lowest_offset(m: &Model, d: &Data, g: usize) -> f64 {
    let s = &m.geom_size()[3 * g..3 * g + 3];
    let r = &d.geom_xmat()[g];
    // Row 2 of the rotation: the world z components of the geom's axes.
    let (ax, ay, az) = (r[6].abs(), r[7].abs(), r[8].abs());
    match m.geom_type()[g] {
        2 => s[0],
        3 => s[0] + az * s[1],
        5 => az * s[1] + s[0] * (1.0 - r[8] * r[8]).max(0.0).sqrt(),
        6 => ax * s[0] + ay * s[1] + az * s[2],
        t => panic!("geom type {t}"),
    }
}

fn contacts_of(d: &Data, g: usize) -> Vec<Contact> {
    d.contacts()
        .iter()
        .filter(|c| c.geom[1] as usize == g || c.geom[0] as usize == g)
        .copied()
        .collect()
}

fn deepest(cs: &[Contact]) -> Option<&Contact> {
    cs.iter().min_by(|a, b| a.dist.total_cmp(&b.dist))
}

/// The angle between two vectors, accurate near zero (atan2 of the cross and dot products).
fn angle(a: &[f64], b: &[f64]) -> f64 {
    let dot: f64 = a.iter().zip(b).map(|(x, y)| x * y).sum();
    let cross = [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ];
    cross.iter().map(|v| v * v).sum::<f64>().sqrt().atan2(dot)
}

/// The smallest half-size (the radius for spheres and capsules). Compared are penetrations
/// up to half of it: deeper, a geom sits in a pocket of rough ground where "the" depth stops
/// meaning one thing (see `docs/terrain.md`); stepping keeps contacts to millimetres.
fn thickness(m: &Model, g: usize) -> f64 {
    let s = &m.geom_size()[3 * g..3 * g + 3];
    match m.geom_type()[g] {
        6 => s[0].min(s[1]).min(s[2]),
        _ => s[0],
    }
}

#[derive(Default, Debug)]
struct Tally {
    /// Configurations MuJoCo finds penetrating, by up to half the geom's thickness.
    penetrating: usize,
    missed: usize,
    /// Of those, MuJoCo's deepest contact has a surface face's normal (not a prism wall's).
    on_face: usize,
    worst_depth: f64,
    worst_angle: f64,
    /// Box: MuJoCo's deepest face contact absent from ours.
    not_found: usize,
    /// Ours shallower than MuJoCo's deepest by more than 1e-4 m.
    shallower: usize,
    /// Ours deeper than MuJoCo's deepest by more than 1e-4 m (MuJoCo's prism walls cut it).
    deeper: usize,
}

/// 3000 random poses per ground for a sphere, a capsule and a box, each compared with MuJoCo's
/// own collider on the same model and state; once without contact margin and once with
/// 1 cm (then "penetrating" means closer than the margin).
#[test]
fn contacts_match_mujoco_on_rough_slope_stair_and_wave_ground() {
    for (ground, margin) in Ground::ALL.iter().flat_map(|&g| [(g, 0.0), (g, 0.01)]) {
        let (mm, me) = scene(ground, margin, 3);
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let mut dm = Data::new(&mm);
        let mut de = Data::new(&me);
        let mut tally: Vec<Tally> = (0..3).map(|_| Tally::default()).collect();
        for _ in 0..3000 {
            scatter_both((&mm, &mut dm), (&me, &mut de), &mut rng);
            for (i, shape) in SHAPES[..3].iter().enumerate() {
                let g = mm.id(ObjKind::Geom, shape).unwrap();
                let theirs = contacts_of(&dm, g);
                let ours = contacts_of(&de, g);
                let Some(a) = deepest(&theirs) else { continue };
                if a.dist >= margin || a.dist < -0.5 * thickness(&mm, g) {
                    continue;
                }
                let t = &mut tally[i];
                t.penetrating += 1;
                let Some(b) = deepest(&ours) else {
                    t.missed += 1;
                    continue;
                };
                let diff = b.dist - a.dist;
                t.shallower += usize::from(diff > 1e-4);
                t.deeper += usize::from(diff < -1e-4);
                let (_, face) = surface(&mm, a.pos[0], a.pos[1]);
                if angle(&a.frame[..3], &face) >= 1e-3 {
                    continue;
                }
                t.on_face += 1;
                if *shape == "box" {
                    let found = ours.iter().any(|c| {
                        (c.dist - a.dist).abs() < 1e-4 && angle(&c.frame[..3], &a.frame[..3]) < 1e-3
                    });
                    t.not_found += usize::from(!found);
                } else {
                    t.worst_depth = t.worst_depth.max(diff.abs());
                    t.worst_angle = t.worst_angle.max(angle(&a.frame[..3], &b.frame[..3]));
                }
            }
        }
        for (shape, t) in SHAPES.iter().zip(&tally) {
            println!("{ground:?} margin {margin} {shape}: {t:?}");
            assert!(
                t.penetrating > 100,
                "{ground:?} {shape}: too few penetrations to judge"
            );
            assert_eq!(
                t.missed, 0,
                "{ground:?} {shape}: MuJoCo's penetrations missed"
            );
        }
        let [sphere, capsule, cuboid] = &tally[..] else {
            unreachable!()
        };
        // Spheres: MuJoCo's deepest contact is ours, every time.
        assert_eq!(
            sphere.shallower + sphere.deeper,
            0,
            "{ground:?} sphere depths differ"
        );
        for t in [sphere, capsule] {
            assert!(
                t.worst_depth < 1e-4,
                "{ground:?}: depth off by {}",
                t.worst_depth
            );
            assert!(
                t.worst_angle < 1e-3,
                "{ground:?}: normal off by {} rad",
                t.worst_angle
            );
        }
        // Boxes: MuJoCo is no reference here. Its prisms' side walls offer a box short ways
        // out, so it under-reports depth: on the plane, where the closed form holds and ours
        // meets it (`depths_on_a_plane_are_the_closed_form`), MuJoCo's deepest box contact is
        // shallower than the truth in nine cases of ten. What must hold: no penetration
        // missed, MuJoCo's deepest face contact is one of ours, and ours is not shallower,
        // bar rare pockets of rough ground where the two measures of depth part (at most 2 %;
        // 1.2 % measured, on the random ground with 1 cm margin).
        assert!(
            cuboid.not_found * 50 <= cuboid.on_face,
            "{ground:?} box: MuJoCo's face contact missing {} times in {}",
            cuboid.not_found,
            cuboid.on_face
        );
        assert!(
            cuboid.shallower * 50 <= cuboid.penetrating,
            "{ground:?} box: shallower than MuJoCo {} times in {}",
            cuboid.shallower,
            cuboid.penetrating
        );
    }
}

/// The corners of box geom g.
fn box_corners(m: &Model, d: &Data, g: usize) -> Vec<[f64; 3]> {
    let (p, r, s) = (
        d.geom_xpos()[g],
        d.geom_xmat()[g],
        &m.geom_size()[3 * g..3 * g + 3],
    );
    (0..8)
        .map(|k| {
            let l: [f64; 3] = std::array::from_fn(|i| if k >> i & 1 == 1 { s[i] } else { -s[i] });
            std::array::from_fn(|i| {
                p[i] + r[3 * i] * l[0] + r[3 * i + 1] * l[1] + r[3 * i + 2] * l[2]
            })
        })
        .collect()
}

/// On the planar slope, where the terrain is one half-space, the closed form: a sphere's
/// depth is its centre's distance to the plane less its radius, a capsule's the nearer
/// end's, a box's its lowest corner's; the normal is the plane's.
#[test]
fn depths_on_a_plane_are_the_closed_form() {
    let (mm, me) = scene(Ground::Slope, 0.0, 3);
    let mut rng = ChaCha8Rng::seed_from_u64(17);
    let mut dm = Data::new(&mm);
    let mut de = Data::new(&me);
    // The slope's plane: z = 0.4 (1/8 + c/64 + r/512) with c = (x + 1)/0.05, r = (y + 1)/0.05,
    // i.e. slopes 0.125 along x and 0.015625 along y.
    let (gx, gy) = (SIZE_Z / 64.0 / STEP, SIZE_Z / 512.0 / STEP);
    let n = {
        let l = (gx * gx + gy * gy + 1.0).sqrt();
        [-gx / l, -gy / l, 1.0 / l]
    };
    let height = |p: &[f64]| (p[2] - SIZE_Z / 8.0 - gx * (p[0] + 1.0) - gy * (p[1] + 1.0)) * n[2];
    let (mut worst_ours, mut worst_theirs, mut checked) = ([0.0f64; 3], [0.0f64; 3], [0usize; 3]);
    for _ in 0..2000 {
        scatter_both((&mm, &mut dm), (&me, &mut de), &mut rng);
        for (i, shape) in SHAPES[..3].iter().enumerate() {
            let g = mm.id(ObjKind::Geom, shape).unwrap();
            let s = &mm.geom_size()[3 * g..3 * g + 3];
            let p = de.geom_xpos()[g];
            let analytic = match i {
                0 => height(&p) - s[0],
                1 => {
                    let r = de.geom_xmat()[g];
                    let axis = [r[2] * s[1], r[5] * s[1], r[8] * s[1]];
                    let a: Vec<f64> = (0..3).map(|k| p[k] + axis[k]).collect();
                    let b: Vec<f64> = (0..3).map(|k| p[k] - axis[k]).collect();
                    height(&a).min(height(&b)) - s[0]
                }
                _ => box_corners(&mm, &de, g)
                    .iter()
                    .map(|c| height(c))
                    .fold(f64::INFINITY, f64::min),
            };
            if analytic >= 0.0 {
                continue;
            }
            checked[i] += 1;
            let ours = deepest(&contacts_of(&de, g))
                .copied()
                .expect("a penetration is found");
            worst_ours[i] = worst_ours[i].max((ours.dist - analytic).abs());
            assert!(
                angle(&ours.frame[..3], &n) < 1e-9,
                "{shape}: normal off the plane: {:?} dist {} analytic {analytic} all {:?}",
                &ours.frame[..3],
                ours.dist,
                contacts_of(&de, g)
                    .iter()
                    .map(|c| (c.dist, c.frame[0], c.frame[1], c.frame[2]))
                    .collect::<Vec<_>>()
            );
            if let Some(theirs) = deepest(&contacts_of(&dm, g)) {
                worst_theirs[i] = worst_theirs[i].max((theirs.dist - analytic).abs());
            }
        }
    }
    println!(
        "checked {checked:?}; worst depth error: ours {worst_ours:?}, MuJoCo's {worst_theirs:?}"
    );
    for i in 0..3 {
        assert!(checked[i] > 500, "too few penetrations of {}", SHAPES[i]);
        assert!(
            worst_ours[i] < 1e-9,
            "{}: depth off by {}",
            SHAPES[i],
            worst_ours[i]
        );
    }
}

/// The world-frame force that contact `i` exerts on its second geom.
fn world_force(m: &Model, d: &Data, i: usize) -> [f64; 3] {
    let f = d.contact_force(m, i);
    let fr = &d.contacts()[i].frame;
    std::array::from_fn(|k| f[0] * fr[k] + f[1] * fr[3 + k] + f[2] * fr[6 + k])
}

/// Drops each shape onto a spot where it comes to rest on terrain edges and vertices (rough
/// peaks for the box, the stair nosing for the capsule, a wave crest's saddle for the
/// sphere), lets it settle, and sums the contact forces on it: at rest they carry the
/// weight, m g, with either collider.
#[test]
fn resting_bodies_on_edges_and_vertices_carry_their_weight() {
    // (ground, shape, x, y, orientation): places where each body rests without rolling away:
    // on rough peaks, across the rim of a stair, in wave troughs (the capsule lying along y).
    let level = [1.0, 0.0, 0.0, 0.0];
    let along_y = [0.5f64.sqrt(), -(0.5f64.sqrt()), 0.0, 0.0];
    let cases = [
        (Ground::Rough, "box", 0.3, 0.2, level),
        (Ground::Stairs, "box", -0.49, 0.0, level),
        (Ground::Waves, "capsule", -0.15, 0.0, along_y),
        (Ground::Waves, "sphere", -0.15, 0.0, level),
    ];
    for (ground, shape, x, y, quat) in cases {
        let (mm, me) = scene(ground, 0.0, 3);
        let g = mm.id(ObjKind::Geom, shape).unwrap();
        let b = SHAPES.iter().position(|s| *s == shape).unwrap();
        let body = mm.geom_bodyid()[g] as usize;
        let weight = mm.body_mass()[body] * 9.81;
        let mut totals = Vec::new();
        for model in [&mm, &me] {
            let mut d = Data::new(model);
            // Park the other bodies far above the field.
            for k in 0..SHAPES.len() {
                d.qpos_mut()[7 * k + 2] = 5.0 + k as f64;
            }
            let (h, _) = surface(model, x, y);
            let q = &mut d.qpos_mut()[7 * b..7 * b + 7];
            q[0] = x;
            q[1] = y;
            q[2] = h + 0.08;
            q[3..].copy_from_slice(&quat);
            d.forward(model).unwrap();
            // Hold the other bodies where they are parked.
            for _ in 0..2500 {
                d.step(model).unwrap();
                for k in (0..SHAPES.len()).filter(|&k| k != b) {
                    d.qpos_mut()[7 * k..7 * k + 3].copy_from_slice(&[0.0, 0.0, 5.0 + k as f64]);
                    d.qvel_mut()[6 * k..6 * k + 6].fill(0.0);
                }
            }
            d.forward(model).unwrap();
            let speed: f64 = d.qvel()[6 * b..6 * b + 6]
                .iter()
                .map(|v| v * v)
                .sum::<f64>()
                .sqrt();
            assert!(
                speed < 1e-2,
                "{ground:?} {shape} with {:?} still moves ({speed})",
                model.terrain_collider()
            );
            let mut total = [0.0; 3];
            for i in 0..d.contacts().len() {
                if d.contacts()[i].geom[1] as usize == g {
                    let f = world_force(model, &d, i);
                    (0..3).for_each(|k| total[k] += f[k]);
                }
            }
            let n = d
                .contacts()
                .iter()
                .filter(|c| c.geom[1] as usize == g)
                .count();
            println!(
                "{ground:?} {shape} {:?}: {n} contacts, force {total:?}, weight {weight}",
                model.terrain_collider()
            );
            totals.push(total);
        }
        for t in &totals {
            assert!(
                (t[2] - weight).abs() < 0.02 * weight,
                "{ground:?} {shape}: {t:?} vs m g = {weight}"
            );
        }
        let diff = (0..3)
            .map(|k| (totals[0][k] - totals[1][k]).powi(2))
            .sum::<f64>()
            .sqrt();
        assert!(
            diff < 0.02 * weight,
            "{ground:?} {shape}: forces differ by {diff}"
        );
    }
}

/// A ball resting on flat ground touches one face: one contact, where MuJoCo's prisms give one
/// per prism under the ball. In the corner between a tread and the next riser it touches both.
#[test]
fn a_resting_ball_gets_one_contact_per_surface_it_touches() {
    let (mm, me) = scene(Ground::Stairs, 0.0, 3);
    let g = mm.id(ObjKind::Geom, "sphere").unwrap();
    let radius = mm.geom_size()[3 * g];
    let count = |m: &Model, x: f64, z: f64| {
        let mut d = Data::new(m);
        for k in 1..SHAPES.len() {
            d.qpos_mut()[7 * k + 2] = 5.0;
        }
        d.qpos_mut()[..3].copy_from_slice(&[x, 0.013, z]);
        d.forward(m).unwrap();
        contacts_of(&d, g)
    };
    // Mid-tread of the step at 0.2 m (x in [-0.75, -0.55)), 4 mm into it.
    let flat = count(&me, -0.66, 0.2 + radius - 0.004);
    assert_eq!(flat.len(), 1);
    assert!((flat[0].dist + 0.004).abs() < 1e-12 && (flat[0].frame[2] - 1.0).abs() < 1e-12);
    assert!(
        count(&mm, -0.66, 0.2 + radius - 0.004).len() > 1,
        "MuJoCo's prisms give several"
    );
    // In the corner: the riser rises from x = -0.55 to -0.5 (normal (-3, 0, 1)/sqrt(10)).
    // Centre 1 mm into the tread and 1 mm into the riser's plane.
    let n = [-3.0 / 10f64.sqrt(), 0.0, 1.0 / 10f64.sqrt()];
    let z = 0.2 + radius - 0.001;
    let x = -0.55 + (radius - 0.001 - (z - 0.2) * n[2]) / n[0];
    let corner = count(&me, x, z);
    assert_eq!(corner.len(), 2, "{corner:?}");
    for c in &corner {
        assert!((c.dist + 0.001).abs() < 1e-9, "{c:?}");
    }
}

/// Pairs the exact collider does not handle keep MuJoCo's function: a cylinder on the exact
/// model gets MuJoCo's contacts, bit for bit, where a sphere gets ours.
#[test]
fn unhandled_pairs_fall_back_to_mujoco() {
    let (mm, me) = scene(Ground::Rough, 0.0, 3);
    let cyl = mm.id(ObjKind::Geom, "cylinder").unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(23);
    let (mut dm, mut de) = (Data::new(&mm), Data::new(&me));
    let mut touching = 0;
    for _ in 0..300 {
        scatter_both((&mm, &mut dm), (&me, &mut de), &mut rng);
        let bits = |cs: Vec<Contact>| -> Vec<[u64; 4]> {
            cs.iter()
                .map(|c| [c.dist, c.pos[0], c.pos[1], c.pos[2]].map(f64::to_bits))
                .collect()
        };
        let theirs = bits(contacts_of(&dm, cyl));
        touching += usize::from(!theirs.is_empty());
        assert_eq!(bits(contacts_of(&de, cyl)), theirs);
    }
    assert!(
        touching > 100,
        "only {touching} cylinder contacts: the test proves nothing"
    );
    assert_eq!(me.terrain_collider(), TerrainCollider::Exact);
}
