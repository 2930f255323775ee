//! UR RTDE recorder files: demonstrations recorded on the robot (hand-guided in freedrive, or
//! run), as 3D TCP positions in the robot's base frame.
//!
//! The format is what UR's RTDE client `record.py` (its `csv_writer.py`) writes: a header
//! line of RTDE field names, vector fields suffixed `_0`…`_5`, separated by single spaces,
//! then one line per sample. Read here:
//!
//! - `timestamp` (s, controller time): the time of each sample, shifted to start at 0;
//! - the position, from `actual_TCP_pose_0..2` (x, y, z in the base frame, metres: the
//!   controller's own TCP, as set in its installation) when the file has them, else from
//!   `actual_q_0..5` (joint angles, rad) by forward kinematics, which needs the robot it was
//!   recorded on and its TCP offset ([`RtdeOptions`]): p = (T_base_flange(q) · T_flange_tcp).t.
//!
//! Other columns are read as numbers but not used (`target_q_*`, `actual_TCP_force_*`, …); the
//! rotation part of the TCP pose neither (the planner sets its own tool orientation). One file is one demonstration;
//! several files are several demonstrations ([`crate::demos::DemoSet::concat`]).
//!
//! Blank lines are skipped; a row with the wrong number of cells, or a cell that is not a
//! number, is an [`ImportError::Csv`] naming the file, the line and the column.

use super::csv::number;
use super::input::{check_size, demos_error, stem, strip_bom, ImportError};
use crate::demos::{DemoSet, RawDemo, MIN_SAMPLES_PER_DEMO};
use crate::kinematics::{fk, Pose, Robot};

/// How to read joint-only RTDE recordings (`actual_q` without `actual_TCP_pose`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RtdeOptions {
    /// The robot the recording was made on; `None` refuses joint-only files (the positions
    /// would depend on a guess).
    pub robot: Option<Robot>,
    /// Flange → TCP offset as a UR pose `[x, y, z, rx, ry, rz]` (m, rad); default
    /// `[0, 0, 0.15, 0, 0, 0]`, the default TCP of the joint-path planner, so that an imported
    /// demonstration and a planned path mean the same point of the tool.
    pub tcp: [f64; 6],
}

impl Default for RtdeOptions {
    fn default() -> Self {
        Self { robot: None, tcp: [0.0, 0.0, 0.15, 0.0, 0.0, 0.0] }
    }
}

/// `true` for text whose first non-blank line is an RTDE recorder header: space-separated
/// field names (letters, digits, `_`), no comma, one of them `timestamp`.
pub(crate) fn is_rtde(bytes: &[u8]) -> bool {
    let text = strip_bom(bytes);
    let Some(line) = text.split(|&b| b == b'\n').find(|l| !l.iter().all(u8::is_ascii_whitespace)) else { return false };
    let line = line.strip_suffix(b"\r").unwrap_or(line);
    !line.contains(&b',')
        && line.iter().all(|&b| b.is_ascii_alphanumeric() || b == b'_' || b == b' ' || b == b'\t')
        && line.split(|b| b.is_ascii_whitespace()).any(|w| w == b"timestamp")
}

/// Reads one demonstration from an RTDE recorder file.
///
/// # Errors
/// [`ImportError::Csv`] naming the line (and column) of a header without `timestamp` or a
/// position, a joint-only file without [`RtdeOptions::robot`], a row of the wrong length or a
/// cell that is not a number, a time that does not increase, too few rows.
pub fn from_rtde(source: &str, bytes: &[u8], options: &RtdeOptions) -> Result<DemoSet, ImportError> {
    check_size(source, bytes)?;
    let fail = |line: usize, reason: String| ImportError::Csv { file: source.to_owned(), line: line as u64, reason };
    let text = std::str::from_utf8(strip_bom(bytes)).map_err(|e| fail(1, format!("not UTF-8 text ({e}); RTDE recordings are ASCII")))?;
    let mut lines = text.lines().enumerate().map(|(i, l)| (i + 1, l)).filter(|(_, l)| !l.trim().is_empty());
    let Some((header_line, header)) = lines.next() else { return Err(ImportError::Empty { file: source.to_owned() }) };
    let names: Vec<&str> = header.split_whitespace().collect();
    let column = |name: &str| names.iter().position(|n| *n == name);
    let group = |prefix: &str, n: usize| (0..n).map(|k| column(&format!("{prefix}_{k}"))).collect::<Option<Vec<usize>>>();
    let time =
        column("timestamp").ok_or_else(|| fail(header_line, "no `timestamp` column; record it (`timestamp` in the recipe)".into()))?;
    enum Source {
        TcpPose(Vec<usize>),
        Joints(Vec<usize>, &'static Robot),
    }
    let position = match (group("actual_TCP_pose", 3), group("actual_q", 6)) {
        (Some(c), _) => Source::TcpPose(c),
        (None, Some(c)) => match options.robot.and_then(|r| crate::kinematics::ROBOTS.iter().find(|k| **k == r)) {
            Some(robot) => Source::Joints(c, robot),
            None => {
                return Err(fail(
                    header_line,
                    "joint angles only (`actual_q_0..5`, no `actual_TCP_pose_0..5`): turning them into TCP positions needs the robot they were recorded on and its TCP offset; name the robot (ur5 or ur5e: `mkt fit --rtde-robot`), or record `actual_TCP_pose`".into(),
                ))
            }
        },
        (None, None) => {
            return Err(fail(
                header_line,
                format!(
                    "no position columns: an RTDE recording needs `actual_TCP_pose_0..5` or `actual_q_0..5` beside `timestamp` (it has {})",
                    names.iter().take(8).map(|n| format!("`{n}`")).collect::<Vec<_>>().join(", ")
                ),
            ))
        }
    };
    let tool = Pose::from_ur_pose(&options.tcp);
    let (mut t, mut x) = (Vec::new(), Vec::new());
    let mut last_line = header_line;
    for (line, row) in lines {
        last_line = line;
        let cells: Vec<&str> = row.split_whitespace().collect();
        if cells.len() != names.len() {
            return Err(fail(
                line,
                format!(
                    "{} cells, but the header has {}; give every row one value per column, separated by spaces",
                    cells.len(),
                    names.len()
                ),
            ));
        }
        // Every cell is a number (a corrupt one anywhere is named, used or not).
        let values = cells
            .iter()
            .enumerate()
            .map(|(c, text)| {
                number(text.as_bytes()).filter(|v| v.is_finite()).ok_or_else(|| {
                    fail(
                        line,
                        format!(
                            "column {} (`{}`): `{}` is not a finite number",
                            c + 1,
                            names[c],
                            text.chars().take(40).collect::<String>()
                        ),
                    )
                })
            })
            .collect::<Result<Vec<f64>, _>>()?;
        let now = values[time];
        if let Some(&before) = t.last() {
            if now <= before {
                return Err(fail(
                    line,
                    format!("column {} (`timestamp`): {now} does not come after {before} of the row before; the samples must be in recording order, without repeats", time + 1),
                ));
            }
        }
        t.push(now);
        x.push(match &position {
            Source::TcpPose(c) => vec![values[c[0]], values[c[1]], values[c[2]]],
            Source::Joints(c, robot) => {
                let q: [f64; 6] = std::array::from_fn(|j| values[c[j]]);
                let p = fk(&robot.dh, &q).then(&tool).translation;
                vec![p.x, p.y, p.z]
            }
        });
    }
    if x.len() < MIN_SAMPLES_PER_DEMO {
        return Err(fail(
            last_line,
            format!("{} data row(s) after the header; a demonstration needs at least {MIN_SAMPLES_PER_DEMO} samples", x.len()),
        ));
    }
    let t0 = t[0];
    let raw = RawDemo { t: Some(t.iter().map(|v| v - t0).collect()), x };
    DemoSet::new(stem(source), None, vec![raw]).map_err(demos_error(source))
}
