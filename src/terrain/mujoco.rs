//! The grid as a MuJoCo heightfield.
//!
//! [`terrain_scene`] edits a parsed scene (MuJoCo's `mjSpec`, so includes and asset paths
//! resolve as MuJoCo resolves them): the world body's floor plane becomes a geom of a new
//! `<hfield name="terrain">`, keeping the floor's name, class, friction and look; a scene
//! without a floor gets a new geom named "terrain". The hfield size (including the elevation
//! scale set from the data) and the geom position are set before compiling, so MuJoCo's
//! bounding volumes are computed from them. After compiling, [`write_heights`] puts the
//! heights into `hfield_data`, normalized to [0, 1]: world z = pos_z + data * size[2] equals
//! the generated height. The geom sits at pos_z = the lowest height, size[2] = max - min.
//! The floor rules are in docs/robots.md, "Scenes".

use std::path::Path;

use super::{HeightGrid, TerrainError};
use crate::mj::{GeomKind, HfieldShape, Model, ObjKind, Spec, WorldGeom};

/// Name of the heightfield asset and of its geom.
pub const TERRAIN_NAME: &str = "terrain";
/// Name of the plane a terrain replaces when a scene has several.
pub const FLOOR_NAME: &str = "floor";

/// Indices of the terrain in a compiled scene.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TerrainHandle {
    pub geom: usize,
    pub hfield: usize,
}

/// Where the heightfield sits: geom position and hfield size, from the grid's extent and range.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Placement {
    /// Geom position (world), m: the grid's centre in x, y and its lowest height in z.
    pub pos: [f64; 3],
    /// MuJoCo hfield size: (radius_x, radius_y, elevation_z, base_z), m.
    pub size: [f64; 4],
}

/// The smallest elevation scale used for a flat grid (MuJoCo wants it positive).
pub const MIN_ELEVATION: f64 = 1e-3;

impl Placement {
    pub fn of(grid: &HeightGrid) -> Placement {
        let o = grid.origin();
        let f = grid.far_corner();
        let (lo, hi) = grid.range();
        let (lo, hi) = (lo as f64, hi as f64);
        Placement {
            pos: [(o[0] + f[0]) / 2.0, (o[1] + f[1]) / 2.0, lo],
            size: [
                (f[0] - o[0]) / 2.0,
                (f[1] - o[1]) / 2.0,
                (hi - lo).max(MIN_ELEVATION),
                grid.spec().base_thickness,
            ],
        }
    }
}

/// The world geom a terrain replaces: `None` when the scene has no plane (a geom is added).
/// Several planes: the one named [`FLOOR_NAME`]. A rotated or displaced plane is refused,
/// since the terrain's own placement would silently move the ground.
pub fn choose_floor(geoms: &[WorldGeom], source: &Path) -> Result<Option<usize>, TerrainError> {
    let err = |reason: String| TerrainError::Mjcf {
        path: source.to_path_buf(),
        reason,
    };
    let label = |g: &WorldGeom| match &g.name {
        Some(n) => format!("<geom name=\"{n}\">"),
        None => format!("the unnamed world geom number {}", g.index + 1),
    };
    let planes: Vec<&WorldGeom> = geoms.iter().filter(|g| g.is_plane).collect();
    let floor = match planes.as_slice() {
        [] => return Ok(None),
        [one] => *one,
        several => several
            .iter()
            .find(|g| g.name.as_deref() == Some(FLOOR_NAME))
            .copied()
            .ok_or_else(|| {
                let names: Vec<String> = several.iter().map(|g| label(g)).collect();
                err(format!(
                    "the world body has {} planes ({}): name the ground \"{FLOOR_NAME}\"",
                    several.len(),
                    names.join(", ")
                ))
            })?,
    };
    if floor.rotated {
        return Err(err(format!(
            "{} is rotated: a tilted floor cannot become the terrain",
            label(floor)
        )));
    }
    if floor.pos != [0.0; 3] {
        return Err(err(format!(
            "{} sits at {:?}: the terrain replaces a floor at the origin",
            label(floor),
            floor.pos
        )));
    }
    Ok(Some(floor.index))
}

/// Puts the grid's heightfield into `spec` in place of its floor (see the module doc).
pub fn terrain_scene(spec: &mut Spec, grid: &HeightGrid) -> Result<(), TerrainError> {
    let source = spec.source().to_path_buf();
    let floor = choose_floor(&spec.world_geoms()?, &source)?;
    let p = Placement::of(grid);
    let shape = HfieldShape {
        nrow: grid.ny(),
        ncol: grid.nx(),
        size: p.size,
    };
    spec.put_heightfield(TERRAIN_NAME, shape, floor, p.pos)?;
    Ok(())
}

/// Compiles `spec` with its floor replaced by the grid, and writes the heights.
pub fn terrain_model_from_spec(
    mut spec: Spec,
    grid: &HeightGrid,
) -> Result<(Model, TerrainHandle), TerrainError> {
    terrain_scene(&mut spec, grid)?;
    let mut model = spec.compile()?;
    let handle = terrain_handle(&model)?;
    write_heights(&mut model, handle, grid)?;
    Ok((model, handle))
}

/// Parses the scene file at `path`, replaces its floor by the grid, compiles, writes heights.
pub fn terrain_model_from_path(
    path: &Path,
    grid: &HeightGrid,
) -> Result<(Model, TerrainHandle), TerrainError> {
    terrain_model_from_spec(Spec::from_path(path)?, grid)
}

/// As [`terrain_model_from_path`], for an MJCF document in memory (`source` names it).
pub fn terrain_model(
    robot_xml: &str,
    grid: &HeightGrid,
    source: &Path,
) -> Result<(Model, TerrainHandle), TerrainError> {
    terrain_model_from_spec(Spec::from_xml_str(robot_xml, source)?, grid)
}

/// The terrain's hfield and the geom that uses it, in a compiled scene.
pub fn terrain_handle(model: &Model) -> Result<TerrainHandle, TerrainError> {
    let hfield = model.id(ObjKind::Hfield, TERRAIN_NAME)?;
    let geom = (0..model.ngeom())
        .find(|&g| {
            model.geom_kind(g) == GeomKind::Hfield && model.geom_dataid()[g] as usize == hfield
        })
        .ok_or_else(|| TerrainError::Hfield {
            model: model.source().to_path_buf(),
            hfield: TERRAIN_NAME.into(),
            reason: "no geom uses it".into(),
        })?;
    Ok(TerrainHandle { geom, hfield })
}

/// Writes the grid into the compiled heightfield, normalized by the geom's z position and the
/// hfield's elevation scale. The grid must have the model's shape and extent and fit its
/// elevation range (a regenerated grid with another seed may not: rebuild the model then).
/// Takes `&mut Model`, so no thread steps meanwhile.
pub fn write_heights(
    model: &mut Model,
    handle: TerrainHandle,
    grid: &HeightGrid,
) -> Result<(), TerrainError> {
    let hf = model.hfield(handle.hfield);
    let fail = |reason: String| TerrainError::Hfield {
        model: model.source().to_path_buf(),
        hfield: TERRAIN_NAME.into(),
        reason,
    };
    if hf.nrow != grid.ny() || hf.ncol != grid.nx() {
        return Err(fail(format!(
            "the model has {} x {} samples, the grid {} x {}",
            hf.nrow,
            hf.ncol,
            grid.ny(),
            grid.nx()
        )));
    }
    let want = Placement::of(grid);
    let pos_z = model.geom_pos()[3 * handle.geom + 2];
    let elev = hf.size[2];
    for i in 0..2 {
        if (hf.size[i] - want.size[i]).abs() > 1e-9 * want.size[i].max(1.0) {
            return Err(fail(format!(
                "the model's radius {} differs from the grid's {}",
                hf.size[i], want.size[i]
            )));
        }
    }
    let (lo, hi) = grid.range();
    let tol = 1e-6;
    if (lo as f64) < pos_z - tol || hi as f64 > pos_z + elev + tol {
        return Err(fail(format!(
            "heights [{lo}, {hi}] m do not fit the model's range [{pos_z}, {}] m",
            pos_z + elev
        )));
    }
    let data = model.hfield_data_of_mut(handle.hfield);
    for (d, &z) in data.iter_mut().zip(grid.heights()) {
        *d = ((z as f64 - pos_z) / elev).clamp(0.0, 1.0) as f32;
    }
    Ok(())
}
