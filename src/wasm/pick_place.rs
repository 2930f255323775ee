//! The pick-and-place scene from JS (start module): [`pick_place_scene`] (the core's
//! [`crate::kinematics::pick_place::pick_place_scene`]: the demos moved into the workspace,
//! K = 6, the offered picks and places), [`fit_demos_to_workspace`], and step 1 of the
//! package's `planPickPlace` / `planPickPlacePartial`, the transfer ([`pick_place_transfer`]);
//! step 2, the joint path, is [`super::path::plan_pick_place_path`] in the robot module, so
//! that the start module holds no path planner. The two steps are the core's
//! [`crate::kinematics::pick_place::transfer_pick_place`] and
//! [`crate::kinematics::pick_place::pick_place_path_options`], as in
//! [`crate::kinematics::pick_place::plan_pick_place`].

use serde::Serialize;
use wasm_bindgen::prelude::*;

use super::demos::DemoSetHandle;
use super::{to_js, JsError, TrajectoryJs};

/// A 3D demonstration set moved by one translation (no scaling, times unchanged) into the
/// comfortable box of UR5.md §9.2 (horizontal radius 0.30–0.65 m from the base axis, height
/// 0–0.30 m), for a pick-and-place model fitted in the base frame; then plan its paths with
/// `taskPose: "as-is"`. The same translation as `mkt ur5 path --task-pose fit`, applied to every
/// demo. Throws when the set is not 3D.
#[wasm_bindgen(js_name = fitDemosToWorkspace)]
pub fn fit_demos_to_workspace(demos: &DemoSetHandle) -> Result<DemoSetHandle, JsError> {
    let (set, _shift) = crate::kinematics::fit_demos_to_workspace(&demos.set)?;
    Ok(DemoSetHandle { set })
}

/// The pick-and-place scene of a 3D demonstration set (JS class `PickPlaceScene`): the core's
/// [`crate::kinematics::pick_place::pick_place_scene`] (the demos moved into the workspace,
/// K = 6, the offered picks and places). Plan it with the package's `planPickPlace`. Call `.free()` when
/// done.
#[wasm_bindgen(js_name = PickPlaceScene)]
#[derive(Debug)]
pub struct PickPlaceSceneHandle {
    scene: crate::kinematics::pick_place::PickPlaceScene,
}

#[derive(Serialize)]
#[serde(rename_all = "camelCase")]
struct PickPlaceSceneJs<'a> {
    shift: [f64; 3],
    start: [f64; 3],
    end: [f64; 3],
    picks: &'a [[f64; 3]],
    places: &'a [[f64; 3]],
    k: usize,
    time_range: [f64; 2],
}

/// Builds the pick-and-place scene of a 3D demonstration set, as the core, the CLI's matrix
/// test and the app do it. Throws when the set is not 3D or cannot be fitted.
#[wasm_bindgen(js_name = pickPlaceScene)]
pub fn pick_place_scene(demos: &DemoSetHandle) -> Result<PickPlaceSceneHandle, JsError> {
    let scene = crate::kinematics::pick_place::pick_place_scene(&demos.set)?;
    Ok(PickPlaceSceneHandle { scene })
}

#[wasm_bindgen(js_class = PickPlaceScene)]
impl PickPlaceSceneHandle {
    /// The scene as a plain object: the translation applied (`shift`), the source pick and
    /// place (`start`, `end`), the offered `picks` and `places` (m), `k` and the model's
    /// `timeRange`.
    #[wasm_bindgen(js_name = toJSON, unchecked_return_type = "PickPlaceSceneData")]
    pub fn to_json(&self) -> Result<JsValue, JsError> {
        let s = &self.scene;
        to_js(&PickPlaceSceneJs {
            shift: s.shift,
            start: s.start,
            end: s.end,
            picks: &s.picks,
            places: &s.places,
            k: s.model.gmm.n_components(),
            time_range: [s.model.time_range.0, s.model.time_range.1],
        })
    }

    /// The demonstrations, moved into the workspace: a copy in a handle of its own, made on the
    /// first read and returned again until it is freed.
    #[wasm_bindgen(getter)]
    pub fn demos(&self) -> DemoSetHandle {
        DemoSetHandle { set: self.scene.demos.clone() }
    }

    /// The fitted model: a copy in a handle of its own, made on the first read and returned again
    /// until it is freed.
    #[wasm_bindgen(getter)]
    pub fn model(&self) -> super::model::ModelHandle {
        super::model::ModelHandle::new(self.scene.model.clone())
    }
}

/// Step 1 of the package's `planPickPlace` / `planPickPlacePartial` (`what`, for error
/// messages): transfers the scene's motion to `pick` → `place` (m, `[x, y, z]` each) with
/// `method` (default `"auto"`, exact via-points) and returns the path the robot carries
/// (`{t, mean, n, dim, carryWarnings}`: the core's
/// [`crate::kinematics::pick_place::carry_source_of`]), which the robot module's
/// `_planPickPlacePath` plans.
/// Throws on bad arguments (a `pick` or `place` below the table: code `"invalid_options"`) and
/// a failed transfer (the transfer's own code, as `new Transfer` gives it).
#[wasm_bindgen(js_name = _pickPlaceTransfer)]
pub fn pick_place_transfer(
    what: &str,
    scene: &PickPlaceSceneHandle,
    pick: &[f64],
    place: &[f64],
    method: Option<MethodJs>,
) -> Result<TrajectoryJs, JsError> {
    let (pick, place) = (super::point3(what, "pick", pick)?, super::point3(what, "place", place)?);
    let method: crate::transfer::Method = match method.map(JsValue::from) {
        None => crate::transfer::Method::default(),
        Some(m) if m.is_undefined() || m.is_null() => crate::transfer::Method::default(),
        Some(m) => serde_wasm_bindgen::from_value(m.clone()).map_err(|_| {
            JsError::with_code(
                "invalid_options",
                format!(
                    "{what}: unknown method {}; the methods are {}",
                    m.as_string().map_or_else(|| "(not a string)".to_owned(), |m| format!("`{m}`")),
                    crate::transfer::Method::every().map(crate::transfer::Method::name).collect::<Vec<_>>().join(", ")
                ),
            )
        })?,
    };
    let outcome = crate::kinematics::pick_place::transfer_pick_place(&scene.scene, method, pick, place)?;
    // What the robot carries (the core's `carry_source_of`, as `plan_pick_place` plans it):
    // `{t, mean, n, dim, carryWarnings}`.
    let (rows, notes) = crate::kinematics::pick_place::carry_source_of(&outcome, pick, place);
    let mean: Vec<f64> = rows.concat();
    let obj = js_sys::Object::new();
    let warnings = js_sys::Array::new();
    for w in notes {
        warnings.push(&JsValue::from(w.message));
    }
    let put = |k: &str, v: &JsValue| js_sys::Reflect::set(&obj, &k.into(), v).map(drop);
    put("t", &js_sys::Float64Array::from(outcome.times()).into())
        .and_then(|_| put("mean", &js_sys::Float64Array::from(&mean[..]).into()))
        .and_then(|_| put("n", &JsValue::from(rows.len() as u32)))
        .and_then(|_| put("dim", &JsValue::from(3u32)))
        .and_then(|_| put("carryWarnings", &warnings.into()))
        .map_err(|_| super::js_error("could not build the carried trajectory"))?;
    Ok(JsValue::from(obj).into())
}

#[wasm_bindgen]
extern "C" {
    /// `Method` in the `.d.ts`.
    #[wasm_bindgen(typescript_type = "Method")]
    pub type MethodJs;
}

#[wasm_bindgen(typescript_custom_section)]
const PICK_PLACE_TYPES: &'static str = r#"
/** The plain form of a {@link PickPlaceScene}. */
export interface PickPlaceSceneData {
  /** The translation that moved the demos into the workspace (m). */
  shift: [number, number, number];
  /** The reproduction's first point: the source pick (m). */
  start: [number, number, number];
  /** The reproduction's last point: the source place (m). */
  end: [number, number, number];
  /** The offered pick locations P1–P3 (m). */
  picks: [number, number, number][];
  /** The offered place locations L1–L3 (m). */
  places: [number, number, number][];
  /** Components of the model. */
  k: number;
  /** The model's time range `[t0, t1]`. */
  timeRange: [number, number];
}
"#;
