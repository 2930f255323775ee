//! Continuity while dragging (issue 23, item 1): one target via-point moved along a straight
//! line over 0.6 × size in 200 steps, the target trajectory read after every step
//! (`mkt_gmm::eval::drag`). For `auto` the largest move of the trajectory between two
//! consecutive steps must stay within 5 × the cursor's step, or within the global affine map's
//! figure on the same drag where that is larger. An interactive session dragged to a state
//! gives the same result as a fresh transfer there.
//!
//! The normal suite runs a seeded subset (letters W, C, G, S-like Z, the 3D pick-box; two
//! directions) and the drags of the full sweep that failed before the continuity fixes of
//! docs/continuity.md ([`REGRESSIONS`]). `MKT_LONG_SWEEPS=1` runs every shipped letter and 3D set, six directions (and
//! the vertical in 3D), every via-point of the Case-1, Case-2 and mixed tasks, and prints the
//! worst jump per method (the figures of docs/continuity.md).

mod common;

use common::*;
use mkt_gmm::eval::drag::{directions, drag, sweep_task, Drag, TaskKind, DRAG_LENGTH, DRAG_STEPS};
use mkt_gmm::model::Model;
use mkt_gmm::transfer::{transfer, InteractiveTransfer, Method};

/// The methods swept: name, method, `exact`.
const METHODS: [(&str, Method, Option<bool>); 5] = [
    ("auto", Method::Auto, None),
    ("mkt-similarity", Method::MktSimilarity, None),
    ("mkt (exact)", Method::Mkt, None),
    ("mkt (paper)", Method::Mkt, Some(false)),
    ("affine", Method::Affine, None),
];

/// `v ≤ bound`, false for NaN.
fn within(v: f64, bound: f64) -> bool {
    v <= bound
}

fn long() -> bool {
    std::env::var("MKT_LONG_SWEEPS").is_ok_and(|v| v == "1")
}

fn sets() -> Vec<String> {
    if long() {
        let mut out = Vec::new();
        for sub in ["letters", "pick-place"] {
            let mut these: Vec<String> = std::fs::read_dir(root().join("data").join(sub))
                .unwrap()
                .filter_map(|e| e.ok())
                .map(|e| format!("data/{sub}/{}", e.file_name().to_string_lossy()))
                .filter(|p| p.ends_with(".json"))
                .collect();
            these.sort();
            out.extend(these);
        }
        out
    } else {
        ["data/letters/W.json", "data/letters/C.json", "data/letters/G.json", "data/letters/Z.json", "data/pick-place/3D-pick-box.json"]
            .map(String::from)
            .to_vec()
    }
}

/// Drags of the full sweep (set, task, via-point, direction of six) that jumped beyond both
/// 5 × the step and affine's figure before the fixes of docs/continuity.md, with auto's jump
/// then (main at 1cbcea4, or an intermediate state of this branch where noted).
const REGRESSIONS: [(&str, TaskKind, usize, usize); 11] = [
    ("data/letters/Q.json", TaskKind::Case2, 1, 2), // 111.3: diagonal ↔ similarity, no alignment
    ("data/letters/D.json", TaskKind::Case2, 0, 0), // 31.0: a short source span
    ("data/letters/D.json", TaskKind::Mixed, 0, 0), // 42.2: the mirror of three via-points
    ("data/letters/G.json", TaskKind::Mixed, 1, 5), // 15.7: the mirror
    ("data/pick-place/3D-pick-box.json", TaskKind::Mixed, 2, 5), // 8.1: the mirror, in 3D
    ("data/letters/W.json", TaskKind::Case1, 3, 3), // 14.6: a linear blend of turned factors
    ("data/letters/A.json", TaskKind::Case1, 0, 0), // 7.7: the same
    ("data/letters/C.json", TaskKind::Case2, 0, 4), // 8.9: the low-side scale guard, two via-points
    ("data/letters/O.json", TaskKind::Mixed, 2, 4), // 16.4: the shape-optimal band's fade
    ("data/letters/O.json", TaskKind::Mixed, 0, 3), // 15.2 (66 on an intermediate state): the low-side guard
    ("data/letters/Q.json", TaskKind::Mixed, 2, 2), // 5.6 (6.7 on an intermediate state): the band's fade
];

/// One drag's jumps for every method: `[auto, similarity, mkt exact, mkt paper, affine]`.
struct Row {
    label: String,
    jumps: [f64; 5],
}

/// One drag's row: every method's jump.
fn row(model: &Model, kind: TaskKind, via: usize, dir: &[f64], label: String) -> Row {
    let mut jumps = [f64::NAN; 5];
    for (mi, (_, method, exact)) in METHODS.iter().enumerate() {
        let task = sweep_task(model, kind, *method, *exact, 200).unwrap();
        let spec = Drag { via, direction: dir.to_vec(), length: DRAG_LENGTH, steps: DRAG_STEPS };
        jumps[mi] = drag(model, &task, &spec, 0).map(|f| f.jump).unwrap_or(f64::INFINITY);
    }
    Row { label, jumps }
}

fn sweep() -> Vec<Row> {
    let mut rows = Vec::new();
    if !long() {
        for (set, kind, via, di) in REGRESSIONS {
            let model: Model = fit(set, 4);
            let dir = &directions(model.dim(), 6)[di];
            rows.push(row(&model, kind, via, dir, format!("{set} {} via {via} direction {di} (of 6)", kind.name())));
        }
    }
    for set in sets() {
        let model: Model = fit(&set, 4);
        let d = model.dim();
        let dirs = if long() { directions(d, 6) } else { directions(d, 2) };
        for kind in TaskKind::ALL {
            let Some(base) = sweep_task(&model, kind, Method::Auto, None, 200) else { continue };
            let vias: Vec<usize> = if long() { (0..base.source_via.len()).collect() } else { vec![0, base.source_via.len() - 1] };
            for &via in &vias {
                for (di, dir) in dirs.iter().enumerate() {
                    rows.push(row(&model, kind, via, dir, format!("{set} {} via {via} direction {di}", kind.name())));
                }
            }
        }
    }
    rows
}

#[test]
fn auto_moves_at_most_five_steps_per_step_while_a_via_point_is_dragged() {
    let rows = sweep();
    let mut worst = [0.0f64; 5];
    let mut failures = Vec::new();
    for r in &rows {
        for (w, j) in worst.iter_mut().zip(&r.jumps) {
            *w = w.max(*j);
        }
        let bound = 5.0f64.max(r.jumps[4]);
        if r.jumps[0] > 5.0 && within(r.jumps[0], bound) {
            eprintln!("  within affine's figure: {}: auto {:.2} (affine {:.2})", r.label, r.jumps[0], r.jumps[4]);
        }
        if !within(r.jumps[0], bound) {
            failures.push(format!("{}: auto {:.1} (affine {:.1})", r.label, r.jumps[0], r.jumps[4]));
        }
    }
    eprintln!("{} drags; worst jump per method (in cursor steps):", rows.len());
    for (i, (name, _, _)) in METHODS.iter().enumerate() {
        let over = rows.iter().filter(|r| r.jumps[i] > 5.0).count();
        eprintln!("  {name}: worst {:.2}, drags over 5: {over}", worst[i]);
    }
    assert!(
        failures.is_empty(),
        "{} of {} drags jump more than 5 × the step under auto:\n{}",
        failures.len(),
        rows.len(),
        failures.join("\n")
    );
}

#[test]
fn an_interactive_drag_ends_where_a_fresh_transfer_does() {
    // Every method, a Case-2 and a Case-1 task, dragged over 40 steps; at every 10th step the
    // session's trajectory and mixture equal a fresh transfer's at the same targets.
    for set in ["data/letters/W.json", "data/letters/G.json"] {
        let model = fit(set, 4);
        let (_, size) = extent(&reproduction(&model, 200));
        for kind in [TaskKind::Case1, TaskKind::Case2] {
            for (name, method, exact) in METHODS {
                let mut task = sweep_task(&model, kind, method, exact, 200).unwrap();
                let mut session = InteractiveTransfer::new(&model, &task).unwrap();
                let last = task.source_via.len() - 1;
                let mut out = vec![0.0; 200 * model.dim()];
                for i in 1..=40 {
                    let mut p = task.target_via[last].clone();
                    p[0] += 0.01 * size;
                    p[1] -= 0.007 * size;
                    task.target_via[last] = p.clone();
                    session.set_target(last, &p).unwrap();
                    if i % 10 == 0 {
                        session.trajectory_into(&mut out).unwrap();
                        let fresh = transfer(&model, &task).unwrap();
                        let mean = &fresh.target_trajectory.mean;
                        for (s, row) in out.chunks_exact(model.dim()).enumerate() {
                            for a in 0..model.dim() {
                                assert!(
                                    (row[a] - mean[(s, a)]).abs() <= 1e-9 * size,
                                    "{set} {} {name}, step {i}, sample {s}: {} vs {}",
                                    kind.name(),
                                    row[a],
                                    mean[(s, a)]
                                );
                            }
                        }
                        let kept = session.result().unwrap();
                        assert_eq!(kept.target.priors(), fresh.target.priors(), "{set} {name}");
                    }
                }
            }
        }
    }
}
