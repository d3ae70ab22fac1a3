//! `skelbench deform`: the per-vertex displacements of one method on one load case, as JSON
//! and VTU.

use std::path::PathBuf;

use anyhow::{bail, Context, Result};
use clap::Args;
use nalgebra::Vector3;
use skelbench_bench::calibrate::{calibrate, CalibratedFrameFactory, Case};
use skelbench_bench::{suite, vtu, SceneInput};
use skelbench_method::MethodFactory;
use skelbench_scene::{ReferenceError, RenderMeshError, Scene};

use crate::outcome::Outcome;
use crate::root::{find_root, SCENES_DIR};

#[derive(Debug, Args)]
pub struct DeformArgs {
    /// The scene: a scene file, or the name of one in ROOT/meshes/scenes.
    #[arg(value_name = "SCENE")]
    scene: String,
    /// The load case.
    #[arg(long, value_name = "NAME")]
    load: String,
    /// The method: FAMILY/CONFIG, or FAMILY for its default configuration (e.g. frame/paper,
    /// frame-cal/corrected).
    #[arg(long, value_name = "SPEC", default_value = "frame")]
    method: String,
    /// Output folder (default: ROOT/reports/deform).
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Repository root (default: found upwards from the current folder).
    #[arg(long, value_name = "DIR")]
    root: Option<PathBuf>,
    /// Calibration training set for frame-cal: the load cases whose name contains TEXT.
    #[arg(long, default_value = "center", value_name = "TEXT")]
    train: String,
}

/// The scene file of `arg`: a path if it names an existing file or ends in `.toml`, else
/// `ROOT/meshes/scenes/ARG.toml`.
pub fn scene_path(arg: &str, root: Option<PathBuf>) -> Result<PathBuf> {
    let p = PathBuf::from(arg);
    if p.is_file() || arg.ends_with(".toml") {
        return Ok(p);
    }
    let path = find_root(root)?.join(SCENES_DIR).join(format!("{arg}.toml"));
    if !path.is_file() {
        bail!("{arg}: neither a scene file nor a scene in {}", path.parent().map_or(String::new(), |d| d.display().to_string()));
    }
    Ok(path)
}

pub fn deform(args: DeformArgs) -> Result<Outcome> {
    let path = scene_path(&args.scene, args.root.clone())?;
    let scene = Scene::from_path(&path)?;
    let Some(load) = scene.load(&args.load).cloned() else {
        bail!(
            "--load {}: not a load case of {} (it has {})",
            args.load,
            scene.name,
            scene.loads.iter().map(|l| l.name.as_str()).collect::<Vec<_>>().join(", ")
        );
    };
    let input = SceneInput::read(scene, &path);
    let scene = &input.scene;
    let mesh = match &input.mesh {
        Ok(m) => m,
        Err(e @ (RenderMeshError::Missing { .. } | RenderMeshError::Stale { .. })) => {
            eprintln!("{e}");
            return Ok(Outcome::NeedsRegeneration);
        }
        Err(e) => bail!("{e}"),
    };
    let li = scene.loads.iter().position(|l| l.name == load.name).expect("found above");
    let reference = input.references[li].as_ref().ok();
    if let Err(e @ ReferenceError::Identity { .. }) = &input.references[li] {
        // A result of another case under this load's name: nothing is written.
        eprintln!("{e}");
        return Ok(Outcome::BadInput);
    }
    if let Err(e) = &input.references[li] {
        eprintln!("{e} (writing the method's displacements without the reference)");
    }
    let registry = crate::run::registry();
    let spec = if args.method.contains('/') {
        args.method.clone()
    } else {
        let fam = suite::select(&registry, std::slice::from_ref(&args.method), &[])?;
        fam.first().map(|e| e.label()).context("no configuration")?
    };
    let entry = suite::select(&registry, std::slice::from_ref(&spec), &[])?.remove(0);
    let mut calibrated = CalibratedFrameFactory::new();
    let factory: &dyn MethodFactory = if entry.family() == "frame-cal" {
        let cases: Vec<Case> = scene
            .loads
            .iter()
            .zip(&input.references)
            .filter(|(l, _)| l.name.contains(args.train.as_str()))
            .filter_map(|(l, r)| r.as_ref().ok().map(|r| Case { load: l, reference: r }))
            .collect();
        let held: Vec<String> = scene.loads.iter().filter(|l| !l.name.contains(args.train.as_str())).map(|l| l.name.clone()).collect();
        let c = calibrate(scene, mesh, &entry.config, &cases, &held);
        if let Ok(c) = &c {
            eprintln!(
                "calibrated {}: modulus factor {:.4}, Duffing {:?}",
                entry.label(),
                c.young_scale,
                c.duffing.map(|d| (d.w0_squared, d.b))
            );
        }
        calibrated.insert(&scene.name, &entry.config, c);
        &calibrated
    } else {
        entry.factory.as_ref()
    };
    let mut method = match factory.build(scene, mesh, &entry.config) {
        Ok(m) => m,
        Err(e) => {
            eprintln!("{e}");
            return Ok(Outcome::BadInput);
        }
    };
    let out = match &args.out {
        Some(o) => o.clone(),
        None => find_root(args.root.clone()).unwrap_or_default().join("reports/deform"),
    };
    std::fs::create_dir_all(&out).map_err(|e| skelbench_scene::files::WriteError::new(&out, e))?;
    let stem = format!("{}-{}-{}-{}", scene.name, load.name, entry.family(), entry.config);
    let mut steps_json = Vec::new();
    let mut failed = false;
    for s in 0..load.kind.steps() {
        let probe = suite::probe_of(&load, s);
        let (force, u) = match suite::evaluate(method.as_mut(), &probe) {
            Ok(v) => v,
            Err(cause) => {
                eprintln!("{} step {s}: {cause}", load.name);
                failed = true;
                continue;
            }
        };
        let rstep = reference.map(|r| &r.steps[s]);
        let error: Option<Vec<Vector3<f64>>> = rstep.map(|r| u.iter().zip(&r.displacement).map(|(a, b)| a - b).collect());
        let mut fields: Vec<(&str, &[Vector3<f64>])> = vec![("displacement", &u)];
        if let (Some(r), Some(e)) = (rstep, &error) {
            fields.push(("reference_displacement", &r.displacement));
            fields.push(("error", e));
        }
        let norms: Vec<f64> = error.as_ref().map_or_else(Vec::new, |e| e.iter().map(|x| x.norm()).collect());
        let scalars: Vec<(&str, &[f64])> = if norms.is_empty() { Vec::new() } else { vec![("error_norm", &norms)] };
        let vtu_name = format!("{stem}-step{s}.vtu");
        skelbench_scene::files::write_atomic(&out.join(&vtu_name), vtu::surface_vtu(&mesh.vertices, &mesh.triangles, &fields, &scalars).as_bytes())?;
        let metrics = rstep.map(|r| {
            let areas = skelbench_bench::metrics::vertex_areas(&mesh.vertices, &mesh.triangles);
            let contact = mesh.load_point_vertex(&load.name);
            let ve = skelbench_bench::metrics::field_error(&u, &r.displacement, &areas, contact);
            serde_json::json!({"rel_l2": ve.rel_l2, "dent_rel_l2": ve.dent_rel_l2, "far_rel_l2": ve.far_rel_l2,
                "max_error": ve.max, "contact_error": ve.contact, "rms_over_peak": ve.rms_over_peak,
                "force_error": r.depth.map(|_| skelbench_bench::metrics::force_error(&force, &r.force))})
        });
        steps_json.push(serde_json::json!({
            "step": s,
            "depth": rstep.and_then(|r| r.depth).or(match probe.load { skelbench_method::ProbeLoad::Depth(d) => Some(d), _ => None }),
            "force": [force.x, force.y, force.z],
            "displacement": u.iter().map(|x| [x.x, x.y, x.z]).collect::<Vec<_>>(),
            "reference_force": rstep.map(|r| [r.force.x, r.force.y, r.force.z]),
            "metrics": metrics,
            "vtu": vtu_name,
        }));
        println!("wrote {}", out.join(format!("{stem}-step{s}.vtu")).display());
    }
    let json = serde_json::json!({
        "format": "skelbench-displacements", "version": 1,
        "scene": scene.name, "load": load.name, "method": entry.label(),
        "steps": steps_json,
    });
    let json_path = out.join(format!("{stem}.json"));
    skelbench_scene::files::write_atomic(&json_path, &serde_json::to_vec(&json)?)?;
    println!("wrote {}", json_path.display());
    Ok(if failed { Outcome::BadInput } else { Outcome::Ok })
}
