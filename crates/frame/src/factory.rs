//! The frame-skeleton as a method of the suite: [`FrameFactory`] offers the presets (see
//! [`crate::Options`] and [`PRESETS`]) through the common interface of `skelbench-method`: the
//! default reading `corrected`, the literal `paper`, the whole-frame solve `stiffness`, the
//! earlier default `legacy`, and `corrected` with one reading changed each, so that the report
//! shows what each choice costs.

use skelbench_method::{Method, MethodError, MethodFactory, ProbeState, Response};
use skelbench_scene::{RenderMesh, Scene};

use crate::error::FrameError;
use crate::model::FrameSkeleton;
use crate::options::Options;

/// The configurations of [`FrameFactory`], default first:
///
/// | preset | reading |
/// |---|---|
/// | `corrected` | METHOD.md's default ([`Options::corrected`]) |
/// | `paper` | the paper's text read literally ([`Options::paper`]) |
/// | `stiffness` | `corrected`, the skeleton solved as one frame ([`Options::stiffness`]) |
/// | `legacy` | the earlier default ([`Options::legacy`]) |
/// | `summed` | `corrected` with the frames' displacements summed, not averaged |
/// | `minwall` | `corrected` with the square of side = the smallest wall as section |
/// | `slab` | `corrected` with the slab `t x Ly` of the thinnest wall as section |
/// | `frame-a` | `corrected` with `A` moved by the frame compliance, not by the probe |
/// | `disc` | `corrected` with Boussinesq's disc law for `A` under a `force` load |
/// | `per-region` | `corrected` with the paper's per-region interpolation and the probe surface replacing the patch |
/// | `contact` | `corrected` with a local contact field from contact mechanics around `A` ([`Options::contact`]) |
pub const PRESETS: [&str; 11] = ["corrected", "paper", "stiffness", "legacy", "summed", "minwall", "slab", "frame-a", "disc", "per-region", "contact"];

/// The readings a parameter sweep runs ([`MethodFactory::sweep_configurations`]).
pub const SWEEP_READINGS: [&str; 4] = ["corrected", "paper", "legacy", "contact"];

/// The options of a named preset, if it is one.
pub fn preset(name: &str) -> Option<Options> {
    use crate::options::{Blend, Combine, ContactMotion, ProbeSurface, SectionChoice};
    let c = Options::corrected();
    match name {
        "corrected" => Some(c),
        "paper" => Some(Options::paper()),
        "stiffness" => Some(Options::stiffness()),
        "legacy" => Some(Options::legacy()),
        "summed" => Some(Options { combine: Combine::SumOfFrames, ..c }),
        "minwall" => Some(Options { section: SectionChoice::MinWallSquare, ..c }),
        "slab" => Some(Options { section: SectionChoice::WallSlab, ..c }),
        "frame-a" => Some(Options { contact_motion: ContactMotion::FrameCompliance, ..c }),
        "disc" => Some(Options { contact_motion: ContactMotion::ProbeDisc, ..c }),
        "per-region" => Some(Options { blend: Blend::PerRegion, probe_surface: ProbeSurface::Replace, ..c }),
        "contact" => Some(Options::contact()),
        _ => None,
    }
}

fn method_error(config: &str, e: FrameError) -> MethodError {
    let method = format!("frame/{config}");
    match e {
        FrameError::NotSimpleHole { .. } | FrameError::UnreachableAnchor { .. } | FrameError::NoSupport => {
            MethodError::NotApplicable { method, cause: e.to_string() }
        }
        FrameError::BadProbe { .. } | FrameError::ContactOffTopFace { .. } => {
            MethodError::BadProbe { method, cause: e.to_string() }
        }
        _ => MethodError::Failed { method, cause: e.to_string() },
    }
}

/// The frame-skeleton model, one configuration per preset.
#[derive(Debug, Clone, Copy, Default)]
pub struct FrameFactory;

/// A built [`FrameSkeleton`] with the preset's name for its errors.
#[derive(Debug)]
pub struct FrameMethod {
    /// The model.
    pub model: FrameSkeleton,
    config: &'static str,
}

impl Method for FrameMethod {
    fn update(&mut self, probe: &ProbeState) -> Result<Response<'_>, MethodError> {
        let config = self.config;
        self.model.update(probe).map_err(|e| method_error(config, e))
    }

    fn memory_bytes(&self) -> usize {
        self.model.memory_bytes()
    }

    fn work(&self) -> Option<skelbench_method::Work> {
        Some(self.model.work())
    }

    fn build_work(&self) -> Option<skelbench_method::Work> {
        Some(self.model.build_work())
    }
}

impl MethodFactory for FrameFactory {
    fn name(&self) -> &str {
        "frame"
    }

    fn configurations(&self) -> Vec<String> {
        PRESETS.iter().map(|s| s.to_string()).collect()
    }

    fn build(&self, scene: &Scene, mesh: &RenderMesh, config: &str) -> Result<Box<dyn Method>, MethodError> {
        let Some(i) = PRESETS.iter().position(|p| *p == config) else {
            return Err(MethodError::UnknownConfiguration {
                method: "frame".into(),
                config: config.into(),
                offered: PRESETS.join(", "),
            });
        };
        let name = PRESETS[i];
        let options = preset(name).expect("every preset has options");
        let model = FrameSkeleton::from_render_mesh(scene, mesh, options).map_err(|e| method_error(name, e))?;
        Ok(Box::new(FrameMethod { model, config: name }))
    }

    /// The sweep's frame readings: the default, the literal text, the earlier default and the
    /// local-contact variant (the others, one reading changed each, are in the suite's report).
    fn sweep_configurations(&self) -> Vec<String> {
        SWEEP_READINGS.iter().map(|s| s.to_string()).collect()
    }

    /// The error budget ([`crate::budget`]) of the readings in [`crate::budget::BUDGET_READINGS`].
    fn tables(
        &self,
        scene: &Scene,
        mesh: &RenderMesh,
        config: &str,
        cases: &[(&skelbench_scene::Load, &skelbench_scene::Reference)],
    ) -> Result<Vec<skelbench_method::MethodTable>, MethodError> {
        if !crate::budget::BUDGET_READINGS.contains(&config) {
            return Ok(Vec::new());
        }
        let rows = crate::budget::budget(scene, mesh, config, cases)?;
        Ok(vec![crate::budget::table(config, &rows)])
    }
}
