//! The pick-and-place pipeline of the app, as one core function (UR5.md §9.2; paper §4,
//! Experiment 4): a 3D demonstration set moved into the workspace
//! ([`super::workspace::fit_demos_to_workspace`]), a GMM of [`SCENE_K`] components fitted to it, the
//! reproduction's start and end as the source via-points, a transfer to a pick and a place
//! (Case 2 between them; or the ProMP baseline, learned from the scene's own demonstrations),
//! and the joint path of the transferred trajectory (placement as-is,
//! pick and place given, gripper TCP [`SCENE_TOOL_LENGTH`] along flange z).
//!
//! The app's offered locations are the demonstration's own start and end plus fixed offsets
//! ([`PICK_OFFSETS`], [`PLACE_OFFSETS`]), rounded to the millimetre.

use crate::align::Aligned;
use crate::demos::DemoSet;
use crate::model::{FitParams, Model};
use crate::transfer::outcome::{run_method, Outcome};
use crate::transfer::{Method, Task as TransferTask};

use super::error::KinematicsError;
use super::options::{PathOptions, PlacementOption, TaskKind};
use super::path::{JointPath, PartialPath};
use super::task::Placement;
use super::workspace::{fit_demos_to_workspace, out_of_workspace, OutOfWorkspace};

/// Components of the pick-and-place model (the app's choice: lift, carry and descent).
pub const SCENE_K: usize = 6;
/// Samples of the reproduction and of the transferred trajectory.
pub const SCENE_SAMPLES: usize = 200;
/// Gripper length (m): the TCP offset along flange z.
pub const SCENE_TOOL_LENGTH: f64 = 0.15;
/// Pick locations offered, as offsets (m) from the reproduction's start.
pub const PICK_OFFSETS: [[f64; 3]; 3] = [[0.0, 0.0, 0.0], [0.08, 0.16, 0.0], [-0.1, -0.12, 0.0]];
/// Place locations offered, as offsets (m) from the reproduction's end.
pub const PLACE_OFFSETS: [[f64; 3]; 3] = [[0.0, 0.0, 0.0], [0.1, -0.14, 0.0], [-0.08, 0.12, 0.05]];

/// A pick-and-place scene: the demonstrations in the workspace and their model.
#[derive(Debug, Clone)]
pub struct PickPlaceScene {
    /// The demonstrations, translated into the workspace.
    pub demos: DemoSet,
    /// The translation applied (m).
    pub shift: [f64; 3],
    /// The fitted model.
    pub model: Model,
    /// The demonstrations as the model was fitted on them (aligned): what the ProMP baseline
    /// learns from.
    pub aligned: Aligned,
    /// The reproduction's first point (the source pick, m).
    pub start: [f64; 3],
    /// The reproduction's last point (the source place, m).
    pub end: [f64; 3],
    /// The offered pick locations.
    pub picks: Vec<[f64; 3]>,
    /// The offered place locations.
    pub places: Vec<[f64; 3]>,
}

fn round_mm(v: f64) -> f64 {
    (v * 1000.0).round() / 1000.0
}

/// Builds the scene of a 3D demonstration set.
///
/// # Errors
/// [`KinematicsError::InvalidTrajectory`] when the set is not 3D or cannot be fitted.
pub fn pick_place_scene(set: &DemoSet) -> Result<PickPlaceScene, KinematicsError> {
    let (demos, shift) = fit_demos_to_workspace(set)?;
    let params = FitParams { k: crate::gmm::KChoice::Fixed(SCENE_K), ..FitParams::default() };
    let (model, aligned) =
        Model::fit(&demos, &params).map_err(|e| KinematicsError::InvalidTrajectory { reason: format!("fitting `{}`: {e}", set.name) })?;
    let repro = model.reproduce(SCENE_SAMPLES);
    let n = repro.mean.nrows();
    let row = |i: usize| [repro.mean[(i, 0)], repro.mean[(i, 1)], repro.mean[(i, 2)]];
    let (start, end) = (row(0), row(n - 1));
    let offset = |p: [f64; 3], o: &[f64; 3]| [round_mm(p[0] + o[0]), round_mm(p[1] + o[1]), round_mm(p[2] + o[2])];
    let picks = PICK_OFFSETS.iter().map(|o| offset(start, o)).collect();
    let places = PLACE_OFFSETS.iter().map(|o| offset(end, o)).collect();
    Ok(PickPlaceScene { demos, shift, model, aligned, start, end, picks, places })
}

/// The transferred trajectory and its joint path for one pick and place.
#[derive(Debug, Clone)]
pub struct PickPlacePlan {
    /// The transfer (its target mean is the path the robot follows).
    pub transfer: Outcome,
    /// Set when the transferred arc leaves the workspace.
    pub out_of_workspace: Option<OutOfWorkspace>,
    /// The joint path (with the `out_of_workspace` warning of the planner when set).
    pub path: JointPath,
}

/// Transfers the scene's motion to `pick` → `place` with `method` and plans it with
/// `options` (its placement is forced to as-is, its pick and place to these, its TCP to the
/// gripper when left at the default).
///
/// The transfer runs with exact via-points (the task default, [`TransferTask::is_exact`]); the
/// default of the app, the CLI and `tests/issue_12_defaults.rs` is [`Method::default`]
/// (`auto`), which keeps the carried arc inside [`super::workspace::WORKSPACE_RADIUS`] × [`super::workspace::WORKSPACE_HEIGHT`]
/// for every offered pick and place inside it (the paper's `mkt` does not for 3D-cube-pick
/// P2→L2: its per-axis scales swing the arc to 0.72 m).
///
/// # Errors
/// As [`transfer_pick_place`], and every planning error.
pub fn plan_pick_place(
    scene: &PickPlaceScene,
    method: Method,
    pick: [f64; 3],
    place: [f64; 3],
    options: &PathOptions,
) -> Result<PickPlacePlan, KinematicsError> {
    let result = transfer_pick_place(scene, method, pick, place)?;
    let (source, notes) = carry_source_of(&result, pick, place);
    // The planner itself warns `out_of_workspace` for the placed path (task.rs).
    let mut path = pick_place_path_options(options, pick, place)?.plan(TaskKind::PickPlace, result.times(), &source)?;
    path.warnings.extend(notes);
    let outside = out_of_workspace(result.target_mean());
    Ok(PickPlacePlan { transfer: result, out_of_workspace: outside, path })
}

/// A pick and place planned by [`plan_pick_place_partial`]: infeasible stretches are
/// reported, not refused.
#[derive(Debug, Clone)]
pub struct PickPlacePartialPlan {
    /// The transfer (its target mean is the path the robot follows).
    pub transfer: Outcome,
    /// Set when the transferred arc leaves the workspace.
    pub out_of_workspace: Option<OutOfWorkspace>,
    /// The joint path, its per-sample feasibility and its infeasible intervals.
    pub partial: PartialPath,
}

/// As [`plan_pick_place`], but a path infeasible in parts comes back with its infeasible
/// intervals ([`PathOptions::plan_partial`]) instead of an error: what the app shows.
///
/// # Errors
/// As [`transfer_pick_place`], and bad options.
pub fn plan_pick_place_partial(
    scene: &PickPlaceScene,
    method: Method,
    pick: [f64; 3],
    place: [f64; 3],
    options: &PathOptions,
) -> Result<PickPlacePartialPlan, KinematicsError> {
    let result = transfer_pick_place(scene, method, pick, place)?;
    let (source, notes) = carry_source_of(&result, pick, place);
    let mut partial = pick_place_path_options(options, pick, place)?.plan_partial(TaskKind::PickPlace, result.times(), &source)?;
    partial.path.warnings.extend(notes);
    let outside = out_of_workspace(result.target_mean());
    Ok(PickPlacePartialPlan { transfer: result, out_of_workspace: outside, partial })
}

/// The rows of an n × 3 trajectory as points.
fn points(mean: &nalgebra::DMatrix<f64>) -> Vec<nalgebra::Vector3<f64>> {
    mean.row_iter().map(|r| nalgebra::Vector3::new(r[0], r[1], r[2])).collect()
}

/// The path the planner carries for a transfer to `pick` → `place`
/// ([`super::carry::carry_source`]): the demonstration's vertical profile (the source GMR
/// mean, [`Outcome::source_mean`]) with the transfer's horizontal shape, or the demonstration
/// alone, unrotated, where its start → end differs in direction from the target's (then a
/// warning says so). Rows of [x, y, z], from the pick to the place exactly.
pub fn carry_source_of(outcome: &Outcome, pick: [f64; 3], place: [f64; 3]) -> (Vec<Vec<f64>>, Vec<super::path::PathWarning>) {
    let (demo, transferred) = (points(outcome.source_mean()), points(outcome.target_mean()));
    let (carry, notes) = super::carry::carry_source(&demo, &transferred, pick.into(), place.into());
    let rows = carry.iter().map(|p| vec![p.x, p.y, p.z]).collect();
    let warnings = notes.into_iter().map(|message| super::path::PathWarning { span: None, singularity: None, message }).collect();
    (rows, warnings)
}

/// The first step of [`plan_pick_place`]: the transfer of the scene's motion to `pick` →
/// `place` with `method` (exact via-points, [`SCENE_SAMPLES`] samples; `promp` learns from
/// the scene's aligned demonstrations, [`PickPlaceScene::aligned`]); its target mean is what
/// the second step plans with [`pick_place_path_options`]. (The WASM package runs the two
/// steps in its two modules.)
///
/// # Errors
/// [`KinematicsError::InvalidParam`] (`pick`, `place`) for a point that is not finite or lies
/// below the table (z < 0); [`KinematicsError::Transfer`] for a failed transfer.
pub fn transfer_pick_place(scene: &PickPlaceScene, method: Method, pick: [f64; 3], place: [f64; 3]) -> Result<Outcome, KinematicsError> {
    for (name, p) in [("pick", pick), ("place", place)] {
        if p.iter().any(|v| !v.is_finite()) {
            return Err(KinematicsError::InvalidParam { name, reason: format!("is {p:?}; give finite coordinates [x, y, z] in metres") });
        }
        if p[2] < 0.0 {
            return Err(KinematicsError::InvalidParam {
                name,
                reason: format!("is {:.3} m below the table (z = {:.3} m); give a point on or above the table (z ≥ 0)", -p[2], p[2]),
            });
        }
    }
    let (t0, t1) = scene.model.time_range;
    let task = TransferTask {
        samples: SCENE_SAMPLES,
        method,
        source_via: vec![scene.start.to_vec(), scene.end.to_vec()],
        source_via_times: Some(vec![t0, t1]),
        target_via: vec![pick.to_vec(), place.to_vec()],
        ..TransferTask::from_json(r#"{"source_via": [], "target_via": []}"#).expect("a valid empty task")
    };
    run_method(&scene.model, Some(&scene.aligned), &task, method).map_err(KinematicsError::Transfer)
}

/// The error for an option (`pick`, `place`, `taskPose`) that a scene's planning sets itself:
/// one given would be overridden without a word. [`pick_place_path_options`] refuses those it
/// can see in [`PathOptions`]; a caller that knows which options were given (the WASM
/// bindings: a `taskPose` of `"fit"`, the default, is refused only when given) refuses the rest.
pub fn set_by_the_scene(name: &'static str) -> KinematicsError {
    KinematicsError::InvalidParam {
        name,
        reason: "a pick and place of the scene sets the pick, the place and the placement itself (the trajectory as it is); give the pick and the place as the arguments, and drop this option".into(),
    }
}

/// The second step of [`plan_pick_place`]: the options its joint path is planned with,
/// `options` with the placement forced to as-is and the pick and the place to these.
///
/// # Errors
/// [`KinematicsError::InvalidParam`] when `options` set `pick`, `place` or a `taskPose` pose:
/// the scene's planning sets them itself, and one given would be overridden without a word.
pub fn pick_place_path_options(options: &PathOptions, pick: [f64; 3], place: [f64; 3]) -> Result<PathOptions, KinematicsError> {
    let given = [
        ("pick", options.pick.is_some()),
        ("place", options.place.is_some()),
        ("taskPose", matches!(options.task_pose.0, Placement::Pose { .. })),
    ];
    if let Some((name, _)) = given.into_iter().find(|(_, set)| *set) {
        return Err(set_by_the_scene(name));
    }
    let mut opts = options.clone();
    opts.task_pose = PlacementOption(Placement::AsIs);
    opts.pick = Some(pick);
    opts.place = Some(place);
    Ok(opts)
}
