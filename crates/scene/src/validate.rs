//! From TOML text to a [`Scene`]: every rule of `meshes/scenes/SCHEMA.md`, in a fixed order.
//!
//! The order (which the Python reader `fem_reference/scene.py` follows step for step, so that
//! both report the same field for the same file):
//! 1. TOML syntax (field `toml`);
//! 2. `schema` (missing, or not the integer `1`), before anything else, so that a file of a
//!    newer schema is refused for its version and not for its new keys;
//! 3. structure, in document order: unknown keys and values of the wrong type or shape;
//! 4. values, table by table in the order of SCHEMA.md's field table (`name`, `solid`,
//!    `material`, `support`, `probe`, `render`, `reference`, `loads`), each hole and load
//!    in file order; a hole's geometry (box, then earlier holes) right after its own fields;
//! 5. each indent load's depths against the reference's cap at `render.vertices`
//!    ([`crate::limits::max_steps`]).
//!
//! The bounds (counts, names, `render.vertices`) are those of [`crate::limits`].

use std::path::Path;

use nalgebra::{Point2, Vector3};

use crate::digest::sha256_hex;
use crate::error::{format_derived, format_float, format_str, one_line, SceneError};
use crate::face::Face;
use crate::scene::{
    Hole, HoleShape, Load, LoadKind, Material, Probe, ReferenceMeshing, Render, Scene, Solid,
    Support, SCHEMA_VERSION,
};
use crate::spec::{HoleSpec, LoadSpec, MaterialSpec, ProbeSpec, ReferenceSpec, RenderSpec, SceneFile, SolidSpec, SupportSpec};

/// Default `solid.min_wall` (m).
pub const DEFAULT_MIN_WALL: f64 = 0.001;
/// Default `material.density` (kg/m^3).
pub const DEFAULT_DENSITY: f64 = 1100.0;
/// Default `probe.mass` (kg).
pub const DEFAULT_PROBE_MASS: f64 = 1.0;
/// At most this many holes, loads, and depths per load; bounds on render vertices and names:
/// defined in [`crate::limits`], the one place of every bound.
pub use crate::limits::{MAX_ITEMS, MAX_NAME_BYTES, MAX_RENDER_VERTICES, MIN_RENDER_VERTICES};
/// Largest magnitude of any float of a scene file (SI units): products of up to four values
/// (areas, second moments of area, stiffnesses) then stay far inside double precision.
pub const MAX_MAGNITUDE: f64 = 1e12;
/// Smallest magnitude of a non-zero float of a scene file (SI units); smaller values (`1e-300`,
/// subnormals) are refused for the same reason.
pub const MIN_MAGNITUDE: f64 = 1e-12;

struct Ctx<'a> {
    file: &'a Path,
}

impl Ctx<'_> {
    /// Which of the two tags `options` the value of `field` is (`true`: the first).
    fn one_of(&self, field: String, value: &str, options: [&str; 2]) -> Result<bool, SceneError> {
        match value {
            v if v == options[0] => Ok(true),
            v if v == options[1] => Ok(false),
            other => Err(self.invalid(field, format_str(other), format!("must be {:?} or {:?}", options[0], options[1]))),
        }
    }

    /// Refuses a list `field` of more than [`MAX_ITEMS`] `what` (`holes`, `load cases`).
    fn at_most_items(&self, field: &str, n: usize, what: &str) -> Result<(), SceneError> {
        if n > MAX_ITEMS {
            return Err(self.invalid(field, format!("{n} {what}"), format!("at most {MAX_ITEMS} {what}")));
        }
        Ok(())
    }

    /// Refuses `field`, a key of the other variant, where `given`.
    fn not_given(&self, given: bool, field: String, hint: &str) -> Result<(), SceneError> {
        if given { Err(self.unknown(field, hint)) } else { Ok(()) }
    }

    /// Every coordinate `field[k]` of `xs` finite.
    fn finite_coordinates(&self, field: &str, xs: &[f64]) -> Result<(), SceneError> {
        for (k, &x) in xs.iter().enumerate() {
            self.finite(format!("{field}[{k}]"), x)?;
        }
        Ok(())
    }

    fn missing(&self, field: impl Into<String>) -> SceneError {
        SceneError::Missing { file: self.file.to_owned(), field: field.into() }
    }

    fn invalid(&self, field: impl Into<String>, value: String, rule: impl Into<String>) -> SceneError {
        SceneError::Invalid { file: self.file.to_owned(), field: field.into(), value, rule: rule.into() }
    }

    fn unknown(&self, field: impl Into<String>, hint: &str) -> SceneError {
        SceneError::UnknownKey { file: self.file.to_owned(), field: field.into(), hint: Some(hint.to_owned()) }
    }

    /// A float that must be finite, > 0 and within [`MIN_MAGNITUDE`, `MAX_MAGNITUDE`].
    fn positive(&self, field: impl Into<String>, x: f64) -> Result<f64, SceneError> {
        if !x.is_finite() {
            Err(self.invalid(field, format_float(x), "must be finite"))
        } else if x <= 0.0 {
            Err(self.invalid(field, format_float(x), "must be > 0"))
        } else if x > MAX_MAGNITUDE {
            Err(self.invalid(field, format_float(x), "must be at most 1e12 (SI units)"))
        } else if x < MIN_MAGNITUDE {
            Err(self.invalid(field, format_float(x), "must be at least 1e-12 (SI units)"))
        } else {
            Ok(x)
        }
    }

    /// A float that must be finite, and 0 or of magnitude within [`MIN_MAGNITUDE`,
    /// `MAX_MAGNITUDE`].
    fn finite(&self, field: impl Into<String>, x: f64) -> Result<f64, SceneError> {
        if !x.is_finite() {
            Err(self.invalid(field, format_float(x), "must be finite"))
        } else if x.abs() > MAX_MAGNITUDE {
            Err(self.invalid(field, format_float(x), "must be at most 1e12 in magnitude (SI units)"))
        } else if x != 0.0 && x.abs() < MIN_MAGNITUDE {
            Err(self.invalid(field, format_float(x), "must be 0 or at least 1e-12 in magnitude (SI units)"))
        } else {
            Ok(x)
        }
    }

    fn name(&self, field: impl Into<String>, name: &str) -> Result<(), SceneError> {
        let ok = !name.is_empty()
            && name.bytes().all(|b| b.is_ascii_lowercase() || b.is_ascii_digit() || b == b'_');
        if !ok {
            return Err(self.invalid(field, format_str(name), "must match [a-z0-9_]+"));
        }
        self.name_length(field, name, "")
    }

    /// Refuses a scene or load name longer than [`MAX_NAME_BYTES`]: the file names built from
    /// it (with staging suffixes) must fit 255 bytes ([`crate::limits::LONGEST_DERIVED_NAME`]).
    fn name_length(&self, field: impl Into<String>, name: &str, hint: &str) -> Result<(), SceneError> {
        if name.len() > MAX_NAME_BYTES {
            return Err(self.invalid(
                field,
                format_str(name),
                format!("at most {MAX_NAME_BYTES} characters (limits::MAX_NAME_BYTES), so that the file names made from it fit 255 bytes{hint}"),
            ));
        }
        Ok(())
    }
}

/// 1-based (line, column) of byte `offset` in `text`; the column counts characters.
fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let mut end = offset.min(text.len());
    while !text.is_char_boundary(end) {
        end -= 1;
    }
    let before = &text[..end];
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, column)
}

pub(crate) fn parse_scene(text: &str, file: &Path) -> Result<Scene, SceneError> {
    let ctx = Ctx { file };
    // 1. syntax
    let table: toml::Table = toml::from_str(text).map_err(|e| {
        let (line, column) = e.span().map_or((0, 0), |s| line_column(text, s.start));
        SceneError::Syntax { file: file.to_owned(), line, column, message: syntax_message(e.message()) }
    })?;
    // 2. schema version
    match table.get("schema") {
        None => return Err(ctx.missing("schema")),
        Some(toml::Value::Integer(SCHEMA_VERSION)) => {}
        Some(other) => {
            return Err(ctx.invalid(
                "schema",
                toml_value_text(other),
                format!("unknown schema version; this reader knows schema = {SCHEMA_VERSION}"),
            ))
        }
    }
    // 3. structure
    let spec = structure(text, file)?;
    // 4. values
    resolve(&ctx, spec, text)
}

/// The TOML parser's message, in the wording both readers share where the parser's own is
/// cryptic (an integer beyond 64 bits is reported as a failed `i128` conversion).
fn syntax_message(message: &str) -> String {
    let message = one_line(message);
    if message.contains("as i128") || message.contains("integer number overflowed") {
        "integer out of range: TOML integers are 64-bit".to_owned()
    } else if message.contains("max recursion depth met") {
        "nesting deeper than 80 levels (max recursion depth met)".to_owned()
    } else if message.contains("floating-point number overflowed") {
        "float out of range: beyond the largest double (1.8e308)".to_owned()
    } else {
        message
    }
}

fn toml_value_text(v: &toml::Value) -> String {
    match v {
        toml::Value::Float(x) => format_float(*x),
        toml::Value::String(s) => format_str(s),
        other => one_line(&other.to_string()),
    }
}

fn structure(text: &str, file: &Path) -> Result<SceneFile, SceneError> {
    let de = toml::Deserializer::parse(text).map_err(|e| SceneError::Syntax {
        file: file.to_owned(),
        line: 0,
        column: 0,
        message: syntax_message(e.message()),
    })?;
    serde_path_to_error::deserialize::<_, SceneFile>(de).map_err(|e| {
        let field = e.path().to_string();
        let inner = e.inner();
        let message = one_line(inner.message());
        if message.starts_with("unknown field") {
            let hint = message.split_once(", expected ").map(|(_, expected)| format!("expected {expected}"));
            SceneError::UnknownKey { file: file.to_owned(), field, hint }
        } else {
            let span = inner.span();
            let (line, column) = span.clone().map_or((0, 0), |s| line_column(text, s.start));
            // serde sees a TOML datetime as a map; say what the file holds
            let is_datetime = span.is_some_and(|s| text.get(s.start..).is_some_and(|t| t.starts_with(|c: char| c.is_ascii_digit())));
            let message = match message.strip_prefix("invalid type: map,") {
                Some(rest) if is_datetime => format!("invalid type: datetime,{rest}"),
                _ => message,
            };
            SceneError::Type { file: file.to_owned(), field, line, column, message }
        }
    })
}

fn resolve(ctx: &Ctx<'_>, spec: SceneFile, text: &str) -> Result<Scene, SceneError> {
    let name = resolve_name(ctx, spec.name)?;
    let description = spec.description.unwrap_or_default();
    let solid = resolve_solid(ctx, spec.solid)?;
    let material = resolve_material(ctx, spec.material)?;
    let support = resolve_support(ctx, spec.support)?;
    let probe = resolve_probe(ctx, spec.probe, &solid.size)?;
    let render = resolve_render(ctx, spec.render)?;
    let reference = resolve_reference(ctx, spec.reference, &solid, probe.radius)?;
    let loads = resolve_loads(ctx, spec.loads, &solid.size, probe.radius)?;
    steps_fit_a_reference(ctx, &loads, render.vertices)?;
    Ok(Scene {
        name,
        description,
        solid,
        material,
        support,
        probe,
        render,
        reference,
        loads,
        path: ctx.file.to_owned(),
        sha256: sha256_hex(text.as_bytes()),
    })
}

/// Refuses a load case whose reference would exceed [`crate::limits::MAX_REFERENCE_BYTES`]:
/// its steps (one per depth) times the render mesh's vertices at most
/// [`crate::limits::MAX_REFERENCE_VERTEX_STEPS`] ([`crate::limits::max_steps`]).
fn steps_fit_a_reference(ctx: &Ctx<'_>, loads: &[Load], render_vertices: u32) -> Result<(), SceneError> {
    let most = crate::limits::max_steps(u64::from(render_vertices));
    for (i, l) in loads.iter().enumerate() {
        if let LoadKind::Indent { depths } = &l.kind {
            if depths.len() as u64 > most {
                return Err(ctx.invalid(
                    format!("loads[{i}].depths"),
                    format!("{} depths", depths.len()),
                    format!(
                        "at most {most} depths at render.vertices = {render_vertices}: the reference file of a load case holds at most {} render vertices times steps (limits::MAX_REFERENCE_VERTEX_STEPS, from its {} MiB cap)",
                        crate::limits::MAX_REFERENCE_VERTEX_STEPS,
                        crate::limits::MAX_REFERENCE_BYTES >> 20
                    ),
                ));
            }
        }
    }
    Ok(())
}

/// `name`, or the file stem where it is absent.
fn resolve_name(ctx: &Ctx<'_>, name: Option<String>) -> Result<String, SceneError> {
    let name = match name {
        Some(name) => {
            ctx.name("name", &name)?;
            name
        }
        None => {
            let stem = ctx.file.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
            let ok = !stem.is_empty()
                && stem.bytes().all(|b| b.is_ascii_lowercase() || b.is_ascii_digit() || b == b'_');
            if !ok {
                return Err(ctx.invalid(
                    "name",
                    format_str(&stem),
                    "the default name (the file stem) must match [a-z0-9_]+; rename the file or set `name`",
                ));
            }
            ctx.name_length("name", &stem, " (the default name is the file stem: rename the file or set `name`)")?;
            stem
        }
    };
    Ok(name)
}

/// `solid`: the box's size, the minimum wall and the holes, each checked against the box and
/// the holes before it.
fn resolve_solid(ctx: &Ctx<'_>, solid: Option<SolidSpec>) -> Result<Solid, SceneError> {
    let solid_spec = solid.ok_or_else(|| ctx.missing("solid"))?;
    let size = solid_spec.size.ok_or_else(|| ctx.missing("solid.size"))?;
    for (k, &x) in size.iter().enumerate() {
        ctx.positive(format!("solid.size[{k}]"), x)?;
    }
    let size = Vector3::new(size[0], size[1], size[2]);
    let min_wall = ctx.positive("solid.min_wall", solid_spec.min_wall.unwrap_or(DEFAULT_MIN_WALL))?;
    let hole_specs = solid_spec.holes.unwrap_or_default();
    ctx.at_most_items("solid.holes", hole_specs.len(), "holes")?;
    let mut holes: Vec<Hole> = Vec::with_capacity(hole_specs.len());
    for (i, h) in hole_specs.iter().enumerate() {
        let hole = hole(ctx, i, h)?;
        hole_geometry(ctx, i, &hole, &holes, &size, min_wall)?;
        holes.push(hole);
    }
    Ok(Solid { size, min_wall, holes })
}

/// `material`: Young's modulus, Poisson's ratio and the density.
fn resolve_material(ctx: &Ctx<'_>, material: Option<MaterialSpec>) -> Result<Material, SceneError> {
    let m = material.ok_or_else(|| ctx.missing("material"))?;
    let young = ctx.positive("material.young", m.young.ok_or_else(|| ctx.missing("material.young"))?)?;
    let poisson = ctx.finite("material.poisson", m.poisson.ok_or_else(|| ctx.missing("material.poisson"))?)?;
    if !(poisson > -1.0 && poisson < 0.5) {
        return Err(ctx.invalid(
            "material.poisson",
            format_float(poisson),
            "must lie in the open interval (-1, 0.5)",
        ));
    }
    let density = ctx.positive("material.density", m.density.unwrap_or(DEFAULT_DENSITY))?;
    Ok(Material { young, poisson, density })
}

/// `support.clamped`: the clamped faces (the bottom by default), neither empty, nor the top,
/// nor repeated.
fn resolve_support(ctx: &Ctx<'_>, support: Option<SupportSpec>) -> Result<Support, SceneError> {
    let names = support.and_then(|s| s.clamped).unwrap_or_else(|| vec!["bottom".to_owned()]);
    if names.is_empty() {
        return Err(ctx.invalid("support.clamped", "[]".to_owned(), "must name at least one face"));
    }
    let mut clamped: Vec<Face> = Vec::with_capacity(names.len());
    for (i, n) in names.iter().enumerate() {
        let field = format!("support.clamped[{i}]");
        let face = Face::from_name(n).ok_or_else(|| {
            ctx.invalid(&field, format_str(n), "must be one of bottom, top, x0, x1, y0, y1 (and not top)")
        })?;
        if face == Face::Top {
            return Err(ctx.invalid(&field, format_str(n), "the top face carries the probe and cannot be clamped"));
        }
        if let Some(j) = clamped.iter().position(|&f| f == face) {
            return Err(ctx.invalid(&field, format_str(n), format!("repeats support.clamped[{j}]")));
        }
        clamped.push(face);
    }
    Ok(Support { clamped })
}

/// `probe`: its radius (the footprint fits on the top face of the box of `size`, m) and mass.
fn resolve_probe(ctx: &Ctx<'_>, probe: Option<ProbeSpec>, size: &Vector3<f64>) -> Result<Probe, SceneError> {
    let p = probe.ok_or_else(|| ctx.missing("probe"))?;
    let radius = ctx.positive("probe.radius", p.radius.ok_or_else(|| ctx.missing("probe.radius"))?)?;
    let face_min = size.x.min(size.y);
    if 2.0 * radius > face_min {
        return Err(ctx.invalid(
            "probe.radius",
            format_float(radius),
            format!(
                "the footprint disc (diameter {}) must fit on the top face: 2 r <= min(Lx, Ly) = {}",
                format_derived(2.0 * radius),
                format_derived(face_min)
            ),
        ));
    }
    let mass = ctx.positive("probe.mass", p.mass.unwrap_or(DEFAULT_PROBE_MASS))?;
    Ok(Probe { radius, mass })
}

/// `render.vertices`, within the accepted range.
fn resolve_render(ctx: &Ctx<'_>, render: Option<RenderSpec>) -> Result<Render, SceneError> {
    let r = render.ok_or_else(|| ctx.missing("render"))?;
    let vertices = r.vertices.ok_or_else(|| ctx.missing("render.vertices"))?;
    if !(MIN_RENDER_VERTICES..=MAX_RENDER_VERTICES).contains(&vertices) {
        return Err(ctx.invalid(
            "render.vertices",
            vertices.to_string(),
            format!("must lie in {MIN_RENDER_VERTICES} to {MAX_RENDER_VERTICES}"),
        ));
    }
    Ok(Render { vertices: vertices as u32 })
}

/// `reference`: the reference meshing's sizes (m), by default from the probe's `radius`, the
/// solid's minimum wall and size, and the grading.
fn resolve_reference(ctx: &Ctx<'_>, reference: Option<ReferenceSpec>, solid: &Solid, radius: f64) -> Result<ReferenceMeshing, SceneError> {
    let rs = reference.unwrap_or_default();
    let h_probe = ctx.positive("reference.h_probe", rs.h_probe.unwrap_or(radius / 8.0))?;
    let h_wall = ctx.positive("reference.h_wall", rs.h_wall.unwrap_or(solid.min_wall / 4.0))?;
    let h_max = ctx.positive("reference.h_max", rs.h_max.unwrap_or(solid.size.min() / 10.0))?;
    let grading = ctx.positive("reference.grading", rs.grading.unwrap_or(0.2))?;
    if grading > 1.0 {
        return Err(ctx.invalid("reference.grading", format_float(grading), "must be at most 1"));
    }
    Ok(ReferenceMeshing { h_probe, h_wall, h_max, grading })
}

/// `loads`: at least one, at most the schema's count, each checked against the box of `size`
/// (m), the probe's `radius` (m) and the load cases before it.
fn resolve_loads(ctx: &Ctx<'_>, loads: Option<Vec<LoadSpec>>, size: &Vector3<f64>, radius: f64) -> Result<Vec<Load>, SceneError> {
    let load_specs = loads.ok_or_else(|| ctx.missing("loads"))?;
    if load_specs.is_empty() {
        return Err(ctx.invalid("loads", "[]".to_owned(), "must hold at least one load case"));
    }
    ctx.at_most_items("loads", load_specs.len(), "load cases")?;
    let mut loads: Vec<Load> = Vec::with_capacity(load_specs.len());
    for (i, l) in load_specs.iter().enumerate() {
        let load = load(ctx, i, l, &loads, size, radius)?;
        loads.push(load);
    }
    Ok(loads)
}

fn hole(ctx: &Ctx<'_>, i: usize, h: &HoleSpec) -> Result<Hole, SceneError> {
    let at = |key: &str| format!("solid.holes[{i}].{key}");
    let shape = h.shape.as_deref().ok_or_else(|| ctx.missing(at("shape")))?;
    let shape_is_square = ctx.one_of(at("shape"), shape, ["square", "round"])?;
    ctx.not_given(shape_is_square && h.radius.is_some(), at("radius"), "a square hole takes `side`, not `radius`")?;
    ctx.not_given(!shape_is_square && h.side.is_some(), at("side"), "a round hole takes `radius`, not `side`")?;
    let center = h.center.ok_or_else(|| ctx.missing(at("center")))?;
    ctx.finite_coordinates(&at("center"), &center)?;
    let shape = if shape_is_square {
        HoleShape::Square { side: ctx.positive(at("side"), h.side.ok_or_else(|| ctx.missing(at("side")))?)? }
    } else {
        HoleShape::Round { radius: ctx.positive(at("radius"), h.radius.ok_or_else(|| ctx.missing(at("radius")))?)? }
    };
    Ok(Hole { shape, center: Point2::new(center[0], center[1]) })
}

fn describe_hole(h: &Hole) -> String {
    match h.shape {
        HoleShape::Square { side } => format!(
            "square of side {} at (x, z) = ({}, {})",
            format_float(side),
            format_float(h.center.x),
            format_float(h.center.y)
        ),
        HoleShape::Round { radius } => format!(
            "round of radius {} at (x, z) = ({}, {})",
            format_float(radius),
            format_float(h.center.x),
            format_float(h.center.y)
        ),
    }
}

fn hole_geometry(
    ctx: &Ctx<'_>,
    i: usize,
    hole: &Hole,
    earlier: &[Hole],
    size: &Vector3<f64>,
    min_wall: f64,
) -> Result<(), SceneError> {
    let field = format!("solid.holes[{i}]");
    let e = hole.extent();
    let (lx, lz) = (size.x, size.z);
    let extent = format!(
        "extent x [{}, {}], z [{}, {}]",
        format_derived(e.x[0]),
        format_derived(e.x[1]),
        format_derived(e.z[0]),
        format_derived(e.z[1])
    );
    if e.x[1] <= 0.0 || e.x[0] >= lx || e.z[1] <= 0.0 || e.z[0] >= lz {
        return Err(ctx.invalid(
            field,
            describe_hole(hole),
            format!(
                "lies outside the box: its {extent} misses the cross-section (0, {}) x (0, {})",
                format_float(lx),
                format_float(lz)
            ),
        ));
    }
    for (face, gap) in hole.face_gaps(size) {
        if gap <= 0.0 {
            return Err(ctx.invalid(
                field,
                describe_hole(hole),
                format!("cuts the surface: its {extent} crosses the box face {}", face.name()),
            ));
        }
    }
    for (face, gap) in hole.face_gaps(size) {
        if gap < min_wall {
            let (shown, short) = shown_wall(gap, min_wall);
            return Err(ctx.invalid(
                field,
                describe_hole(hole),
                format!(
                    "thin wall: {shown} m to the box face {} is less than solid.min_wall = {}{short}",
                    face.name(),
                    format_float(min_wall)
                ),
            ));
        }
    }
    for (k, other) in earlier.iter().enumerate() {
        let gap = hole.gap_to(other);
        if gap.abs() <= touch_tolerance(hole, other) {
            return Err(ctx.invalid(
                field,
                describe_hole(hole),
                format!(
                    "touches solid.holes[{k}] (tangent: the gap {} m is zero to within rounding); touching holes overlap",
                    format_derived(gap)
                ),
            ));
        }
        if gap <= 0.0 {
            return Err(ctx.invalid(
                field,
                describe_hole(hole),
                format!("overlaps solid.holes[{k}] (gap {} m)", format_derived(gap)),
            ));
        }
        if gap < min_wall {
            let (shown, short) = shown_wall(gap, min_wall);
            return Err(ctx.invalid(
                field,
                describe_hole(hole),
                format!(
                    "thin wall: the gap {shown} m to solid.holes[{k}] is less than solid.min_wall = {}{short}",
                    format_float(min_wall)
                ),
            ));
        }
    }
    Ok(())
}

/// A computed wall thickness `gap` (m) below `min_wall` as the thin-wall message shows it, and a
/// note: rounded to 9 digits with no note, unless that rounding prints `min_wall` itself (a wall
/// meant to be exactly `min_wall` that the binary floating-point arithmetic of the coordinates
/// made a hair thinner, `0.03 - 0.02`); then with all its digits and by how much it falls short,
/// so that a message never reads "0.01 is less than 0.01". Python: `scene._shown_wall`.
fn shown_wall(gap: f64, min_wall: f64) -> (String, String) {
    let rounded = format_derived(gap);
    if rounded != format_float(min_wall) && rounded != format_derived(min_wall) {
        return (rounded, String::new());
    }
    let note = format!(
        " (short by {} m, from rounding in the floating-point arithmetic of the coordinates)",
        format_derived(min_wall - gap)
    );
    (format_float(gap), note)
}

/// The largest |gap| (m) between two holes that counts as zero, i.e. as tangent holes: 16
/// rounding units of the magnitudes that the gap is computed from (both centres' coordinates and
/// half widths), far below any wall a mesh could resolve. A computed gap of `3.5e-18` m between
/// circles meant to touch is a touch (an overlap), not a thin wall. Python:
/// `scene._touch_tolerance`.
fn touch_tolerance(a: &Hole, b: &Hole) -> f64 {
    let scale = a.center.x.abs()
        + a.center.y.abs()
        + b.center.x.abs()
        + b.center.y.abs()
        + a.half_width()
        + b.half_width();
    16.0 * f64::EPSILON * scale
}

fn load(
    ctx: &Ctx<'_>,
    i: usize,
    l: &LoadSpec,
    earlier: &[Load],
    size: &Vector3<f64>,
    radius: f64,
) -> Result<Load, SceneError> {
    let at = |key: &str| format!("loads[{i}].{key}");
    let name = l.name.as_deref().ok_or_else(|| ctx.missing(at("name")))?;
    ctx.name(at("name"), name)?;
    if let Some(j) = earlier.iter().position(|e| e.name == name) {
        return Err(ctx.invalid(at("name"), format_str(name), format!("repeats loads[{j}].name; load names must be unique")));
    }
    let kind = l.kind.as_deref().ok_or_else(|| ctx.missing(at("kind")))?;
    let is_force = ctx.one_of(at("kind"), kind, ["force", "indent"])?;
    ctx.not_given(is_force && l.depths.is_some(), at("depths"), "a force load takes `force`, not `depths`")?;
    ctx.not_given(!is_force && l.force.is_some(), at("force"), "an indent load takes `depths`, not `force`")?;
    let point = l.point.ok_or_else(|| ctx.missing(at("point")))?;
    ctx.finite_coordinates(&at("point"), &point)?;
    for (k, (axis, length)) in [("x", size.x), ("y", size.y)].into_iter().enumerate() {
        let x = point[k];
        let field = format!("loads[{i}].point[{k}]");
        if !(0.0..=length).contains(&x) {
            return Err(ctx.invalid(
                field,
                format_float(x),
                format!("lies off the top face: need 0 <= {axis} <= L{axis} = {}", format_float(length)),
            ));
        }
        if x < radius || x > length - radius {
            return Err(ctx.invalid(
                field,
                format_float(x),
                format!(
                    "the footprint disc of radius probe.radius = {} must lie on the top face: need {} <= {axis} <= {}",
                    format_float(radius),
                    format_float(radius),
                    format_derived(length - radius)
                ),
            ));
        }
    }
    let kind = if is_force {
        let force = l.force.ok_or_else(|| ctx.missing(at("force")))?;
        ctx.finite_coordinates(&at("force"), &force)?;
        LoadKind::Force { force: Vector3::new(force[0], force[1], force[2]) }
    } else {
        let depths = l.depths.as_ref().ok_or_else(|| ctx.missing(at("depths")))?;
        if depths.is_empty() {
            return Err(ctx.invalid(at("depths"), "[]".to_owned(), "must hold at least one depth"));
        }
        if depths.len() > MAX_ITEMS {
            return Err(ctx.invalid(
                at("depths"),
                format!("{} depths", depths.len()),
                format!("at most {MAX_ITEMS} depths"),
            ));
        }
        for (j, &d) in depths.iter().enumerate() {
            let field = format!("loads[{i}].depths[{j}]");
            ctx.positive(&field, d)?;
            if j > 0 && d <= depths[j - 1] {
                return Err(ctx.invalid(
                    field,
                    format_float(d),
                    format!(
                        "depths must be strictly increasing: loads[{i}].depths[{}] = {}",
                        j - 1,
                        format_float(depths[j - 1])
                    ),
                ));
            }
            if d > radius {
                return Err(ctx.invalid(
                    field,
                    format_float(d),
                    format!("must be <= probe.radius = {}", format_float(radius)),
                ));
            }
            if d >= size.z {
                return Err(ctx.invalid(
                    field,
                    format_float(d),
                    format!("must be < Lz = {}", format_float(size.z)),
                ));
            }
        }
        LoadKind::Indent { depths: depths.clone() }
    };
    Ok(Load { name: name.to_owned(), point: Point2::new(point[0], point[1]), kind })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_column_is_one_based() {
        let text = "a = 1\nbb = é2\n";
        assert_eq!(line_column(text, 0), (1, 1));
        assert_eq!(line_column(text, 6), (2, 1));
        assert_eq!(line_column(text, 11), (2, 6));
    }
}
