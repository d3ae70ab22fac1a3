//! The scene file as written: serde types that mirror `meshes/scenes/SCHEMA.md` key for key.
//!
//! Every table denies unknown keys. Every field is optional here, so that a missing field is
//! reported by [`crate::validate`] with its exact path rather than by serde; defaults are
//! resolved there too. Holes and loads are flat records (not internally tagged enums, whose
//! buffering loses the field path and interacts badly with `deny_unknown_fields`): a key that
//! belongs to the other shape or kind is rejected by validation as an unknown key.
//!
//! [`SceneFile`] also serializes, which is how [`crate::Scene::to_toml`] writes a scene back.

use serde::{Deserialize, Serialize};

/// The whole scene file.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneFile {
    /// Schema version; must be `1`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub schema: Option<i64>,
    /// Scene name, `[a-z0-9_]+`; defaults to the file stem.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// Free text.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub description: Option<String>,
    /// `[solid]`: the holed box.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub solid: Option<SolidSpec>,
    /// `[material]`: linear isotropic elasticity.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub material: Option<MaterialSpec>,
    /// `[support]`: clamped faces.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub support: Option<SupportSpec>,
    /// `[probe]`: the spherical probe.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub probe: Option<ProbeSpec>,
    /// `[render]`: the render mesh.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub render: Option<RenderSpec>,
    /// `[reference]`: element sizes of the finite-element reference.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reference: Option<ReferenceSpec>,
    /// `[[loads]]`: the load cases.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub loads: Option<Vec<LoadSpec>>,
}

/// `[solid]`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SolidSpec {
    /// `[Lx, Ly, Lz]` (m).
    #[serde(default, skip_serializing_if = "Option::is_none", deserialize_with = "fixed::deserialize")]
    pub size: Option<[f64; 3]>,
    /// Declared smallest wall thickness (m).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub min_wall: Option<f64>,
    /// `[[solid.holes]]`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub holes: Option<Vec<HoleSpec>>,
}

/// `[[solid.holes]]`: `shape` decides which of `side` and `radius` is allowed.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HoleSpec {
    /// `"square"` or `"round"`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub shape: Option<String>,
    /// `(x, z)` of the hole axis (m).
    #[serde(default, skip_serializing_if = "Option::is_none", deserialize_with = "fixed::deserialize")]
    pub center: Option<[f64; 2]>,
    /// Side length of a square hole (m).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub side: Option<f64>,
    /// Radius of a round hole (m).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub radius: Option<f64>,
}

/// `[material]`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MaterialSpec {
    /// Young's modulus E (Pa).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub young: Option<f64>,
    /// Poisson's ratio nu.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub poisson: Option<f64>,
    /// Density (kg/m^3).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub density: Option<f64>,
}

/// `[support]`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SupportSpec {
    /// Face names held fixed.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub clamped: Option<Vec<String>>,
}

/// `[probe]`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProbeSpec {
    /// Sphere radius = footprint disc radius (m).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub radius: Option<f64>,
    /// Probe mass (kg).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mass: Option<f64>,
}

/// `[render]`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RenderSpec {
    /// Target vertex count of the render mesh.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub vertices: Option<i64>,
}

/// `[reference]`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReferenceSpec {
    /// Element size at the probe footprint (m).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub h_probe: Option<f64>,
    /// Element size along hole walls (m).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub h_wall: Option<f64>,
    /// Largest element size (m).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub h_max: Option<f64>,
    /// Growth of the element size with the distance from the footprint (m per m).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub grading: Option<f64>,
}

/// `[[loads]]`: `kind` decides which of `force` and `depths` is allowed.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LoadSpec {
    /// Unique name, `[a-z0-9_]+`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// `"force"` or `"indent"`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub kind: Option<String>,
    /// `(x, y)` of the contact point on the top face (m).
    #[serde(default, skip_serializing_if = "Option::is_none", deserialize_with = "fixed::deserialize")]
    pub point: Option<[f64; 2]>,
    /// Total force (N) of a `force` load.
    #[serde(default, skip_serializing_if = "Option::is_none", deserialize_with = "fixed::deserialize")]
    pub force: Option<[f64; 3]>,
    /// Penetration depths (m) of an `indent` load.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub depths: Option<Vec<f64>>,
}

/// Fixed-length float arrays (`solid.size`, `solid.holes[i].center`, `loads[i].point`,
/// `loads[i].force`) that refuse extra entries as well as missing ones: serde's own arrays stop
/// reading after `N` elements, so `size = [0.1, 0.06, 0.05, 0.01]` would pass as a 3-vector.
mod fixed {
    use std::fmt;

    use serde::de::{Deserializer, Error, SeqAccess, Visitor};

    struct Fixed<const N: usize>;

    impl<'de, const N: usize> Visitor<'de> for Fixed<N> {
        type Value = [f64; N];

        fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
            write!(f, "an array of length {N}")
        }

        fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<[f64; N], A::Error> {
            let mut out = [0.0; N];
            let mut n = 0;
            while let Some(x) = seq.next_element::<f64>()? {
                if n < N {
                    out[n] = x;
                }
                n += 1;
            }
            if n == N { Ok(out) } else { Err(A::Error::invalid_length(n, &self)) }
        }
    }

    pub fn deserialize<'de, D: Deserializer<'de>, const N: usize>(d: D) -> Result<Option<[f64; N]>, D::Error> {
        d.deserialize_seq(Fixed::<N>).map(Some)
    }
}
