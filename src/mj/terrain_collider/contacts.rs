//! The contacts one geom makes with the terrain, before they go back to MuJoCo.

use super::surface::V3;

/// MuJoCo's per-pair limit for heightfield collisions (`mjMAXCONPAIR`): returning more is a
/// fatal error, so the set keeps the deepest this many.
pub(crate) const MAX_CONTACTS: usize = 50;

/// One contact in the heightfield frame: `dist` < 0 is penetration; `normal` is a unit vector
/// from the terrain to the geom; `pos` lies midway between the two surfaces.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct SurfaceContact {
    pub dist: f64,
    pub pos: V3,
    pub normal: V3,
}

impl SurfaceContact {
    /// A contact between terrain point `q` and the geom, `dist` along `normal`.
    pub fn at(q: V3, normal: V3, dist: f64) -> Self {
        SurfaceContact {
            dist,
            pos: q + normal * (0.5 * dist),
            normal,
        }
    }
}

/// At most [`MAX_CONTACTS`] contacts, duplicates (the same point and normal reached through
/// two coplanar faces) merged; when full, a deeper contact replaces the shallowest.
pub(crate) struct ContactSet {
    items: [SurfaceContact; MAX_CONTACTS],
    len: usize,
}

impl ContactSet {
    pub fn new() -> Self {
        let zero = SurfaceContact {
            dist: 0.0,
            pos: V3::zeros(),
            normal: V3::zeros(),
        };
        ContactSet {
            items: [zero; MAX_CONTACTS],
            len: 0,
        }
    }

    pub fn clear(&mut self) {
        self.len = 0;
    }

    pub fn as_slice(&self) -> &[SurfaceContact] {
        &self.items[..self.len]
    }

    pub fn len(&self) -> usize {
        self.len
    }

    pub fn push(&mut self, c: SurfaceContact) {
        const SAME: f64 = 1e-10;
        let duplicate = self.as_slice().iter().any(|o| {
            (o.pos - c.pos).norm_squared() < SAME * SAME
                && (o.normal - c.normal).norm_squared() < SAME * SAME
        });
        if duplicate {
            return;
        }
        if self.len < MAX_CONTACTS {
            self.items[self.len] = c;
            self.len += 1;
            return;
        }
        let (worst, _) =
            self.as_slice()
                .iter()
                .enumerate()
                .fold((0, f64::NEG_INFINITY), |best, (i, o)| {
                    if o.dist > best.1 { (i, o.dist) } else { best }
                });
        if c.dist < self.items[worst].dist {
            self.items[worst] = c;
        }
    }
}
