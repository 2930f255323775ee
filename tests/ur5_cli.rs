//! `mkt ur5 fk|ik|path` run as the built binary: outputs, exit codes 0/2, and no partial
//! output file (nor sidecar) when the command fails.
// The CLI is native only: nothing to run under wasm32 (`wasm-pack test`).
#![cfg(not(target_arch = "wasm32"))]

use std::path::Path;
use std::process::{Command, Output};

fn mkt(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_mkt")).args(args).output().expect("run mkt")
}

fn stdout_json(out: &Output) -> serde_json::Value {
    assert!(out.status.success(), "exit {:?}: {}", out.status.code(), String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&out.stdout).expect("JSON on stdout")
}

fn fixture_vector(id: &str) -> serde_json::Value {
    let text = std::fs::read_to_string(format!("{}/tests/fixtures/ur5_fk_examples.json", env!("CARGO_MANIFEST_DIR"))).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    v["vectors"].as_array().unwrap().iter().find(|x| x["id"] == id).unwrap().clone()
}

fn csv_of(v: &serde_json::Value) -> String {
    v.as_array().unwrap().iter().map(|x| format!("{:e}", x.as_f64().unwrap())).collect::<Vec<_>>().join(",")
}

#[test]
fn fk_prints_the_row_major_pose_of_the_public_vector() {
    for id in ["ur5-003", "ur5e-004"] {
        let vec = fixture_vector(id);
        let out = mkt(&["ur5", "fk", "--robot", vec["robot"].as_str().unwrap(), "--q", &csv_of(&vec["q"])]);
        let t = &stdout_json(&out)["T"];
        for i in 0..4 {
            for j in 0..4 {
                let (got, want) = (t[i][j].as_f64().unwrap(), vec["T"][i][j].as_f64().unwrap());
                assert!((got - want).abs() <= 1e-9, "{id} T[{i}][{j}]");
            }
        }
    }
}

#[test]
fn ik_prints_every_branch_and_the_generating_one() {
    let vec = fixture_vector("ur5e-003");
    let t = &vec["T"];
    let pose: Vec<String> =
        (0..3).flat_map(|i| (0..4).map(move |j| (i, j))).map(|(i, j)| format!("{:e}", t[i][j].as_f64().unwrap())).collect();
    let out = mkt(&["ur5", "ik", "--robot", "ur5e", "--pose", &pose.join(",")]);
    let sols = stdout_json(&out)["solutions"].as_array().unwrap().clone();
    assert_eq!(sols.len() as u64, vec["ik_solution_count"].as_u64().unwrap());
    let branch = sols.iter().find(|s| s["branch"] == vec["branch"]).expect("listed branch");
    let q: Vec<f64> = branch["q"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
    let want: Vec<f64> = vec["q"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
    assert!(q.iter().zip(&want).all(|(a, b)| {
        let d = (a - b) / std::f64::consts::TAU;
        (d - d.round()).abs() < 1e-9
    }));
}

#[test]
fn bad_fk_and_ik_input_exits_2_with_a_reason() {
    let cases: [(&[&str], &str); 4] = [
        (&["ur5", "fk", "--q", "1,2,3"], "expected 6"),
        (&["ur5", "fk", "--robot", "ur10", "--q", "0,0,0,0,0,0"], "unknown robot"),
        (&["ur5", "ik", "--pose", "1,0,0,0.4,0,2,0,0,0,0,1,0.3"], "rotation"),
        (&["ur5", "ik", "--pose", "1,0,0,0.4,0,1,0,0,0,0,1,nan"], "finite"),
    ];
    for (args, needle) in cases {
        let out = mkt(args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        assert!(out.stdout.is_empty());
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(needle), "{args:?}: {err}");
    }
}

/// A trajectory file of the built-in letter W (demo 0), bare or wrapped as a transfer result.
fn write_w(dir: &Path, wrapped: bool) -> String {
    let text = std::fs::read_to_string(format!("{}/data/letters/W.json", env!("CARGO_MANIFEST_DIR"))).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let traj = serde_json::json!({"t": v["demos"][0]["t"], "x": v["demos"][0]["x"]});
    let body = if wrapped { serde_json::json!({"method": "mkt", "target": {"trajectory": traj}}) } else { traj };
    let file = dir.join(if wrapped { "transfer.json" } else { "reproduce.json" });
    std::fs::write(&file, body.to_string()).unwrap();
    file.display().to_string()
}

#[test]
fn path_writes_urscript_and_ros_from_reproduce_and_transfer_outputs() {
    let dir = tempfile::tempdir().unwrap();
    for wrapped in [false, true] {
        let traj = write_w(dir.path(), wrapped);
        let script = dir.path().join("w.script");
        let out = mkt(&["ur5", "path", "--trajectory", &traj, "--task", "writing", "--out", script.to_str().unwrap()]);
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        let text = std::fs::read_to_string(&script).unwrap();
        assert!(text.starts_with("def mktgmm_path():\n") && text.ends_with("end\n"));
        assert!(text.lines().filter(|l| l.trim_start().starts_with("servoj(")).count() > 100);
        assert!(String::from_utf8_lossy(&out.stderr).contains("branch 2"));
        let ros = mkt(&["ur5", "path", "--trajectory", &traj, "--task", "writing", "--robot", "ur5e", "--format", "ros-json"]);
        let msg = stdout_json(&ros);
        assert_eq!(msg["joint_names"][0], "shoulder_pan_joint");
        assert!(msg["points"].as_array().unwrap().len() > 100);
    }
}

#[test]
fn csv_gets_a_sidecar_and_the_golden_command_reproduces_the_golden_files() {
    let dir = tempfile::tempdir().unwrap();
    let stroke = dir.path().join("stroke.json");
    std::fs::write(&stroke, r#"{"t":[0,1,2,3],"x":[[0,0],[0.005,0],[0.010,0],[0.015,0]]}"#).unwrap();
    let golden = format!("{}/tests/golden", env!("CARGO_MANIFEST_DIR"));
    let generator = concat!("mkt-gmm ", env!("CARGO_PKG_VERSION"));
    // The servoj stream is asked for (a stream over 2 000 lines would be decimated by default;
    // this one has 267 lines either way), and the decimated program (the default of longer
    // streams) has a golden file of its own.
    for (format, name, extra) in [
        ("urscript", "ur5e_stroke.script", &["--servoj"][..]),
        ("urscript", "ur5e_stroke_decimated.script", &["--tolerance", "0.5"]),
        ("urscript-cartesian", "ur5e_stroke_cartesian.script", &[]),
        ("ros-json", "ur5e_stroke.ros2.json", &[]),
        ("ros-yaml", "ur5e_stroke.ros2.yaml", &[]),
        ("csv", "ur5e_stroke.csv", &[]),
        ("csv-rtde", "ur5e_stroke.rtde.csv", &[]),
    ] {
        let out_file = dir.path().join(name);
        let mut args = vec![
            "ur5",
            "path",
            "--trajectory",
            stroke.to_str().unwrap(),
            "--task",
            "writing",
            "--robot",
            "ur5e",
            "--rate",
            "125",
            "--scale",
            "1",
            "--approach-speed",
            "0.05",
            "--format",
            format,
            "--out",
            out_file.to_str().unwrap(),
        ];
        args.extend(extra);
        let out = mkt(&args);
        assert!(out.status.success(), "{format}: {}", String::from_utf8_lossy(&out.stderr));
        let strip = |s: String| s.replace(generator, "mkt-gmm VERSION");
        let want = strip(std::fs::read_to_string(format!("{golden}/{name}")).unwrap());
        assert!(
            strip(std::fs::read_to_string(&out_file).unwrap()) == want,
            "{name}: the README command does not reproduce the golden file"
        );
        let sidecar = dir.path().join(format!("{name}.meta.json"));
        assert_eq!(sidecar.exists(), format.starts_with("csv"), "{format}: sidecar");
        if format == "csv" {
            let want = strip(std::fs::read_to_string(format!("{golden}/ur5e_stroke.csv.meta.json")).unwrap());
            assert!(strip(std::fs::read_to_string(&sidecar).unwrap()) == want, "sidecar differs from the golden one");
        }
    }
}

#[test]
fn warnings_name_the_flags_that_set_the_options() {
    let dir = tempfile::tempdir().unwrap();
    let traj = write_w(dir.path(), false);
    let out_file = dir.path().join("w.script");
    let out = mkt(&[
        "ur5",
        "path",
        "--trajectory",
        &traj,
        "--task",
        "writing",
        "--payload",
        "0.5",
        "--format",
        "urscript",
        "--out",
        out_file.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    assert!(err.contains("warning: `--gripper` and `--payload` act at the grasp and the release"), "{err}");
    assert!(err.contains("with `--tool-payload`"), "{err}");
    // Only the joint-path messages are rewritten: a file's own field named like an option is not.
    let demos = dir.path().join("speed.json");
    std::fs::write(&demos, r#"{"demos": [{"x": [[0, 0], [1, 1], [2, 0]], "speed": 1}]}"#).unwrap();
    let out = mkt(&["fit", "--demos", demos.to_str().unwrap(), "--k", "1", "--out", dir.path().join("m.json").to_str().unwrap()]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("unknown field `speed`"), "{err}");
}

#[test]
fn failures_exit_2_and_leave_no_output_file() {
    let dir = tempfile::tempdir().unwrap();
    let traj = write_w(dir.path(), false);
    let out_file = dir.path().join("out.csv");
    let out_s = out_file.to_str().unwrap();
    let cases: [(Vec<&str>, &str); 14] = [
        (vec!["--task", "writing", "--plane=-0.85,-0.10,0,0,0,0"], "cannot be reached"),
        (vec!["--task", "pick-place"], "3D positions"),
        (vec!["--task", "writing", "--amax", "8"], "set `--force` to allow it"),
        (vec!["--task", "writing", "--rate", "1000"], "controller rate"),
        (vec!["--task", "writing", "--servo-gain", "5000", "--format", "urscript"], "invalid parameter `--servo-gain`"),
        (vec!["--task", "writing", "--rate", "1"], "use a rate of at least"),
        (vec!["--task", "writing", "--ros-rate", "0.001", "--format", "ros-json"], "use at least"),
        (vec!["--task", "writing", "--ros-start", "0", "--format", "ros-yaml"], "the joint move from the start configuration"),
        (vec!["--task", "writing", "--program-name", "end", "--format", "urscript"], "reserved URScript word"),
        (vec!["--task", "writing", "--payload", "-0.5", "--format", "urscript"], "invalid parameter `--payload`"),
        (vec!["--task", "writing", "--payload", "nan", "--format", "urscript-cartesian"], "invalid parameter `--payload`"),
        (vec!["--task", "writing", "--gripper", "vacuum:1", "--format", "urscript"], "digital-out:N"),
        (vec!["--task", "writing", "--waypoints", "1", "--format", "urscript"], "needs at least"),
        (vec!["--task", "writing", "--tolerance", "0", "--format", "urscript"], "use 0.01 to 100 mm"),
    ];
    for (extra, needle) in cases {
        let mut args = vec!["ur5", "path", "--trajectory", &traj, "--out", out_s];
        if !extra.contains(&"--format") {
            args.extend(["--format", "csv"]);
        }
        args.extend(extra.iter().copied());
        let out = mkt(&args);
        assert_eq!(out.status.code(), Some(2), "{extra:?}: {}", String::from_utf8_lossy(&out.stderr));
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(needle), "{extra:?}: {err}");
        assert!(!out_file.exists() && !dir.path().join("out.csv.meta.json").exists(), "{extra:?}: partial output left");
        assert!(std::fs::read_dir(dir.path()).unwrap().count() == 1, "no temporary file left");
    }
    // The unreachable error names sample times.
    let out = mkt(&["ur5", "path", "--trajectory", &traj, "--task", "writing", "--plane=-0.85,-0.10,0,0,0,0"]);
    assert!(String::from_utf8_lossy(&out.stderr).contains("t = "));
    // A file that is no trajectory.
    let junk = dir.path().join("junk.json");
    std::fs::write(&junk, r#"{"hello": 1}"#).unwrap();
    let out = mkt(&["ur5", "path", "--trajectory", junk.to_str().unwrap(), "--task", "writing"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("target.trajectory"));
}

#[cfg(unix)]
#[test]
fn every_output_file_is_readable_by_all() {
    use std::os::unix::fs::PermissionsExt;
    let dir = tempfile::tempdir().unwrap();
    let traj = write_w(dir.path(), false);
    let mode = |p: &Path| std::fs::metadata(p).unwrap().permissions().mode() & 0o777;
    for format in ["urscript", "urscript-cartesian", "ros-json", "ros-yaml", "csv", "csv-rtde"] {
        let out_file = dir.path().join(format!("out.{format}"));
        let out =
            mkt(&["ur5", "path", "--trajectory", &traj, "--task", "writing", "--format", format, "--out", out_file.to_str().unwrap()]);
        assert!(out.status.success(), "{format}: {}", String::from_utf8_lossy(&out.stderr));
        assert_eq!(mode(&out_file), 0o644, "{format}");
        if format.starts_with("csv") {
            assert_eq!(mode(&dir.path().join(format!("out.{format}.meta.json"))), 0o644, "{format} sidecar");
        }
    }
    // The other subcommands' outputs go through the same writer.
    let model = dir.path().join("model.json");
    let letters = format!("{}/data/letters/W.json", env!("CARGO_MANIFEST_DIR"));
    let out = mkt(&["fit", "--demos", &letters, "--k", "3", "--out", model.to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert_eq!(mode(&model), 0o644, "fit");
}

#[test]
fn long_urscript_programs_warn_and_decimation_writes_a_short_blended_program() {
    let dir = tempfile::tempdir().unwrap();
    let traj = dir.path().join("arc.json");
    let (t, x): (Vec<f64>, Vec<[f64; 3]>) = (0..100)
        .map(|i| {
            let s = i as f64 / 99.0;
            (2.0 * s, [-0.5 + 0.1 * s, -0.3 + 0.6 * s, 0.4 + 0.15 * (std::f64::consts::PI * s).sin()])
        })
        .unzip();
    std::fs::write(&traj, serde_json::json!({"t": t, "x": x}).to_string()).unwrap();
    let traj = traj.to_str().unwrap();
    let base = ["ur5", "path", "--trajectory", traj, "--task", "pick-place", "--robot", "ur5e", "--format", "urscript"];
    // The servoj stream (asked for: the default past 2 000 lines is the decimated program).
    let out = mkt(&[&base[..], &["--servoj"]].concat());
    assert!(out.status.success());
    assert!(String::from_utf8_lossy(&out.stdout).lines().count() > 2000);
    assert!(
        String::from_utf8_lossy(&out.stderr).contains("over 2000; controllers are reported to refuse"),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let mut args = base.to_vec();
    args.extend(["--tolerance", "0.5", "--gripper", "digital-out:0", "--payload", "0.3", "--tool-payload", "1.0"]);
    let out = mkt(&args);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let script = String::from_utf8_lossy(&out.stdout);
    assert!(script.lines().count() < 200 && !String::from_utf8_lossy(&out.stderr).contains("over 2000"));
    assert!(
        script.contains("set_standard_digital_out(0, True)")
            && script.contains("set_target_payload(1.3, [0, 0, 0])")
            && script.contains("set_target_payload(1, [0, 0, 0])")
    );
    assert!(script.lines().filter(|l| l.trim_start().starts_with("movel([")).count() > 3);
}
