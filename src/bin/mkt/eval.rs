//! `mkt eval`: reads the shipped letters and 3D demo sets (never LASA), runs the core
//! evaluation ([`mkt_gmm::eval`]) and prints markdown tables, the failures and the wall time.

use std::path::PathBuf;
use std::time::Instant;

use clap::Args;
use mkt_gmm::eval::{evaluate, EvalParams, Summary};

use crate::io::{read_demos, to_json_line, write_output, CliError, CliResult};

/// Arguments of `mkt eval`.
#[derive(Debug, Args)]
pub struct EvalArgs {
    /// The data folder holding `letters/*.json` and `pick-place/*.json`.
    #[arg(long, default_value = "data")]
    pub data: PathBuf,
    /// Trials of every random perturbation (moves, inserted via-point) per set.
    #[arg(long, default_value_t = 4)]
    pub trials: usize,
    /// Seed of the perturbations.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Only the sets whose file name (without .json) is listed, for example `--sets W C`.
    #[arg(long, num_args = 1..)]
    pub sets: Vec<String>,
    /// Steps of each drag of the drag sweep (the `worst drag jump` column; 0 skips it).
    #[arg(long, default_value_t = mkt_gmm::eval::drag::DRAG_STEPS)]
    pub drag_steps: usize,
    /// Also write every task's record and the summaries as JSON to this file.
    #[arg(long, value_name = "FILE")]
    pub json: Option<PathBuf>,
}

fn set_files(args: &EvalArgs) -> CliResult<Vec<PathBuf>> {
    let mut files = Vec::new();
    for sub in ["letters", "pick-place"] {
        let dir = args.data.join(sub);
        let entries = std::fs::read_dir(&dir).map_err(|e| {
            CliError::BadInput(format!("{}: cannot read it ({e}); give --data the folder holding letters/ and pick-place/", dir.display()))
        })?;
        let mut these: Vec<PathBuf> =
            entries.filter_map(|e| e.ok().map(|e| e.path())).filter(|p| p.extension().is_some_and(|x| x == "json")).collect();
        these.sort();
        files.extend(these);
    }
    if !args.sets.is_empty() {
        files.retain(|p| p.file_stem().is_some_and(|s| args.sets.iter().any(|n| n.as_str() == s)));
        if files.is_empty() {
            return Err(CliError::BadInput(format!("--sets {}: no such set under {}", args.sets.join(" "), args.data.display())));
        }
    }
    Ok(files)
}

fn fmt(v: f64) -> String {
    if v.is_nan() {
        "–".into()
    } else if v == 0.0 {
        "0".into()
    } else if v.abs() < 1e-3 || v.abs() >= 1e4 {
        format!("{v:.1e}")
    } else {
        format!("{v:.3}")
    }
}

fn table(rows: &[Summary]) -> String {
    let mut out = String::from(
        "| method | success | via err median | via err p90 | via err max | shape median | shape p90 | jerk ratio median | extra loops / task | worst spread ratio | worst drag jump | worst drag spread |\n\
         | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n",
    );
    for s in rows {
        out += &format!(
            "| {} | {}/{} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |\n",
            s.method,
            s.successes,
            s.tasks,
            fmt(s.via_error[0]),
            fmt(s.via_error[1]),
            fmt(s.via_error[2]),
            fmt(s.shape_distance[0]),
            fmt(s.shape_distance[1]),
            fmt(s.jerk_ratio_median),
            fmt(s.extra_crossings_mean),
            fmt(s.spread_max.unwrap_or(f64::NAN)),
            fmt(s.drag_jump.unwrap_or(f64::NAN)),
            fmt(s.drag_spread.unwrap_or(f64::NAN))
        );
    }
    out
}

/// A markdown table with one row per perturbation and one `cell` per method.
fn per_perturbation(report: &mkt_gmm::eval::Report, cell: &dyn Fn(&Summary) -> String) -> String {
    let mut out = String::from("| perturbation |");
    for s in &report.overall {
        out += &format!(" {} |", s.method);
    }
    out += "\n| --- |";
    out += &" --- |".repeat(report.overall.len());
    out += "\n";
    for (name, rows) in &report.by_perturbation {
        out += &format!("| {name} |");
        for s in rows {
            out += &format!(" {} |", cell(s));
        }
        out += "\n";
    }
    out
}

/// Runs `mkt eval`.
pub fn eval(args: &EvalArgs) -> CliResult<()> {
    let start = Instant::now();
    let files = set_files(args)?;
    let mut sets = Vec::with_capacity(files.len());
    for f in &files {
        let mut set = read_demos(std::slice::from_ref(f))?;
        set.name = f.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
        sets.push(set);
    }
    let params = EvalParams { trials: args.trials, seed: args.seed, drag_steps: args.drag_steps, ..EvalParams::default() };
    let report = evaluate(&sets, &params).map_err(|e| CliError::BadInput(format!("fitting a set: {e}")))?;
    let mut out = format!(
        "{} sets, {} trials per random perturbation, seed {}; via error and shape as fractions of the size\n\n",
        sets.len(),
        args.trials,
        args.seed
    );
    out += &table(&report.overall);
    out += "\nsuccess per perturbation (method: successes/tasks, median via error):\n\n";
    out += &per_perturbation(&report, &|s| format!("{}/{}, {}", s.successes, s.tasks, fmt(s.via_error[0])));
    out += "\nshape per perturbation (method: median shape distance / median jerk ratio / extra loops per task):\n\n";
    out += &per_perturbation(&report, &|s| {
        format!("{} / {} / {}", fmt(s.shape_distance[0]), fmt(s.jerk_ratio_median), fmt(s.extra_crossings_mean))
    });
    let failures: Vec<_> = report.records.iter().filter_map(|r| r.outcome.as_ref().err().map(|e| (r, e))).collect();
    if !failures.is_empty() {
        out += &format!("\n{} failed tasks:\n", failures.len());
        for (r, e) in &failures {
            out += &format!("- {} / {} / trial {} / {}: {e}\n", r.set, r.perturbation, r.trial, r.method);
        }
    }
    out += &format!("\nwall time {:.1} s\n", start.elapsed().as_secs_f64());
    if let Some(path) = &args.json {
        write_output(Some(path), &to_json_line(&report)?)?;
    }
    write_output(None, &out)
}
