//! The inputs of each result file, hashed one by one: what makes a result stale.
//!
//! A result depends on some sections of its scene only (`fem_reference/RESULTS.md`, "Inputs"):
//!
//! - the render mesh on `geometry` (`[solid]`: size, min_wall, holes), `render` (the vertex
//!   target) and `load_points` (each load's name and point, in file order);
//! - a volume mesh on `geometry` (and its own element size);
//! - a reference on `geometry`, `material` (Young's modulus and Poisson's ratio), `support` (the
//!   clamped faces, sorted), `probe` (its radius), `meshing` (the `[reference]` element sizes,
//!   defaults resolved), its own `load` and the SHA-256 of the render mesh.
//!
//! Each result records `scene.inputs.NAME = {"sha256": DIGEST, "value": VALUE}`. `VALUE` is the
//! validated, defaulted section as JSON (for messages); `DIGEST` is the SHA-256 of its
//! canonical text ([`canonical`]), which the Python writer (`fem_reference/inputs.py`) produces
//! byte for byte: keys sorted, no spaces, every float as the 16 lowercase hex digits of
//! [`f64::to_bits`] in quotes (Python's `struct.pack('>d', x).hex()`), integers in decimal,
//! strings as JSON strings. Shortest float texts differ between the languages (`1e-5` and
//! `1e-05`); bit patterns do not. So reformatting a scene file changes no digest, and changing a
//! value changes exactly the inputs that hold it.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};
use serde_json::Value;

use crate::digest::sha256_hex;
use crate::error::{format_float, format_str};
use crate::scene::{HoleShape, Load, LoadKind, Scene};

/// The inputs of a render mesh, in the order messages name them.
pub const RENDER_MESH_INPUTS: &[&str] = &["geometry", "render", "load_points"];
/// The inputs of a volume mesh.
pub const VOLUME_MESH_INPUTS: &[&str] = &["geometry"];
/// The inputs of a reference (besides the render mesh's SHA-256).
pub const REFERENCE_INPUTS: &[&str] = &["geometry", "material", "support", "probe", "meshing", "load"];
/// Every input name: the scene-wide ones, then the per-load `load`.
pub const ALL_INPUTS: &[&str] = &["geometry", "render", "load_points", "material", "support", "probe", "meshing", "load"];
/// The command that upgrades version-1 result files (one hash of the whole scene file).
pub const MIGRATE_COMMAND: &str = "python scripts/migrate_inputs.py";
/// At most this many changed fields are listed per input in a message.
pub const MAX_SHOWN: usize = 3;

/// A value with a canonical text: the shapes the inputs are made of.
#[derive(Debug, Clone, PartialEq)]
pub enum Canon {
    /// A float, canonically its bit pattern.
    Float(f64),
    /// An integer.
    Int(i64),
    /// A string.
    Str(String),
    /// A list, in order.
    List(Vec<Canon>),
    /// An object, keys sorted.
    Map(BTreeMap<&'static str, Canon>),
}

impl Canon {
    fn floats(xs: &[f64]) -> Canon {
        Canon::List(xs.iter().map(|&x| Canon::Float(x)).collect())
    }

    fn map<const N: usize>(entries: [(&'static str, Canon); N]) -> Canon {
        Canon::Map(entries.into_iter().collect())
    }

    /// The canonical text (see the module documentation).
    pub fn canonical(&self) -> String {
        let mut out = String::new();
        self.write(&mut out);
        out
    }

    fn write(&self, out: &mut String) {
        match self {
            Canon::Float(x) => {
                out.push('"');
                out.push_str(&format!("{:016x}", x.to_bits()));
                out.push('"');
            }
            Canon::Int(i) => out.push_str(&i.to_string()),
            Canon::Str(s) => out.push_str(&json_string(s)),
            Canon::List(items) => {
                out.push('[');
                for (i, item) in items.iter().enumerate() {
                    if i > 0 {
                        out.push(',');
                    }
                    item.write(out);
                }
                out.push(']');
            }
            Canon::Map(entries) => {
                out.push('{');
                for (i, (k, v)) in entries.iter().enumerate() {
                    if i > 0 {
                        out.push(',');
                    }
                    out.push_str(&json_string(k));
                    out.push(':');
                    v.write(out);
                }
                out.push('}');
            }
        }
    }

    /// The value as JSON, floats as numbers (what a result file records for messages).
    pub fn to_json(&self) -> Value {
        match self {
            Canon::Float(x) => serde_json::Number::from_f64(*x).map_or(Value::Null, Value::Number),
            Canon::Int(i) => Value::from(*i),
            Canon::Str(s) => Value::String(s.clone()),
            Canon::List(items) => Value::Array(items.iter().map(Canon::to_json).collect()),
            Canon::Map(entries) => Value::Object(entries.iter().map(|(k, v)| ((*k).to_owned(), v.to_json())).collect()),
        }
    }
}

/// A string as JSON writes it without escaping non-ASCII (Python's
/// `json.dumps(s, ensure_ascii=False)`): `"` and `\` escaped, `\b \f \n \r \t` by their short
/// forms, other control characters as `\u00XX`.
fn json_string(s: &str) -> String {
    let mut out = String::with_capacity(s.len() + 2);
    out.push('"');
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            '\r' => out.push_str("\\r"),
            '\t' => out.push_str("\\t"),
            '\u{8}' => out.push_str("\\b"),
            '\u{c}' => out.push_str("\\f"),
            c if (c as u32) < 0x20 => out.push_str(&format!("\\u{:04x}", c as u32)),
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

/// One input of a result: its name, the digest of its canonical text and its value.
#[derive(Debug, Clone, PartialEq)]
pub struct Input {
    /// `geometry`, `render`, `load_points`, `material`, `support`, `probe`, `meshing` or `load`.
    pub name: &'static str,
    /// SHA-256 (hex) of [`Canon::canonical`].
    pub sha256: String,
    /// The validated, defaulted value.
    pub value: Canon,
}

impl Input {
    fn new(name: &'static str, value: Canon) -> Input {
        Input { name, sha256: sha256_hex(value.canonical().as_bytes()), value }
    }
}

/// The `load` input of a reference: the load case as validated.
pub fn load_value(load: &Load) -> Canon {
    let mut m: BTreeMap<&'static str, Canon> = BTreeMap::new();
    m.insert("name", Canon::Str(load.name.clone()));
    m.insert("kind", Canon::Str(load.kind.name().to_owned()));
    m.insert("point", Canon::floats(&[load.point.x, load.point.y]));
    match &load.kind {
        LoadKind::Force { force } => m.insert("force", Canon::floats(&[force.x, force.y, force.z])),
        LoadKind::Indent { depths } => m.insert("depths", Canon::floats(depths)),
    };
    Canon::Map(m)
}

/// The value of the scene-wide input `name` of `scene` (`None` for `load` and unknown names).
pub fn scene_value(scene: &Scene, name: &str) -> Option<Canon> {
    let s = &scene.solid;
    Some(match name {
        "geometry" => {
            let holes = s
                .holes
                .iter()
                .map(|h| {
                    let mut m: BTreeMap<&'static str, Canon> = BTreeMap::new();
                    m.insert("shape", Canon::Str(h.shape.name().to_owned()));
                    m.insert("center", Canon::floats(&[h.center.x, h.center.y]));
                    match h.shape {
                        HoleShape::Square { side } => m.insert("side", Canon::Float(side)),
                        HoleShape::Round { radius } => m.insert("radius", Canon::Float(radius)),
                    };
                    Canon::Map(m)
                })
                .collect();
            Canon::map([
                ("size", Canon::floats(&[s.size.x, s.size.y, s.size.z])),
                ("min_wall", Canon::Float(s.min_wall)),
                ("holes", Canon::List(holes)),
            ])
        }
        "render" => Canon::map([("vertices", Canon::Int(i64::from(scene.render.vertices)))]),
        "load_points" => Canon::List(
            scene
                .loads
                .iter()
                .map(|l| {
                    Canon::map([("name", Canon::Str(l.name.clone())), ("point", Canon::floats(&[l.point.x, l.point.y]))])
                })
                .collect(),
        ),
        "material" => Canon::map([
            ("young", Canon::Float(scene.material.young)),
            ("poisson", Canon::Float(scene.material.poisson)),
        ]),
        "support" => {
            let mut faces: Vec<String> = scene.support.clamped.iter().map(|f| f.name().to_owned()).collect();
            faces.sort();
            Canon::map([("clamped", Canon::List(faces.into_iter().map(Canon::Str).collect()))])
        }
        "probe" => Canon::map([("radius", Canon::Float(scene.probe.radius))]),
        "meshing" => {
            let r = &scene.reference;
            Canon::map([
                ("h_probe", Canon::Float(r.h_probe)),
                ("h_wall", Canon::Float(r.h_wall)),
                ("h_max", Canon::Float(r.h_max)),
                ("grading", Canon::Float(r.grading)),
            ])
        }
        _ => return None,
    })
}

/// The input `name` of `scene` (the `load` one of `load`); `None` for an unknown name or `load`
/// without a load case.
pub fn input(scene: &Scene, name: &str, load: Option<&Load>) -> Option<Input> {
    let name = *ALL_INPUTS.iter().find(|n| **n == name)?;
    let value = if name == "load" { load_value(load?) } else { scene_value(scene, name)? };
    Some(Input::new(name, value))
}

/// Every scene-wide input of `scene`, then the `load` input of each load case (as
/// `(Some(load name), input)`): what `skelbench check --inputs` prints.
pub fn all_inputs(scene: &Scene) -> Vec<(Option<&str>, Input)> {
    let mut out: Vec<(Option<&str>, Input)> = ALL_INPUTS
        .iter()
        .filter(|n| **n != "load")
        .filter_map(|n| input(scene, n, None).map(|i| (None, i)))
        .collect();
    for l in &scene.loads {
        out.push((Some(l.name.as_str()), Input::new("load", load_value(l))));
    }
    out
}

/// `{NAME: {"sha256": DIGEST, "value": VALUE}}` of the inputs `names` of `scene` (the `load` one
/// of `load`): what a result file records as `scene.inputs`.
pub fn record(scene: &Scene, names: &[&str], load: Option<&Load>) -> Value {
    let mut out = serde_json::Map::new();
    for name in names {
        if let Some(i) = input(scene, name, load) {
            out.insert((*name).to_owned(), serde_json::json!({"sha256": i.sha256, "value": i.value.to_json()}));
        }
    }
    Value::Object(out)
}

/// One recorded input of a result file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Recorded {
    /// The digest recorded.
    pub sha256: String,
    /// The value recorded (for messages).
    #[serde(default)]
    pub value: Value,
}

/// A result file's `scene.inputs`.
pub type RecordedInputs = BTreeMap<String, Recorded>;

/// Compares the recorded inputs `names` of a result with the current ones of `scene` (and of
/// `load`, for `load`): `Ok(None)` if every digest is the same, `Ok(Some(text))` with the
/// one-line `material changed (young: 3000000.0 -> 4000000.0) since it was computed` naming each
/// changed input and its changed fields, or `Err(field)` naming a missing recorded input
/// (`scene.inputs.geometry`).
pub fn changed(recorded: &RecordedInputs, scene: &Scene, load: Option<&Load>, names: &[&str]) -> Result<Option<String>, String> {
    let mut parts = Vec::new();
    for &name in names {
        let rec = recorded.get(name).ok_or_else(|| format!("scene.inputs.{name}"))?;
        let Some(cur) = input(scene, name, load) else { continue };
        if rec.sha256 == cur.sha256 {
            continue;
        }
        let mut diff = Vec::new();
        differences(&rec.value, &cur.value.to_json(), "", &mut diff);
        if diff.is_empty() {
            let short = |s: &str| s.chars().take(16).collect::<String>();
            diff.push(format!("sha256 {} -> {}", short(&rec.sha256), short(&cur.sha256)));
        } else if diff.len() > MAX_SHOWN {
            let more = diff.len() - MAX_SHOWN;
            diff.truncate(MAX_SHOWN);
            diff.push(format!("{more} more"));
        }
        parts.push(format!("{name} changed ({})", diff.join(", ")));
    }
    Ok(if parts.is_empty() { None } else { Some(format!("{} since it was computed", parts.join(", "))) })
}

/// A JSON value as the stale messages write it (floats by their shortest repr, as Python's
/// `inputs.show`).
pub fn show(v: &Value) -> String {
    match v {
        Value::Null => "none".to_owned(),
        Value::Bool(b) => b.to_string(),
        Value::Number(n) => match (n.as_i64(), n.as_f64()) {
            (Some(i), _) if !n.is_f64() => i.to_string(),
            (_, Some(x)) => format_float(x),
            _ => n.to_string(),
        },
        Value::String(s) => format_str(s),
        Value::Array(items) => format!("[{}]", items.iter().map(show).collect::<Vec<_>>().join(", ")),
        Value::Object(m) => {
            let mut keys: Vec<&String> = m.keys().collect();
            keys.sort();
            format!("{{{}}}", keys.iter().map(|k| format!("{k}: {}", show(&m[*k]))).collect::<Vec<_>>().join(", "))
        }
    }
}

/// Whether two recorded numbers are the same value: equal, or one unit in the last place apart
/// (a reader that does not round-trip floats may be that far from the written value).
fn same(a: &Value, b: &Value) -> bool {
    match (a.as_f64(), b.as_f64()) {
        (Some(x), Some(y)) if a.is_number() && b.is_number() => {
            x == y || (x - y).abs() <= 2.0 * f64::EPSILON * x.abs().max(y.abs())
        }
        _ => a == b,
    }
}

fn differences(old: &Value, new: &Value, path: &str, out: &mut Vec<String>) {
    let at = |key: &str| if path.is_empty() { key.to_owned() } else { format!("{path}.{key}") };
    match (old, new) {
        (Value::Object(a), Value::Object(b)) => {
            let mut keys: Vec<&String> = a.keys().chain(b.keys()).collect();
            keys.sort();
            keys.dedup();
            for k in keys {
                differences(a.get(k).unwrap_or(&Value::Null), b.get(k).unwrap_or(&Value::Null), &at(k), out);
            }
        }
        (Value::Array(a), Value::Array(b)) if a.len() == b.len() => {
            for (i, (x, y)) in a.iter().zip(b).enumerate() {
                differences(x, y, &format!("{path}[{i}]"), out);
            }
        }
        _ if !same(old, new) => {
            let name = if path.is_empty() { "value" } else { path };
            out.push(format!("{name}: {} -> {}", show(old), show(new)));
        }
        _ => {}
    }
}

/// The message tail of a version-1 result file: its format and the migration command.
pub fn old_format_hint(kind: &str) -> String {
    format!("a {kind} of format version 1 (one hash of the whole scene file); upgrade it with `{MIGRATE_COMMAND}`")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn floats_are_their_bits_and_keys_are_sorted() {
        let v = Canon::map([("b", Canon::Float(1e-5)), ("a", Canon::Int(3)), ("c", Canon::Str("x\"y".into()))]);
        assert_eq!(v.canonical(), r#"{"a":3,"b":"3ee4f8b588e368f1","c":"x\"y"}"#);
        assert_eq!(Canon::Float(3e6).canonical(), "\"4146e36000000000\"");
    }

    #[test]
    fn differences_name_the_field() {
        let old = serde_json::json!({"young": 3e6, "poisson": 0.45});
        let new = serde_json::json!({"young": 4e6, "poisson": 0.45});
        let mut out = Vec::new();
        differences(&old, &new, "", &mut out);
        assert_eq!(out, ["young: 3000000.0 -> 4000000.0"]);
    }
}
