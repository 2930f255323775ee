//! Bindings the browser app (`www/`) needs that this package does not have yet, written by the
//! `www` branch: transfer (interactive session, compare), junction times, trajectory CSV/JSON
//! text, UR5 link frames, joint paths and their export. Conversion only, each a straight call
//! into the core. Their JS names carry an `app` prefix so that they never clash with the
//! package's own bindings; `www/engine.js` prefers an unprefixed binding when one exists, so a
//! block here can be deleted as soon as the package provides it (`www/NEEDS.md`).
//!
//! Shapes: bulk arrays are row-major (`n × D` positions, `n × D × D` covariances, `n × K`
//! activations, `n × 6` joints); small structured values are plain JS objects.

use js_sys::Float64Array;
use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};
use wasm_bindgen::prelude::*;

use super::demos::DemoSetHandle;
use super::js_error as js_err;
use super::model::ModelHandle;
use crate::align::AlignParams;
use crate::demos::DemoSet;
use crate::gmr::Gmr;
use crate::model::Model;

fn row_major(m: &DMatrix<f64>) -> Vec<f64> {
    let mut out = Vec::with_capacity(m.len());
    for r in m.row_iter() {
        out.extend(r.iter().copied());
    }
    out
}

// ---------------------------------------------------------------------------------------- UR5

use crate::demos::RawDemo;
use crate::kinematics::export::{ros_json, urscript, RosOptions, UrScriptOptions};
use crate::kinematics::task::fit_translation;
use crate::kinematics::{
    link_frames, plan_path, AddApproach, JointPath, MotionParams, Phase, PickPlaceParams, Placement, Pose, Robot, Task, TaskParams,
};

fn robot_named(name: &str) -> Result<Robot, JsError> {
    Robot::by_name(name).ok_or_else(|| js_err(format!("unknown robot `{name}`; use `ur5` or `ur5e`")))
}

fn six(q: &[f64]) -> Result<[f64; 6], JsError> {
    let q: [f64; 6] = q.try_into().map_err(|_| js_err(format!("q has {} values; give the 6 joint angles in radians", q.len())))?;
    if q.iter().any(|v| !v.is_finite()) {
        return Err(js_err("q holds a value that is not a finite number"));
    }
    Ok(q)
}

/// Link frames at joint angles `q` (6, rad): 7 row-major 4×4 matrices (base, then the frames of
/// joints 1–6; the last is the flange), flattened to 112 values.
#[wasm_bindgen(js_name = appUr5LinkFrames)]
pub fn app_ur5_link_frames(robot: &str, q: &[f64]) -> Result<Vec<f64>, JsError> {
    let frames = link_frames(&robot_named(robot)?.dh, &six(q)?);
    Ok(frames.iter().flat_map(|f| f.to_rows().into_iter().flatten()).collect())
}

/// The 3D demos translated into the robot's comfortable box (UR5.md §9.2, the core's fit
/// translation over every demo point); times unchanged.
#[wasm_bindgen(js_name = appFitDemosToWorkspace)]
pub fn app_fit_demos_to_workspace(demos: &DemoSetHandle, robot: &str) -> Result<DemoSetHandle, JsError> {
    robot_named(robot)?;
    let set = &demos.set;
    if set.dim() != 3 {
        return Err(js_err(format!("pick-and-place needs 3D demonstrations; these have {} axes", set.dim())));
    }
    let points: Vec<nalgebra::Vector3<f64>> =
        set.demos().iter().flat_map(|d| d.x.row_iter().map(|r| nalgebra::Vector3::new(r[0], r[1], r[2])).collect::<Vec<_>>()).collect();
    let (shift, _outside) = fit_translation(&points);
    let raw = set
        .demos()
        .iter()
        .map(|d| RawDemo { t: Some(d.t.clone()), x: d.x.row_iter().map(|r| (0..3).map(|j| r[j] + shift[j]).collect()).collect() })
        .collect();
    DemoSet::new(set.name.clone(), set.dt, raw).map(|set| DemoSetHandle { set }).map_err(js_err)
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct PathOptions {
    robot: String,
    #[serde(default)]
    tool_length: Option<f64>,
    #[serde(default)]
    pick: Option<[f64; 3]>,
    #[serde(default)]
    place: Option<[f64; 3]>,
}

fn plan(t: &[f64], x: &[f64], options: JsValue, pick_place: bool) -> Result<AppJointPath, JsError> {
    let o: PathOptions = serde_wasm_bindgen::from_value(options).map_err(|e| js_err(format!("path options: {e}")))?;
    let robot = robot_named(&o.robot)?;
    let mut task = if pick_place { TaskParams::pick_place() } else { TaskParams::writing() };
    if let Some(l) = o.tool_length {
        task.tcp = Pose::from_translation(0.0, 0.0, l);
    }
    if pick_place {
        // The trajectory is already in the base frame (see appFitDemosToWorkspace).
        let p = PickPlaceParams {
            placement: Placement::AsIs,
            pick: o.pick,
            place: o.place,
            add_approach: AddApproach::Auto,
            ..PickPlaceParams::default()
        };
        task.task = Task::PickPlace(p);
    }
    let path = plan_path(&robot, &task, &MotionParams::default(), t, x).map_err(js_err)?;
    Ok(AppJointPath(path))
}

/// Joint path for a 3D trajectory in the base frame (n times, n × 3 positions): approach,
/// grasp, the path, release, retreat. `options`: `{robot, tool_length?, pick?, place?}`.
#[wasm_bindgen(js_name = appUr5PickPlacePath)]
pub fn app_ur5_pick_place_path(t: &[f64], x: &[f64], options: JsValue) -> Result<AppJointPath, JsError> {
    plan(t, x, options, true)
}

/// Joint path writing a 2D trajectory (n × 2) on the default plane (UR5.md §9.1).
#[wasm_bindgen(js_name = appUr5WritingPath)]
pub fn app_ur5_writing_path(t: &[f64], x: &[f64], options: JsValue) -> Result<AppJointPath, JsError> {
    plan(t, x, options, false)
}

/// A planned UR5 joint path.
#[wasm_bindgen(js_name = AppJointPath)]
#[derive(Debug)]
pub struct AppJointPath(JointPath);

#[derive(Serialize)]
struct WarningOut {
    t: f64,
    t_end: f64,
    kind: &'static str,
    message: String,
}

#[derive(Serialize)]
struct EventsOut {
    grasp: Option<f64>,
    release: Option<f64>,
}

#[wasm_bindgen(js_class = AppJointPath)]
impl AppJointPath {
    /// Sample times (s), n.
    pub fn times(&self) -> Vec<f64> {
        self.0.t.clone()
    }

    /// Joint angles (rad), n × 6.
    pub fn joints(&self) -> Vec<f64> {
        self.0.q.iter().flatten().copied().collect()
    }

    /// `[{t, t_end, kind, message}]`.
    pub fn warnings(&self) -> Result<JsValue, JsError> {
        let w: Vec<WarningOut> = self
            .0
            .warnings
            .iter()
            .map(|w| WarningOut {
                t: w.t_start,
                t_end: w.t_end,
                kind: w.singularity.map_or("path", |s| s.name()),
                message: w.message.clone(),
            })
            .collect();
        serde_wasm_bindgen::to_value(&w).map_err(js_err)
    }

    /// The uniform slow-down applied (≥ 1).
    #[wasm_bindgen(js_name = timeScale)]
    pub fn time_scale(&self) -> f64 {
        self.0.time_scale
    }

    /// `{grasp, release}`: the end of the grasp wait and the start of the release wait (s).
    pub fn events(&self) -> Result<JsValue, JsError> {
        let p = &self.0;
        let grasp = p.phase.iter().rposition(|ph| *ph == Phase::Grasp).map(|i| p.t[i]);
        let release = p.phase.iter().position(|ph| *ph == Phase::Release).map(|i| p.t[i]);
        serde_wasm_bindgen::to_value(&EventsOut { grasp, release }).map_err(js_err)
    }

    /// The path as `urscript` or `ros-json`.
    pub fn export(&self, format: &str) -> Result<String, JsError> {
        match format {
            "urscript" => urscript(&self.0, &UrScriptOptions::default()).map_err(js_err),
            "ros-json" => ros_json(&self.0, &RosOptions::default()).map_err(js_err),
            other => Err(js_err(format!("unknown export format `{other}`; use `urscript` or `ros-json`"))),
        }
    }
}

// ----------------------------------------------------------------------------------- transfer

use crate::gmr::TrajectoryJson;
use crate::transfer::case2::junction_time;
use crate::transfer::{transfer_with, InteractiveTransfer, Method, Task as TransferTask, TransferResult};

/// Junction times τ_k (Eq. 11) of each adjacent pair of `model`'s components, K − 1 values in
/// time order (the core's fallback time where no root lies between the two means).
#[wasm_bindgen(js_name = appJunctionTimes)]
pub fn app_junction_times(model: &ModelHandle) -> Vec<f64> {
    let k = model.model.gmm.n_components();
    let mut beta = vec![0.0; k];
    (0..k.saturating_sub(1)).map(|j| junction_time(&model.model.gmm, &model.gmr, j, &mut beta).unwrap_or_else(|t| t)).collect()
}

fn task_from(value: JsValue) -> Result<TransferTask, JsError> {
    serde_wasm_bindgen::from_value(value).map_err(|e| js_err(format!("transfer task: {e}")))
}

/// The interactive transfer: set target via-points one by one, read the trajectory per frame.
#[wasm_bindgen(js_name = AppTransferSession)]
#[derive(Debug)]
pub struct AppTransferSession {
    inner: InteractiveTransfer,
    time_range: (f64, f64),
    alignment: AlignParams,
    out: Vec<f64>,
}

#[derive(Serialize)]
struct ResultOut {
    trajectory: ReproOut,
    beta: Vec<f64>,
    junction_times: Vec<f64>,
    pseudo_via: crate::transfer::TimedPoints,
    knowledge: Vec<crate::transfer::Knowledge>,
    metrics: crate::transfer::metrics::Metrics,
    warnings: Vec<WarningText>,
}

#[derive(Serialize)]
struct ReproOut {
    t: Vec<f64>,
    x: Vec<f64>,
    covariance: Vec<f64>,
}

#[derive(Serialize)]
struct WarningText {
    message: String,
}

fn repro_out(r: &crate::gmr::Reproduction) -> ReproOut {
    ReproOut { t: r.t.clone(), x: row_major(&r.mean), covariance: r.covariance.iter().flat_map(row_major).collect() }
}

fn warnings_out(r: &TransferResult) -> Vec<WarningText> {
    r.warnings.iter().map(|w| WarningText { message: w.message() }).collect()
}

#[wasm_bindgen(js_class = AppTransferSession)]
impl AppTransferSession {
    /// `task`: the transfer task object (`{method, samples, source_via, source_via_times?,
    /// target_via}`, as `mkt transfer`'s task.json).
    #[wasm_bindgen(constructor)]
    pub fn new(model: &ModelHandle, task: JsValue) -> Result<AppTransferSession, JsError> {
        let task = task_from(task)?;
        let inner = InteractiveTransfer::new(&model.model, &task).map_err(js_err)?;
        let out = vec![0.0; inner.n_samples() * inner.dim()];
        Ok(Self { inner, time_range: model.model.time_range, alignment: model.model.alignment, out })
    }

    /// Times of the real via-points.
    #[wasm_bindgen(js_name = viaTimes)]
    pub fn via_times(&self) -> Vec<f64> {
        self.inner.via_times().to_vec()
    }

    /// The output time grid (n).
    pub fn times(&self) -> Vec<f64> {
        self.inner.times().to_vec()
    }

    /// Moves target via-point `index` to `position` (D values).
    #[wasm_bindgen(js_name = setTarget)]
    pub fn set_target(&mut self, index: usize, position: &[f64]) -> Result<(), JsError> {
        self.inner.set_target(index, position).map_err(js_err)
    }

    /// The target GMR mean on the grid, n × D row-major (the per-frame read).
    pub fn trajectory(&mut self) -> Result<Float64Array, JsError> {
        self.inner.trajectory_into(&mut self.out).map_err(js_err)?;
        Ok(Float64Array::from(self.out.as_slice()))
    }

    /// Everything for the panels: trajectory with covariance, β (n × K), junction times,
    /// pseudo via-points, knowledge, metrics, warnings.
    pub fn result(&self) -> Result<JsValue, JsError> {
        let r = self.inner.result().map_err(js_err)?;
        let gmr = Gmr::new(&r.target);
        let k = r.target.n_components();
        let mut beta = vec![0.0; k];
        let junction_times = (0..k.saturating_sub(1)).map(|j| junction_time(&r.target, &gmr, j, &mut beta).unwrap_or_else(|t| t)).collect();
        let out = ResultOut {
            trajectory: repro_out(&r.target_trajectory),
            beta: row_major(&r.target_trajectory.beta),
            junction_times,
            pseudo_via: r.target_pseudo_via.clone(),
            knowledge: r.knowledge.clone(),
            metrics: r.metrics,
            warnings: warnings_out(&r),
        };
        serde_wasm_bindgen::to_value(&out).map_err(js_err)
    }

    /// The target model as model JSON.
    #[wasm_bindgen(js_name = modelJson)]
    pub fn model_json(&self) -> Result<String, JsError> {
        let r = self.inner.result().map_err(js_err)?;
        Ok(Model { gmm: r.target, time_range: self.time_range, alignment: self.alignment, fit: None }.to_json())
    }
}

#[derive(Serialize)]
struct CompareRow {
    method: &'static str,
    trajectory: ReproOut,
    metrics: crate::transfer::metrics::Metrics,
    warnings: Vec<WarningText>,
}

/// Every method on the same task: `[{method, trajectory: {t, x, covariance}, metrics, warnings}]`
/// (`metrics.time_ms` measured here, around each core call).
#[wasm_bindgen(js_name = appCompareMethods)]
pub fn app_compare_methods(model: &ModelHandle, task: JsValue) -> Result<JsValue, JsError> {
    let task = task_from(task)?;
    let mut rows = Vec::with_capacity(Method::ALL.len());
    for method in Method::ALL {
        let start = js_sys::Date::now();
        let r = transfer_with(&model.model, &task, method).map_err(js_err)?;
        let mut metrics = r.metrics;
        metrics.time_ms = js_sys::Date::now() - start;
        rows.push(CompareRow { method: method.name(), trajectory: repro_out(&r.target_trajectory), metrics, warnings: warnings_out(&r) });
    }
    serde_wasm_bindgen::to_value(&rows).map_err(js_err)
}

fn trajectory_json(t: &[f64], x: &[f64], dim: usize, covariance: Option<Vec<f64>>) -> Result<TrajectoryJson, JsError> {
    if dim == 0 || x.len() != t.len() * dim {
        return Err(js_err(format!("trajectory: {} positions do not match {} times × {dim} axes", x.len(), t.len())));
    }
    let covariance = covariance.map(|c| c.chunks(dim * dim).map(|m| m.chunks(dim).map(<[f64]>::to_vec).collect()).collect());
    Ok(TrajectoryJson { t: t.to_vec(), x: x.chunks(dim).map(<[f64]>::to_vec).collect(), covariance, beta: None })
}

/// A trajectory as the core's trajectory JSON (`{t, x, covariance?}`).
#[wasm_bindgen(js_name = appTrajectoryJson)]
pub fn app_trajectory_json(t: &[f64], x: &[f64], dim: usize, covariance: Option<Vec<f64>>) -> Result<String, JsError> {
    serde_json::to_string_pretty(&trajectory_json(t, x, dim, covariance)?).map_err(js_err)
}

/// A trajectory as CSV, header `t,x,y[,z]`, one row per sample.
#[wasm_bindgen(js_name = appTrajectoryCsv)]
pub fn app_trajectory_csv(t: &[f64], x: &[f64], dim: usize) -> Result<String, JsError> {
    let traj = trajectory_json(t, x, dim, None)?;
    let mut w = csv::Writer::from_writer(Vec::new());
    let header: Vec<&str> = std::iter::once("t").chain(["x", "y", "z"].into_iter().take(dim)).collect();
    w.write_record(&header).map_err(js_err)?;
    for (ti, xi) in traj.t.iter().zip(&traj.x) {
        w.write_record(std::iter::once(ti).chain(xi).map(|v| v.to_string())).map_err(js_err)?;
    }
    String::from_utf8(w.into_inner().map_err(js_err)?).map_err(js_err)
}
