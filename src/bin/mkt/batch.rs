//! `mkt batch`: many transfer tasks over one fitted model, in parallel on all cores.
//!
//! - The model is fitted once (`--demos` with `--k`, `--init`, `--seed`, `--samples`) or read
//!   (`--model`); each task's own `k`, `init` and `seed` are then not used, its `samples` sets
//!   the output samples as in `mkt transfer`.
//! - `--tasks` is JSON lines, one task (the `mkt transfer` task schema) per line; blank lines
//!   are skipped. Lines are numbered from 1 as in the file.
//! - `--out` gets one line per task, in input order: `{"line": n, "result": {...}}` with the
//!   `mkt transfer` result document (or, with `--metrics-only`, its method, k, metrics and
//!   warnings), or `{"line": n, "error": "..."}` for a task that failed; the others go on.
//!   Every method runs: the mixture methods, `kmp`, and `promp` with `--demos` (it learns from
//!   them; with `--model` its tasks get an error line).
//! - Tasks run on rayon's pool (all cores), in chunks whose results are written in order to a
//!   temporary file renamed into place at the end (`io::AtomicFile`), so memory stays bounded
//!   and an interrupted run leaves no partial output.
//! - A progress bar (indicatif) is drawn on stderr only when stderr is a terminal.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::Instant;

use clap::Args;
use mkt_gmm::align::Aligned;
use mkt_gmm::model::Model;
use mkt_gmm::transfer::outcome::run_method;
use mkt_gmm::transfer::Task;
use rayon::prelude::*;

use crate::fit::LearnArgs;
use crate::io::{read_demos, read_model, read_text, AtomicFile, CliError, CliResult};

/// Where the model comes from.
#[derive(Debug, Args)]
#[group(required = true, multiple = false)]
pub struct BatchSource {
    /// Demonstration files (JSON, CSV, .mat), fitted once with `--k`, `--init`, `--seed`, `--samples`.
    #[arg(long, num_args = 1..)]
    pub demos: Vec<PathBuf>,
    /// A model JSON written by `mkt fit`.
    #[arg(long)]
    pub model: Option<PathBuf>,
}

/// Arguments of `mkt batch`.
#[derive(Debug, Args)]
pub struct BatchArgs {
    #[command(flatten)]
    pub source: BatchSource,
    #[command(flatten)]
    pub learn: LearnArgs,
    /// Tasks, one JSON object per line (the `mkt transfer` task schema).
    #[arg(long)]
    pub tasks: PathBuf,
    /// Where to write the results, one JSON object per line in task order.
    #[arg(long)]
    pub out: PathBuf,
    /// Write only each task's method, k, metrics and warnings (no mixtures or trajectories).
    #[arg(long)]
    pub metrics_only: bool,
    /// Worker threads (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
}

/// Tasks run in parallel per chunk; the chunk's lines are then written in order.
const CHUNK: usize = 1024;

/// One task's output line (without the newline), and whether it failed.
fn run_line(model: &Model, aligned: Option<&Aligned>, line: usize, text: &str, metrics_only: bool) -> (String, bool) {
    let outcome = Task::from_json(text).and_then(|task| {
        let start = Instant::now();
        let mut outcome = run_method(model, aligned, &task, task.method)?;
        outcome.metrics_mut().time_ms = start.elapsed().as_secs_f64() * 1e3;
        Ok(outcome)
    });
    let value = match outcome {
        Ok(outcome) => {
            let mut doc = outcome.document();
            if metrics_only {
                let keep = |k: &str| doc.get(k).cloned().unwrap_or(serde_json::Value::Null);
                let mut body = serde_json::json!({"method": keep("method"), "metrics": keep("metrics"), "warnings": keep("warnings")});
                if let Some(k) = doc.get("k") {
                    body["k"] = k.clone();
                }
                doc = body;
            }
            return (serde_json::json!({"line": line, "result": doc}).to_string(), false);
        }
        Err(e) => serde_json::json!({"line": line, "error": e.to_string()}),
    };
    (value.to_string(), true)
}

/// The model, and the aligned demos when they were given (`promp` learns from them).
fn load_model(args: &BatchArgs) -> CliResult<(Model, Option<Aligned>)> {
    if let Some(path) = &args.source.model {
        return Ok((read_model(path)?, None));
    }
    let set = read_demos(&args.source.demos)?;
    let (model, aligned) =
        Model::fit(&set, &args.learn.params()).map_err(|e| CliError::BadInput(format!("{}: {e}", args.source.demos[0].display())))?;
    Ok((model, Some(aligned)))
}

fn progress_bar(total: u64) -> indicatif::ProgressBar {
    if !std::io::stderr().is_terminal() {
        return indicatif::ProgressBar::hidden();
    }
    let bar = indicatif::ProgressBar::new(total);
    if let Ok(style) = indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} tasks, {per_sec}, eta {eta}") {
        bar.set_style(style);
    }
    bar
}

/// Runs `mkt batch`.
pub fn batch(args: &BatchArgs) -> CliResult<()> {
    let text = read_text(&args.tasks)?;
    let lines: Vec<(usize, &str)> = text.lines().enumerate().map(|(i, l)| (i + 1, l)).filter(|(_, l)| !l.trim().is_empty()).collect();
    if lines.is_empty() {
        return Err(CliError::BadInput(format!("{}: no task; give one task JSON object per line", args.tasks.display())));
    }
    let (model, aligned) = load_model(args)?;
    let pool = match args.threads {
        Some(0) => return Err(CliError::BadInput("--threads 0: give at least one thread".into())),
        Some(n) => rayon::ThreadPoolBuilder::new().num_threads(n).build(),
        None => rayon::ThreadPoolBuilder::new().build(),
    }
    .map_err(|e| CliError::Internal(format!("thread pool: {e}")))?;
    let start = Instant::now();
    let bar = progress_bar(lines.len() as u64);
    let mut out = AtomicFile::create(&args.out)?;
    let mut failed = 0usize;
    for chunk in lines.chunks(CHUNK) {
        let results: Vec<(String, bool)> =
            pool.install(|| chunk.par_iter().map(|&(n, l)| run_line(&model, aligned.as_ref(), n, l, args.metrics_only)).collect());
        let mut buf = String::with_capacity(results.iter().map(|(s, _)| s.len() + 1).sum());
        for (s, err) in &results {
            buf.push_str(s);
            buf.push('\n');
            failed += usize::from(*err);
        }
        out.write_all(buf.as_bytes())?;
        bar.inc(chunk.len() as u64);
    }
    out.commit()?;
    bar.finish_and_clear();
    let secs = start.elapsed().as_secs_f64();
    eprintln!(
        "batch: {} tasks ({} failed, see their error lines) in {:.3} s ({:.0} tasks/s, {} threads); wrote {}",
        lines.len(),
        failed,
        secs,
        lines.len() as f64 / secs.max(1e-9),
        pool.current_num_threads(),
        shown(&args.out)
    );
    Ok(())
}

fn shown(p: &Path) -> String {
    p.display().to_string()
}
