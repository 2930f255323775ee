//! IK on arbitrary poses (any 12 floats, as `mkt ur5 ik --pose` takes them) and any free q6:
//! a refusal or up to 8 finite solutions, each of which lands on the pose by FK.
#![no_main]

use libfuzzer_sys::fuzz_target;
use mkt_gmm::kinematics::{fk, ik, Pose, ROBOTS};

fuzz_target!(|input: ([f64; 12], f64, bool)| {
    let (values, q6, ur5e) = input;
    // The CLI and the bindings refuse a non-finite free q6 before calling the core.
    if !q6.is_finite() {
        return;
    }
    let Ok(pose) = Pose::from_row_major_3x4(&values) else { return };
    let robot = &ROBOTS[usize::from(ur5e) % ROBOTS.len()];
    let sols = ik(&robot.dh, &pose, q6);
    assert!(sols.len() <= 8);
    let reach = values[3].abs().max(values[7].abs()).max(values[11].abs());
    for s in sols.iter() {
        assert!(s.q.iter().all(|v| v.is_finite()), "non-finite IK solution {:?} for {values:?}", s.q);
        if reach < 10.0 {
            let back = fk(&robot.dh, &s.q);
            assert!(back.max_abs_diff(&pose) < 1e-4, "IK solution {:?} misses the pose by {}", s.q, back.max_abs_diff(&pose));
        }
    }
});
