use serde::{Deserialize, Serialize};

/// The terrain types a tile can have. Level property, range: docs/terrain.md, "Terrain types".
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TerrainType {
    /// Level ground (height 0).
    Flat,
    /// Smooth pyramid slope around a flat platform; the level sets the inclination.
    Slope,
    /// Pyramid slope plus interpolated uniform noise.
    RoughSlope,
    /// Pyramid stairs, platform at the bottom: leaving the platform the robot climbs.
    StairsUp,
    /// Pyramid stairs, platform on top: leaving the platform the robot descends.
    StairsDown,
    /// Random rectangular blocks (legged_gym's "discrete obstacles") around a flat platform.
    Discrete,
    /// Egg-crate waves `A sin(2 pi u / lambda) sin(2 pi v / lambda)`.
    Waves,
    /// Straight stairs climbing in +x and -x from a flat landing, constant along y (eval).
    StairsStraight,
}

impl TerrainType {
    /// Every type, in the column order the grid uses.
    pub const ALL: [TerrainType; 8] = [
        TerrainType::Flat,
        TerrainType::Slope,
        TerrainType::RoughSlope,
        TerrainType::StairsUp,
        TerrainType::StairsDown,
        TerrainType::Discrete,
        TerrainType::Waves,
        TerrainType::StairsStraight,
    ];

    /// The name used in presets (`[proportions]` keys and per-type tables).
    pub fn name(self) -> &'static str {
        match self {
            TerrainType::Flat => "flat",
            TerrainType::Slope => "slope",
            TerrainType::RoughSlope => "rough_slope",
            TerrainType::StairsUp => "stairs_up",
            TerrainType::StairsDown => "stairs_down",
            TerrainType::Discrete => "discrete",
            TerrainType::Waves => "waves",
            TerrainType::StairsStraight => "stairs_straight",
        }
    }

    /// The level property and its unit, e.g. ("inclination", "deg").
    pub fn property(self) -> (&'static str, &'static str) {
        match self {
            TerrainType::Flat => ("none", ""),
            TerrainType::Slope | TerrainType::RoughSlope => ("inclination", "deg"),
            TerrainType::StairsUp | TerrainType::StairsDown | TerrainType::StairsStraight => {
                ("step height", "m")
            }
            TerrainType::Discrete => ("block height", "m"),
            TerrainType::Waves => ("amplitude", "m"),
        }
    }
}

impl std::fmt::Display for TerrainType {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}
