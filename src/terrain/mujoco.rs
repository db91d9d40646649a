//! The grid as a MuJoCo heightfield.
//!
//! [`terrain_mjcf`] rewrites a robot scene so that its `<geom name="floor" type="plane"/>`
//! becomes `<geom name="terrain" type="hfield" hfield="terrain"/>` with a matching
//! `<hfield name="terrain" nrow ncol size/>` asset; the size (including the elevation scale
//! set from the data) and the geom position are written in the XML, so MuJoCo's bounding
//! volumes are computed from them at compile time. After compiling, [`write_heights`] puts the
//! heights into `hfield_data`, normalized to [0, 1]: world z = pos_z + data * size[2] equals
//! the generated height. The geom sits at pos_z = the lowest height, size[2] = max - min.

use std::path::Path;

use super::{HeightGrid, TerrainError};
use crate::mj::{Model, ObjKind};

/// Name of the heightfield asset and of its geom.
pub const TERRAIN_NAME: &str = "terrain";
/// Name of the plane geom that [`terrain_mjcf`] replaces.
pub const FLOOR_NAME: &str = "floor";

/// Indices of the terrain in a compiled scene.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TerrainHandle {
    pub geom: usize,
    pub hfield: usize,
}

/// A start tag in an XML text: byte span, element name, attributes, whether it ends in `/>`.
#[derive(Debug)]
struct Tag<'a> {
    start: usize,
    end: usize,
    name: &'a str,
    attrs: Vec<(&'a str, &'a str)>,
    self_closing: bool,
}

/// Start tags of `xml` in document order, skipping comments, processing instructions,
/// declarations, CDATA and end tags. Enough XML for MJCF; not a validating parser.
fn start_tags(xml: &str) -> Result<Vec<Tag<'_>>, String> {
    let mut tags = Vec::new();
    let mut i = 0;
    let bytes = xml.as_bytes();
    while let Some(off) = xml[i..].find('<') {
        let start = i + off;
        let rest = &xml[start..];
        let skip_to = |pat: &str| {
            rest.find(pat)
                .map(|e| start + e + pat.len())
                .ok_or_else(|| format!("unterminated markup at byte {start}"))
        };
        if rest.starts_with("<!--") {
            i = skip_to("-->")?;
            continue;
        }
        if rest.starts_with("<![CDATA[") {
            i = skip_to("]]>")?;
            continue;
        }
        if rest.starts_with("<?") || rest.starts_with("<!") || rest.starts_with("</") {
            i = skip_to(">")?;
            continue;
        }
        // A start tag: name, then attributes name="value" or name='value'.
        let mut j = start + 1;
        while j < bytes.len()
            && !bytes[j].is_ascii_whitespace()
            && bytes[j] != b'>'
            && bytes[j] != b'/'
        {
            j += 1;
        }
        let name = &xml[start + 1..j];
        let mut attrs = Vec::new();
        loop {
            while j < bytes.len() && bytes[j].is_ascii_whitespace() {
                j += 1;
            }
            if j >= bytes.len() {
                return Err(format!("unterminated tag <{name}> at byte {start}"));
            }
            if bytes[j] == b'>' {
                tags.push(Tag {
                    start,
                    end: j + 1,
                    name,
                    attrs,
                    self_closing: false,
                });
                i = j + 1;
                break;
            }
            if xml[j..].starts_with("/>") {
                tags.push(Tag {
                    start,
                    end: j + 2,
                    name,
                    attrs,
                    self_closing: true,
                });
                i = j + 2;
                break;
            }
            let k = j;
            while j < bytes.len() && bytes[j] != b'=' && !bytes[j].is_ascii_whitespace() {
                j += 1;
            }
            let key = &xml[k..j];
            while j < bytes.len() && bytes[j].is_ascii_whitespace() {
                j += 1;
            }
            if j >= bytes.len() || bytes[j] != b'=' {
                return Err(format!("attribute `{key}` of <{name}> has no value"));
            }
            j += 1;
            while j < bytes.len() && bytes[j].is_ascii_whitespace() {
                j += 1;
            }
            let quote = *bytes
                .get(j)
                .ok_or_else(|| format!("unterminated tag <{name}>"))?;
            if quote != b'"' && quote != b'\'' {
                return Err(format!("attribute `{key}` of <{name}> is not quoted"));
            }
            let close = xml[j + 1..]
                .find(quote as char)
                .ok_or_else(|| format!("unterminated attribute `{key}` of <{name}>"))?;
            attrs.push((key, &xml[j + 1..j + 1 + close]));
            j = j + 1 + close + 1;
        }
    }
    Ok(tags)
}

fn attr<'a>(tag: &Tag<'a>, key: &str) -> Option<&'a str> {
    tag.attrs.iter().find(|(k, _)| *k == key).map(|(_, v)| *v)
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

/// Replaces the floor plane of `robot_xml` by the grid's heightfield (see the module doc).
/// `source` names the document in errors. Attributes of the floor other than its name, type,
/// size and (zero) position carry over (friction, condim, solref, rgba, class, ...).
pub fn terrain_mjcf(
    robot_xml: &str,
    grid: &HeightGrid,
    source: &Path,
) -> Result<String, TerrainError> {
    let err = |reason: String| TerrainError::Mjcf {
        path: source.to_path_buf(),
        reason,
    };
    let tags = start_tags(robot_xml).map_err(err)?;
    for t in &tags {
        if (t.name == "geom" || t.name == "hfield") && attr(t, "name") == Some(TERRAIN_NAME) {
            return Err(err(format!(
                "it already has a <{}> named \"{TERRAIN_NAME}\"",
                t.name
            )));
        }
    }
    let floors: Vec<&Tag> = tags
        .iter()
        .filter(|t| t.name == "geom" && attr(t, "name") == Some(FLOOR_NAME))
        .collect();
    let floor = match floors.as_slice() {
        [one] => *one,
        [] => return Err(err(format!("no <geom name=\"{FLOOR_NAME}\"> to replace"))),
        _ => return Err(err(format!("more than one <geom name=\"{FLOOR_NAME}\">"))),
    };
    if attr(floor, "type") != Some("plane") {
        return Err(err(format!(
            "<geom name=\"{FLOOR_NAME}\"> has type {:?}, expected \"plane\"",
            attr(floor, "type").unwrap_or("(default)")
        )));
    }
    if !floor.self_closing {
        return Err(err(format!(
            "<geom name=\"{FLOOR_NAME}\"> must be a self-closing element"
        )));
    }
    for key in ["quat", "euler", "axisangle", "xyaxes", "zaxis", "fromto"] {
        if attr(floor, key).is_some() {
            return Err(err(format!(
                "<geom name=\"{FLOOR_NAME}\"> has `{key}`: a rotated floor cannot become the terrain"
            )));
        }
    }
    if let Some(pos) = attr(floor, "pos") {
        let zero = pos
            .split_whitespace()
            .all(|v| v.parse::<f64>().is_ok_and(|v| v == 0.0));
        if !zero {
            return Err(err(format!(
                "<geom name=\"{FLOOR_NAME}\"> has pos=\"{pos}\": the terrain replaces a floor at the origin"
            )));
        }
    }
    let worldbody = tags
        .iter()
        .find(|t| t.name == "worldbody")
        .ok_or_else(|| err("no <worldbody>".into()))?;
    if floor.start < worldbody.start {
        return Err(err(format!(
            "<geom name=\"{FLOOR_NAME}\"> is not inside <worldbody>"
        )));
    }

    let p = Placement::of(grid);
    let mut geom = format!(
        "<geom name=\"{TERRAIN_NAME}\" type=\"hfield\" hfield=\"{TERRAIN_NAME}\" pos=\"{} {} {}\"",
        p.pos[0], p.pos[1], p.pos[2]
    );
    for (k, v) in &floor.attrs {
        if !matches!(*k, "name" | "type" | "size" | "pos") {
            geom.push_str(&format!(" {k}=\"{v}\""));
        }
    }
    geom.push_str("/>");
    let hfield = format!(
        "<hfield name=\"{TERRAIN_NAME}\" nrow=\"{}\" ncol=\"{}\" size=\"{} {} {} {}\"/>",
        grid.ny(),
        grid.nx(),
        p.size[0],
        p.size[1],
        p.size[2],
        p.size[3]
    );

    // Edits from the back so earlier byte offsets stay valid.
    let mut out = robot_xml.to_string();
    out.replace_range(floor.start..floor.end, &geom);
    match tags.iter().find(|t| t.name == "asset") {
        Some(a) if a.self_closing => {
            out.replace_range(
                a.start..a.end,
                &format!("<asset>\n    {hfield}\n  </asset>"),
            );
        }
        Some(a) => out.insert_str(a.end, &format!("\n    {hfield}")),
        None => out.insert_str(
            worldbody.start,
            &format!("<asset>\n    {hfield}\n  </asset>\n  "),
        ),
    }
    Ok(out)
}

/// Compiles `robot_xml` with its floor replaced by the grid, and writes the heights.
pub fn terrain_model(
    robot_xml: &str,
    grid: &HeightGrid,
    source: &Path,
) -> Result<(Model, TerrainHandle), TerrainError> {
    let xml = terrain_mjcf(robot_xml, grid, source)?;
    let mut model = Model::from_xml_str(&xml, source)?;
    let handle = TerrainHandle {
        geom: model.id(ObjKind::Geom, TERRAIN_NAME)?,
        hfield: model.id(ObjKind::Hfield, TERRAIN_NAME)?,
    };
    write_heights(&mut model, handle, grid)?;
    Ok((model, handle))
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tags_skip_comments_and_keep_attributes() {
        let xml = r#"<mujoco><!-- <geom name="floor"/> --><worldbody><geom name='floor' type="plane" size="1 1 .1"/></worldbody></mujoco>"#;
        let tags = start_tags(xml).unwrap();
        let names: Vec<&str> = tags.iter().map(|t| t.name).collect();
        assert_eq!(names, ["mujoco", "worldbody", "geom"]);
        assert_eq!(attr(&tags[2], "name"), Some("floor"));
        assert!(tags[2].self_closing);
    }
}
