//! Feet: each name of the robot TOML's `feet` is a geom, a site or a body of the MJCF
//! (looked up in that order), resolved to the one collision geom whose ground contacts count as
//! the foot's, the point whose position and velocity the rewards and observations use, and an
//! effective radius (docs/robots.md, "Feet").

use crate::mj::{GeomKind, Model, ObjKind};

/// Where a foot's position is read: a site (`site_xpos`) or a geom centre (`geom_xpos`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FootPoint {
    pub kind: ObjKind,
    pub id: usize,
}

/// How a foot's radius was found, for `robots --check`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RadiusSource {
    /// A sphere's or capsule's own radius.
    Shape,
    /// The geom's bounding sphere (a mesh, box or other shape).
    BoundingSphere,
    /// The TOML's `foot_radius`.
    Config,
}

/// One resolved foot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Foot {
    /// The collision geom whose contacts are the foot's.
    pub geom: usize,
    pub body: usize,
    pub point: FootPoint,
    /// Contact radius: shape radius plus the geom's contact margin, m.
    pub radius: f64,
    pub radius_source: RadiusSource,
    /// What the TOML's name matched.
    pub named: ObjKind,
}

/// Resolves one `feet` entry. `site` is the matching `foot_sites` entry, if the TOML gives
/// them; `radius` is the TOML's `foot_radius`. Errors are sentences for the caller to put
/// after the file and key.
pub fn resolve_foot(
    model: &Model,
    name: &str,
    site: Option<usize>,
    radius: Option<f64>,
) -> Result<Foot, String> {
    let (named, geom, point) = if let Ok(g) = model.id(ObjKind::Geom, name) {
        if !model.geom_collides(g) {
            return Err(format!(
                "geom {name:?} takes part in no collision (contype = conaffinity = 0): name a collision geom, its site or its body"
            ));
        }
        (
            ObjKind::Geom,
            g,
            FootPoint {
                kind: ObjKind::Geom,
                id: g,
            },
        )
    } else if let Ok(s) = model.id(ObjKind::Site, name) {
        let body = model.site_bodyid()[s] as usize;
        let p = &model.site_pos()[3 * s..3 * s + 3];
        let g = nearest_collision_geom(model, body, [p[0], p[1], p[2]]).ok_or_else(|| {
            format!(
                "site {name:?} is on body {:?}, which has no collision geom to touch the ground with",
                model.name(ObjKind::Body, body).unwrap_or("?")
            )
        })?;
        (
            ObjKind::Site,
            g,
            FootPoint {
                kind: ObjKind::Site,
                id: s,
            },
        )
    } else if let Ok(b) = model.id(ObjKind::Body, name) {
        let g = distal_collision_geom(model, b).ok_or_else(|| {
            format!("body {name:?} has no collision geom to touch the ground with")
        })?;
        (
            ObjKind::Body,
            g,
            FootPoint {
                kind: ObjKind::Geom,
                id: g,
            },
        )
    } else {
        return Err(format!("no geom, site or body named {name:?} in the model"));
    };
    let point = site.map_or(point, |id| FootPoint {
        kind: ObjKind::Site,
        id,
    });
    let margin = model.geom_margin()[geom];
    let (shape_radius, radius_source) = match (radius, model.geom_kind(geom)) {
        (Some(r), _) => (r, RadiusSource::Config),
        (None, GeomKind::Sphere | GeomKind::Capsule) => {
            (model.geom_size()[3 * geom], RadiusSource::Shape)
        }
        (None, _) => (model.geom_rbound()[geom], RadiusSource::BoundingSphere),
    };
    Ok(Foot {
        geom,
        body: model.geom_bodyid()[geom] as usize,
        point,
        radius: shape_radius + margin,
        radius_source,
        named,
    })
}

fn collision_geoms(model: &Model, body: usize) -> impl Iterator<Item = usize> + '_ {
    (0..model.ngeom())
        .filter(move |&g| model.geom_bodyid()[g] as usize == body && model.geom_collides(g))
}

fn distance(a: &[f64], b: [f64; 3]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y) * (x - y))
        .sum::<f64>()
        .sqrt()
}

/// The body's collision geom whose centre is nearest `point` (body frame).
fn nearest_collision_geom(model: &Model, body: usize, point: [f64; 3]) -> Option<usize> {
    let pos = model.geom_pos();
    collision_geoms(model, body).min_by(|&a, &b| {
        distance(&pos[3 * a..3 * a + 3], point).total_cmp(&distance(&pos[3 * b..3 * b + 3], point))
    })
}

/// The body's foot geom: a sphere if it has one, else the collision geom farthest from the
/// body's origin (the distal end of a lower leg).
fn distal_collision_geom(model: &Model, body: usize) -> Option<usize> {
    let pos = model.geom_pos();
    let reach = |g: usize| distance(&pos[3 * g..3 * g + 3], [0.0; 3]);
    let spheres = collision_geoms(model, body).filter(|&g| model.geom_kind(g) == GeomKind::Sphere);
    spheres
        .max_by(|&a, &b| reach(a).total_cmp(&reach(b)))
        .or_else(|| collision_geoms(model, body).max_by(|&a, &b| reach(a).total_cmp(&reach(b))))
}
