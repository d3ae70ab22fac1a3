//! The validated scene as versioned JSON: what `skelbench check --resolved SCENE.toml` writes,
//! and what the Python reference pipeline (`fem_reference/fem_reference/scene.py`) reads instead
//! of validating the scene file itself. Every rule of `meshes/scenes/SCHEMA.md` is thus written
//! once, in [`crate::validate`]; the format is documented in `meshes/scenes/SCHEMA.md`,
//! "The resolved scene (JSON)".
//!
//! A valid scene gives [`resolved_json`]: every default filled in, every float finite (the
//! validation guarantees it) and written as the shortest decimal that reads back to the same
//! IEEE-754 double (serde_json's `ryu` formatting), so that a reader gets the very bits the
//! Rust reader holds. Units are SI: lengths in m, forces in N, Young's modulus in Pa, masses in
//! kg, densities in kg/m^3.
//!
//! A refused scene gives [`error_json`]: the field path and the one-line message of its
//! [`SceneError`], so that a reader raises the same error without parsing the message.

use serde::Serialize;

use crate::scene::{LoadKind, Scene, SCHEMA_VERSION};
use crate::SceneError;

/// `format` of a resolved scene document.
pub const RESOLVED_FORMAT: &str = "skelbench-resolved-scene";

/// `format` of the document a refused scene gives.
pub const ERROR_FORMAT: &str = "skelbench-scene-error";

/// Version of both documents; a reader refuses any other.
pub const RESOLVED_VERSION: u32 = 1;

/// The resolved-scene document, keys in the order written.
#[derive(Debug, Serialize)]
pub struct Resolved<'a> {
    /// [`RESOLVED_FORMAT`].
    pub format: &'static str,
    /// [`RESOLVED_VERSION`].
    pub version: u32,
    /// The scene file's schema version, [`SCHEMA_VERSION`].
    pub schema: i64,
    /// The unit of each kind of value.
    pub units: Units,
    /// The scene file as given.
    pub file: String,
    /// SHA-256 (lowercase hex) of the file's bytes.
    pub sha256: &'a str,
    /// Scene name (the file stem unless the file sets one).
    pub name: &'a str,
    /// Free text (`""` by default).
    pub description: &'a str,
    /// `[solid]`.
    pub solid: ResolvedSolid,
    /// `[material]`: `young` (Pa), `poisson`, `density` (kg/m^3).
    pub material: crate::Material,
    /// `[support]`.
    pub support: ResolvedSupport,
    /// `[probe]`: `radius` (m), `mass` (kg).
    pub probe: crate::Probe,
    /// `[render]`: `vertices`.
    pub render: crate::Render,
    /// `[reference]`: element sizes (m) and grading, defaults resolved.
    pub reference: crate::ReferenceMeshing,
    /// `[[loads]]`, in file order.
    pub loads: Vec<ResolvedLoad<'a>>,
    /// The bounds the pipeline must keep to so that what it writes can be read
    /// ([`crate::limits::LIMITS`]): it refuses to write a render mesh or reference above its cap.
    pub limits: crate::limits::Limits,
}

/// The units of a resolved scene (SI).
#[derive(Debug, Serialize)]
pub struct Units {
    /// `"m"`: sizes, walls, centres, sides, radii, points, depths, element sizes.
    pub length: &'static str,
    /// `"N"`: load forces.
    pub force: &'static str,
    /// `"Pa"`: Young's modulus.
    pub young: &'static str,
    /// `"kg"`: the probe mass.
    pub mass: &'static str,
    /// `"kg/m^3"`: the density.
    pub density: &'static str,
}

/// `solid` of a resolved scene.
#[derive(Debug, Serialize)]
pub struct ResolvedSolid {
    /// `[Lx, Ly, Lz]` (m).
    pub size: [f64; 3],
    /// Declared smallest wall thickness (m).
    pub min_wall: f64,
    /// The holes, in file order.
    pub holes: Vec<ResolvedHole>,
}

/// A hole of a resolved scene: `side` for a square, `radius` for a round one (m).
#[derive(Debug, Serialize)]
pub struct ResolvedHole {
    /// `"square"` or `"round"`.
    pub shape: &'static str,
    /// `[x, z]` of the hole axis (m).
    pub center: [f64; 2],
    /// Side of a square hole (m).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub side: Option<f64>,
    /// Radius of a round hole (m).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub radius: Option<f64>,
}

/// `support` of a resolved scene.
#[derive(Debug, Serialize)]
pub struct ResolvedSupport {
    /// Clamped face names, in file order.
    pub clamped: Vec<&'static str>,
}

/// A load case of a resolved scene: `force` (N) for a force load, `depths` (m) for an indent.
#[derive(Debug, Serialize)]
pub struct ResolvedLoad<'a> {
    /// Unique name.
    pub name: &'a str,
    /// `"force"` or `"indent"`.
    pub kind: &'static str,
    /// `[x, y]` of the contact point on the top face (m).
    pub point: [f64; 2],
    /// Total force vector (N) of a force load.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub force: Option<[f64; 3]>,
    /// Depths (m) of an indent load.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub depths: Option<&'a [f64]>,
}

/// The document of a refused scene.
#[derive(Debug, Serialize)]
pub struct ResolvedError<'a> {
    /// [`ERROR_FORMAT`].
    pub format: &'static str,
    /// [`RESOLVED_VERSION`].
    pub version: u32,
    /// The scene file as given.
    pub file: String,
    /// The field path, [`SceneError::field`].
    pub field: &'a str,
    /// The one-line message without its leading `FILE: `.
    pub message: String,
}

/// The validated `scene`, every default resolved, as the document of format
/// [`RESOLVED_FORMAT`], version [`RESOLVED_VERSION`].
pub fn resolved(scene: &Scene) -> Resolved<'_> {
    let holes = scene
        .solid
        .holes
        .iter()
        .map(|h| {
            let (side, radius) = h.shape.side_radius();
            ResolvedHole { shape: h.shape.name(), center: [h.center.x, h.center.y], side, radius }
        })
        .collect();
    let loads = scene
        .loads
        .iter()
        .map(|l| {
            let (force, depths) = match &l.kind {
                LoadKind::Force { force } => (Some([force.x, force.y, force.z]), None),
                LoadKind::Indent { depths } => (None, Some(depths.as_slice())),
            };
            ResolvedLoad { name: &l.name, kind: l.kind.name(), point: [l.point.x, l.point.y], force, depths }
        })
        .collect();
    let s = &scene.solid.size;
    Resolved {
        format: RESOLVED_FORMAT,
        version: RESOLVED_VERSION,
        schema: SCHEMA_VERSION,
        units: Units { length: "m", force: "N", young: "Pa", mass: "kg", density: "kg/m^3" },
        file: scene.path.display().to_string(),
        sha256: &scene.sha256,
        name: &scene.name,
        description: &scene.description,
        solid: ResolvedSolid { size: [s.x, s.y, s.z], min_wall: scene.solid.min_wall, holes },
        material: scene.material,
        support: ResolvedSupport { clamped: scene.support.clamped.iter().map(|f| f.name()).collect() },
        probe: scene.probe,
        render: scene.render,
        reference: scene.reference,
        loads,
        limits: crate::limits::LIMITS,
    }
}

/// [`resolved`] as JSON text (indented, keys in the documented order, a final line break).
///
/// # Example
/// ```
/// use skelbench_scene::{resolved, Scene};
/// let text = "schema = 1\n[solid]\nsize = [0.1, 0.06, 0.05]\n[material]\nyoung = 3e6\n\
///             poisson = 0.3\n[probe]\nradius = 0.005\n[render]\nvertices = 400\n[[loads]]\n\
///             name = \"press\"\nkind = \"force\"\npoint = [0.05, 0.03]\nforce = [0, 0, -2]\n";
/// let json = resolved::resolved_json(&Scene::from_toml_str(text, "demo.toml").unwrap());
/// let doc: serde_json::Value = serde_json::from_str(&json).unwrap();
/// assert_eq!(doc["format"], "skelbench-resolved-scene");
/// assert_eq!(doc["name"], "demo");
/// assert_eq!(doc["material"]["density"], 1100.0);
/// assert_eq!(doc["reference"]["h_probe"], 0.005 / 8.0);
/// assert_eq!(doc["loads"][0]["force"][2], -2.0);
/// ```
pub fn resolved_json(scene: &Scene) -> String {
    to_text(&resolved(scene))
}

/// The document of a refused scene: format [`ERROR_FORMAT`], version [`RESOLVED_VERSION`],
/// `file` (as given), `field` ([`SceneError::field`]) and `message`, the one-line message
/// without its leading `FILE: ` (so that `FILE: MESSAGE` is the line `skelbench check` prints).
pub fn error(e: &SceneError) -> ResolvedError<'_> {
    let file = e.file().display().to_string();
    let line = e.to_string();
    let message = line.strip_prefix(&format!("{file}: ")).map(str::to_owned).unwrap_or(line);
    ResolvedError { format: ERROR_FORMAT, version: RESOLVED_VERSION, file, field: e.field(), message }
}

/// [`error`] as JSON text (indented, a final line break).
pub fn error_json(e: &SceneError) -> String {
    to_text(&error(e))
}

fn to_text(doc: &impl Serialize) -> String {
    // plain data (finite floats, strings, arrays): serialization cannot fail
    let mut text = serde_json::to_string_pretty(doc).expect("a resolved scene always serializes");
    text.push('\n');
    text
}

#[cfg(test)]
mod tests {
    use serde_json::{json, Value};

    use super::*;

    fn resolved_json(scene: &Scene) -> Value {
        serde_json::from_str(&super::resolved_json(scene)).unwrap()
    }

    fn error_json(e: &SceneError) -> Value {
        serde_json::from_str(&super::error_json(e)).unwrap()
    }

    const TEXT: &str = r#"
schema = 1
description = "two holes"
[solid]
size = [0.1, 0.06, 0.06]
holes = [
  { shape = "square", center = [0.03, 0.03], side = 0.02 },
  { shape = "round", center = [0.07, 0.03], radius = 0.01 },
]
[material]
young = 3000000
poisson = 0.1
[probe]
radius = 0.005
[render]
vertices = 2000
[[loads]]
name = "poke"
kind = "indent"
point = [0.05, 0.03]
depths = [0.001, 0.0025]
"#;

    #[test]
    fn every_value_and_default_is_written() {
        let scene = Scene::from_toml_str(TEXT, "dir/two.toml").unwrap();
        let doc = resolved_json(&scene);
        assert_eq!(doc["version"], 1);
        assert_eq!(doc["file"], "dir/two.toml");
        assert_eq!(doc["name"], "two");
        assert_eq!(doc["solid"]["min_wall"], 0.001);
        assert_eq!(doc["solid"]["holes"][0], json!({"shape": "square", "center": [0.03, 0.03], "side": 0.02}));
        assert_eq!(doc["solid"]["holes"][1]["radius"], 0.01);
        assert!(doc["solid"]["holes"][1].get("side").is_none());
        assert!(doc["material"]["young"].is_f64(), "an integer-written float stays a float");
        assert_eq!(doc["support"]["clamped"], json!(["bottom"]));
        assert_eq!(doc["probe"]["mass"], 1.0);
        assert_eq!(doc["reference"]["h_wall"], 0.001 / 4.0);
        assert_eq!(doc["reference"]["h_max"], 0.006);
        assert_eq!(doc["loads"][0]["depths"], json!([0.001, 0.0025]));
        assert!(doc["loads"][0].get("force").is_none());
    }

    #[test]
    fn floats_round_trip_bit_for_bit() {
        let text = TEXT.replace("poisson = 0.1", "poisson = 0.30000000000000004");
        let scene = Scene::from_toml_str(&text, "two.toml").unwrap();
        let back = resolved_json(&scene);
        assert_eq!(back["material"]["poisson"].as_f64().unwrap().to_bits(), 0.30000000000000004f64.to_bits());
        assert_eq!(back["reference"]["h_probe"].as_f64().unwrap().to_bits(), (0.005f64 / 8.0).to_bits());
    }

    #[test]
    fn keys_come_in_the_documented_order() {
        let text = super::resolved_json(&Scene::from_toml_str(TEXT, "two.toml").unwrap());
        let at = |key: &str| text.find(&format!("\n  \"{key}\": ")).unwrap_or_else(|| panic!("{key}"));
        let keys = ["format", "version", "schema", "units", "file", "sha256", "name", "description", "solid",
                    "material", "support", "probe", "render", "reference", "loads"];
        assert!(text.starts_with("{\n  \"format\": \"skelbench-resolved-scene\",\n  \"version\": 1,"));
        assert!(keys.windows(2).all(|w| at(w[0]) < at(w[1])), "{text}");
        assert!(text.ends_with("}\n"));
    }

    #[test]
    fn a_refused_scene_gives_its_field_and_message() {
        let e = Scene::from_toml_str(&TEXT.replace("poisson = 0.1", "poisson = 0.5"), "d/x.toml").unwrap_err();
        let doc = error_json(&e);
        assert_eq!(doc["field"], "material.poisson");
        assert_eq!(doc["message"], "material.poisson = 0.5: must lie in the open interval (-1, 0.5)");
        assert_eq!(format!("{}: {}", doc["file"].as_str().unwrap(), doc["message"].as_str().unwrap()), e.to_string());
    }
}
