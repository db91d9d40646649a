/// Ground height under a world point: what height scans, base-height and swing-height terms
/// measure against.
pub trait GroundHeight: Send + Sync {
    /// World z of the ground surface at (x, y), m.
    fn height(&self, x: f64, y: f64) -> f64;
}

/// A flat floor at z = 0.
#[derive(Debug, Clone, Copy, Default)]
pub struct FlatGround;

impl GroundHeight for FlatGround {
    fn height(&self, _x: f64, _y: f64) -> f64 {
        0.0
    }
}

impl GroundHeight for super::HeightGrid {
    fn height(&self, x: f64, y: f64) -> f64 {
        super::HeightGrid::height(self, x, y)
    }
}
