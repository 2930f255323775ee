//! `mkt transfer` and `mkt compare`.

use std::path::{Path, PathBuf};
use std::time::Instant;

use clap::Args;
use mkt_gmm::align::Aligned;
use mkt_gmm::model::Model;
use mkt_gmm::transfer::outcome::{run_method, Outcome};
use mkt_gmm::transfer::{Knowledge, Method, Task, TransferError};

use crate::io::{read_demos, read_model, read_text, to_json_line, write_output, CliError, CliResult};

/// Where the source model comes from.
#[derive(Debug, Args)]
#[group(required = true, multiple = false)]
pub struct SourceArgs {
    /// Demonstration files (JSON, CSV, .mat), fitted first with the task's `k`, `init`, `samples`.
    #[arg(long, num_args = 1..)]
    pub demos: Vec<PathBuf>,
    /// A model JSON written by `mkt fit` (the task's `k` and `init` are then ignored).
    #[arg(long)]
    pub model: Option<PathBuf>,
}

/// `target.model_deviation` above which `--model-out` warns (docs/retime.md).
const MODEL_DEVIATION_WARNING: f64 = 1e-2;

/// Arguments of `mkt transfer`.
#[derive(Debug, Args)]
pub struct TransferArgs {
    #[command(flatten)]
    pub source: SourceArgs,
    /// The task JSON: {"k", "init", "samples", "method", "source_via", "source_via_times"?, "target_via"}.
    #[arg(long)]
    pub task: PathBuf,
    /// Where to write result.json (stdout when absent).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Also write the target model in the model JSON schema of `mkt fit`, for `mkt reproduce --model`
    /// (mixture methods only; `promp` and `kmp` have none; with re-timing, the mixture warped component by component,
    /// which follows the re-timed trajectory only approximately: `target.model_deviation`, docs/retime.md).
    #[arg(long, value_name = "FILE")]
    pub model_out: Option<PathBuf>,
    /// Print the motion knowledge per component (the paper's Tables 3–5: η, λ^f, λ^b, κ, A_k) to stderr.
    #[arg(long)]
    pub knowledge: bool,
}

/// Arguments of `mkt compare`.
#[derive(Debug, Args)]
pub struct CompareArgs {
    #[command(flatten)]
    pub source: SourceArgs,
    /// The task JSON (its `method` is ignored: every method is run, then the `kmp` and `promp` baselines; `promp` only with --demos).
    #[arg(long)]
    pub task: PathBuf,
    /// Print JSON (one object per method) instead of a table.
    #[arg(long)]
    pub json: bool,
}

fn read_task(path: &Path) -> CliResult<Task> {
    Task::from_json(&read_text(path)?).map_err(|e| CliError::BadInput(format!("{}: {e}", path.display())))
}

/// The source model, and the aligned demos when they were given (`promp` learns from them).
pub fn load_source(source: &SourceArgs, task: &Task, task_path: &Path) -> CliResult<(Model, Option<Aligned>)> {
    if let Some(path) = &source.model {
        return Ok((read_model(path)?, None));
    }
    let params = task.fit_params().map_err(|e| CliError::BadInput(format!("{}: {e}", task_path.display())))?;
    let set = read_demos(&source.demos)?;
    let (model, aligned) = Model::fit(&set, &params).map_err(|e| CliError::BadInput(format!("{}: {e}", source.demos[0].display())))?;
    Ok((model, Some(aligned)))
}

fn run(model: &Model, aligned: Option<&Aligned>, task: &Task, method: Method, task_path: &Path) -> CliResult<Outcome> {
    let start = Instant::now();
    let mut result = run_method(model, aligned, task, method).map_err(|e| match e {
        TransferError::InvalidTarget(_) => CliError::Internal(e.to_string()),
        e => CliError::BadInput(format!("{}: {e}", task_path.display())),
    })?;
    result.metrics_mut().time_ms = start.elapsed().as_secs_f64() * 1e3;
    Ok(result)
}

/// Runs `mkt transfer`.
pub fn transfer(args: &TransferArgs) -> CliResult<()> {
    let task = read_task(&args.task)?;
    let (model, aligned) = load_source(&args.source, &task, &args.task)?;
    let outcome = run(&model, aligned.as_ref(), &task, task.method, &args.task)?;
    let result = match outcome {
        Outcome::Mixture(r) => r,
        baseline => {
            if args.model_out.is_some() {
                return Err(CliError::BadInput(format!(
                    "{}: --model-out writes a target mixture, and method \"{}\" has none; drop --model-out or pick a mixture method",
                    args.task.display(),
                    baseline.method().name()
                )));
            }
            return write_output(args.out.as_deref(), &to_json_line(&baseline.document())?);
        }
    };
    if args.knowledge {
        eprint!("{}", knowledge_table(&result.knowledge, model.dim()));
    }
    for w in &result.warnings {
        eprintln!("warning: {}", w.message());
    }
    let doc = to_json_line(&result.to_json())?;
    if let Some(path) = &args.model_out {
        if let Some(r) = result.retiming.as_ref().filter(|r| r.model_deviation > MODEL_DEVIATION_WARNING) {
            eprintln!(
                "warning: the re-timed target mixture written by --model-out departs from the re-timed trajectory by up to {:.3} of \
                 the size (target.model_deviation; docs/retime.md): a mixture follows a re-timing only approximately",
                r.model_deviation
            );
        }
        let time_range = result.target_time_range(model.time_range);
        let target = Model::new(result.target.clone(), time_range, model.alignment, None);
        write_output(Some(path), &(target.to_json() + "\n"))?;
    }
    write_output(args.out.as_deref(), &doc)
}

/// Runs `mkt compare`.
pub fn compare(args: &CompareArgs) -> CliResult<()> {
    let task = read_task(&args.task)?;
    let (model, aligned) = load_source(&args.source, &task, &args.task)?;
    let mut rows = Vec::new();
    for method in Method::ALL {
        rows.push(run(&model, aligned.as_ref(), &task, method, &args.task)?);
    }
    for method in Method::TRAJECTORY_BASELINES {
        if aligned.is_some() || !Method::NEEDS_DEMOS.contains(&method) {
            rows.push(run(&model, aligned.as_ref(), &task, method, &args.task)?);
        } else {
            eprintln!("note: {} skipped: it learns from the demonstrations, which a model JSON does not hold; give --demos", method.name());
        }
    }
    if args.json {
        let doc: Vec<_> = rows
            .iter()
            .map(|r| serde_json::json!({"method": r.method().name(), "metrics": r.metrics(), "warnings": r.warnings()}))
            .collect();
        return write_output(None, &to_json_line(&doc)?);
    }
    let mut out = format!(
        "{:<16} {:>14} {:>14} {:>14} {:>12} {:>10} {:>8} {:>11}\n",
        "method", "via_err_mean", "via_err_max", "shape_dist", "jerk", "time_ms", "warnings", "correction"
    );
    for r in &rows {
        let m = r.metrics();
        out += &format!(
            "{:<16} {:>14.6} {:>14.6} {:>14.6} {:>12.2} {:>10.3} {:>8} {:>11.3e}\n",
            r.method().name(),
            m.via_error_mean,
            m.via_error_max,
            m.shape_distance,
            m.jerk,
            m.time_ms,
            r.warnings().len(),
            m.correction
        );
    }
    write_output(None, &out)
}

/// The motion knowledge as a text table (one row per component).
fn knowledge_table(knowledge: &[Knowledge], d: usize) -> String {
    let axes = ["x", "y", "z"];
    let mut head = format!("{:>3} {:>3} {:>4} {:>10}", "k", "seg", "case", "t_mean");
    let eta_names: &[&str] = if d == 3 { &["eta_xy", "eta_xz", "eta_yz"] } else { &["eta"] };
    for n in eta_names {
        head += &format!(" {n:>8}");
    }
    for p in ["lf", "lb"] {
        for a in &axes[..d] {
            head += &format!(" {:>8}", format!("{p}_{a}"));
        }
    }
    for a in &axes[..d] {
        head += &format!(" {:>7}", format!("kappa_{a}"));
    }
    head += &format!(" {:>10}", "mode");
    head += "  A_k (rows over t, x, y[, z])\n";
    let mut out = String::from("motion knowledge (paper Tables 3-5):\n") + &head;
    for k in knowledge {
        let case = match k.case {
            mkt_gmm::transfer::paper::segments::Case::One => 1,
            mkt_gmm::transfer::paper::segments::Case::Two => 2,
        };
        out += &format!("{:>3} {:>3} {:>4} {:>10.4}", k.component, k.segment, case, k.time_mean);
        for v in k.eta.iter().chain(&k.lambda_f).chain(&k.lambda_b) {
            out += &format!(" {v:>8.4}");
        }
        for v in &k.kappa {
            out += &format!(" {v:>7}");
        }
        out += &format!(" {:>10}", if k.mode == mkt_gmm::transfer::auto::SegmentMode::Similarity { "similarity" } else { "diagonal" });
        let rows: Vec<String> = k.a.iter().map(|r| r.iter().map(|v| format!("{v:.4}")).collect::<Vec<_>>().join(" ")).collect();
        out += &format!("  [{}]\n", rows.join("; "));
    }
    out
}
