//! `mkt bench`: times the pipeline's stages on the built-in letter W (or given demos) and prints
//! the medians. The stages and their data are those of the criterion benches
//! (`benches/workload/mod.rs`, included here); the clock lives here, never in the core.
//!
//! Each figure is the median over `--repeats` samples; a sample of a fast stage runs it enough
//! times back to back to last about a millisecond, and reports the time per run.
//!
//! `--clock wall` (default) measures elapsed time; `--clock cpu` measures the CPU time of the
//! whole process (all threads; `CLOCK_PROCESS_CPUTIME_ID`), which stays meaningful on a machine
//! shared with other work, where elapsed time mostly measures the wait for a core.

use std::hint::black_box;
use std::path::PathBuf;
use std::time::Instant;

use clap::Args;
use mkt_gmm::gmm::{em, init, EmProgress, Samples};
use mkt_gmm::gmr::{linspace, Gmr};
use mkt_gmm::kinematics::Robot;
use mkt_gmm::model::GmmJson;
use mkt_gmm::transfer::{transfer, InteractiveTransfer};

use crate::io::{read_demos, to_json_line, write_atomic, write_output, CliError, CliResult};

#[path = "../../../benches/workload/mod.rs"]
mod workload;

use workload::TaskCase;

/// Arguments of `mkt bench`.
#[derive(Debug, Args)]
pub struct BenchArgs {
    /// Demonstration files (default: the built-in letter W, its first 7 demos).
    #[arg(long, num_args = 1..)]
    pub demos: Vec<PathBuf>,
    /// Number of components for every stage.
    #[arg(long, default_value_t = 8)]
    pub k: usize,
    /// Samples per demo after alignment (EM data), and samples of the GMR, transfer,
    /// interactive and IK stages.
    #[arg(long, default_value_t = 1000)]
    pub samples: usize,
    /// Use only the first N demos (default: 7 of the built-in letter, all of `--demos`).
    #[arg(long)]
    pub demo_count: Option<usize>,
    /// What is measured: elapsed time, or the process's CPU time (all threads).
    #[arg(long, value_enum, default_value = "wall")]
    pub clock: Clock,
    /// Timed samples per stage (the median is reported).
    #[arg(long, default_value_t = 11)]
    pub repeats: usize,
    /// Print JSON {"em_fit_ms", "em_iterations", "em_ms_per_iteration", "gmr_1000_ms",
    /// "transfer_ms", "interactive_update_ms", "ik_path_1000_ms"} instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Print every EM iteration of the first fit to stderr (for long fits).
    #[arg(long)]
    pub progress: bool,
    /// Only fit (one timed EM run, with progress): for the scaling and memory runs.
    #[arg(long)]
    pub fit_only: bool,
    /// Write the aligned samples, the initial and fitted mixtures and the settings as JSON
    /// (read by bench/peer_bench.py, so its peers get exactly the same data).
    #[arg(long, hide = true)]
    pub dump_samples: Option<PathBuf>,
}

/// The clock of `--clock`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Clock {
    /// Elapsed (monotonic) time.
    Wall,
    /// CPU time of the process, summed over its threads.
    Cpu,
}

impl Clock {
    /// Seconds on this clock since an arbitrary origin.
    fn now(self) -> f64 {
        match self {
            Self::Wall => {
                static ORIGIN: std::sync::OnceLock<Instant> = std::sync::OnceLock::new();
                ORIGIN.get_or_init(Instant::now).elapsed().as_secs_f64()
            }
            Self::Cpu => {
                let mut ts = libc::timespec { tv_sec: 0, tv_nsec: 0 };
                // SAFETY: `ts` is a valid, writable timespec; the clock id is a constant the
                // kernel always supports for the calling process.
                let rc = unsafe { libc::clock_gettime(libc::CLOCK_PROCESS_CPUTIME_ID, &mut ts) };
                if rc != 0 {
                    return f64::NAN;
                }
                ts.tv_sec as f64 + ts.tv_nsec as f64 * 1e-9
            }
        }
    }
}

/// The figures of one run (the `--json` document: exactly these keys).
#[derive(Debug, Clone, serde::Serialize)]
pub struct BenchFigures {
    /// EM from the time-bin initialisation to convergence, median (ms).
    pub em_fit_ms: f64,
    /// EM iterations of that fit.
    pub em_iterations: usize,
    /// `em_fit_ms / em_iterations`.
    pub em_ms_per_iteration: f64,
    /// `Gmr::new` + the means ξ̂(t) at `--samples` times, as gmr's `predict` (ms).
    pub gmr_1000_ms: f64,
    /// One full transfer (segmentation, μ, Σ, Eq. 10 π, both reproductions, metrics) (ms).
    pub transfer_ms: f64,
    /// One target via-point moved, then the GMR mean at `--samples` times (ms).
    pub interactive_update_ms: f64,
    /// IK of `--samples` writing poses on one branch (ms).
    pub ik_path_1000_ms: f64,
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// Median time of `f` in ms on `clock` over `repeats` samples of ≥ ~1 ms each.
fn median_ms(clock: Clock, repeats: usize, mut f: impl FnMut()) -> f64 {
    let start = clock.now();
    f();
    let once = clock.now() - start;
    let inner = ((1e-3 / once.max(1e-9)).ceil() as usize).clamp(1, 1_000_000);
    let samples = (0..repeats.max(1))
        .map(|_| {
            let s = clock.now();
            for _ in 0..inner {
                f();
            }
            (clock.now() - s) * 1e3 / inner as f64
        })
        .collect();
    median(samples)
}

fn bad(what: &str) -> impl Fn(mkt_gmm::gmm::FitError) -> CliError + '_ {
    move |e| CliError::BadInput(format!("{what}: {e}"))
}

/// Runs `mkt bench`.
pub fn bench(args: &BenchArgs) -> CliResult<()> {
    if args.k == 0 || args.k > 64 {
        return Err(CliError::BadInput(format!("--k {} is outside 1..=64", args.k)));
    }
    if !(2..=mkt_gmm::align::MAX_SAMPLES).contains(&args.samples) {
        return Err(CliError::BadInput(format!("--samples {} is outside 2..={}", args.samples, mkt_gmm::align::MAX_SAMPLES)));
    }
    let (paths, default_count) =
        if args.demos.is_empty() { (vec![PathBuf::from(workload::DEFAULT_LETTER)], 7) } else { (args.demos.clone(), usize::MAX) };
    let shown = paths[0].display().to_string();
    let set = read_demos(&paths)?;
    let set = workload::first_demos(&set, args.demo_count.unwrap_or(default_count).max(1));
    let (aligned, samples) = workload::aligned(&set, args.samples).map_err(bad(&shown))?;
    let params = workload::em_params(&samples);
    let reg = vec![workload::scalar_regularizer(&samples); samples.dim()];
    let start_gmm = init::time_bins(&samples, args.k, &reg).map_err(bad(&shown))?;
    if !args.json {
        eprintln!(
            "mkt bench: {} demos of {} × {} samples (D = {}), K = {}, {} repeats per stage, {:?} clock",
            set.len(),
            set.name,
            args.samples,
            samples.dim() - 1,
            args.k,
            args.repeats,
            args.clock
        );
    }

    // One fit with progress: the iteration count, the fitted model, and its per-iteration clock.
    let first = args.clock.now();
    let mut last = Instant::now();
    let mut on_progress = |p: EmProgress| {
        if args.progress {
            let now = Instant::now();
            eprintln!(
                "EM iteration {}/{}: log-likelihood {:.6e}, relative change {}, {:.1} ms",
                p.iteration,
                p.max_iterations,
                p.log_likelihood,
                p.relative_change.map_or("-".to_string(), |c| format!("{c:.2e}")),
                (now - last).as_secs_f64() * 1e3
            );
            last = now;
        }
    };
    let (gmm, report) = em::fit_with_progress(&samples, args.k, &params, &mut on_progress).map_err(bad(&shown))?;
    let first_ms = (args.clock.now() - first) * 1e3;
    if let Some(path) = &args.dump_samples {
        write_atomic(path, dump(&samples, &start_gmm, &gmm, &report, &params, reg[0], args.samples)?.as_bytes())?;
    }
    if args.fit_only {
        let figures = serde_json::json!({"samples": samples.len(), "k": args.k, "em_fit_ms": first_ms,
            "em_iterations": report.iterations, "em_ms_per_iteration": first_ms / report.iterations as f64});
        return write_output(None, &to_json_line(&figures)?);
    }

    let em_fit_ms = median_ms(args.clock, args.repeats, || {
        black_box(em::fit(black_box(&samples), args.k, &params).ok());
    });

    let model = workload::model(gmm, &aligned, args.samples);
    let times = linspace(model.time_range.0, model.time_range.1, args.samples);
    // Like gmr's `predict`: the conditional means ξ̂(t) (what a redraw needs).
    let mut means = vec![0.0; times.len() * model.dim()];
    let gmr_1000_ms = median_ms(args.clock, args.repeats, || {
        Gmr::new(black_box(&model.gmm)).means_into(black_box(&times), &mut means);
        black_box(&means);
    });
    // `mkt reproduce`: means, covariances Σ̂(t) and activations β(t).
    let gmr_full_ms = median_ms(args.clock, args.repeats, || {
        black_box(Gmr::new(black_box(&model.gmm)).predict(black_box(&times)));
    });

    let case = if args.k >= 3 { TaskCase::Mixed } else { TaskCase::Two };
    let task = workload::task(&model, case, args.samples);
    transfer(&model, &task).map_err(|e| CliError::Internal(format!("benchmark task: {e}")))?;
    let transfer_ms = median_ms(args.clock, args.repeats, || {
        black_box(transfer(black_box(&model), black_box(&task)).ok());
    });

    let mut engine = InteractiveTransfer::new(&model, &task).map_err(|e| CliError::Internal(format!("benchmark task: {e}")))?;
    let mut trajectory = vec![0.0; engine.n_samples() * engine.dim()];
    let moved = task.target_via[1].clone();
    let mut step = 0usize;
    let interactive_update_ms = median_ms(args.clock, args.repeats, || {
        // A drag: the middle via-point on a small circle, a new position every update.
        step += 1;
        let a = step as f64 * 0.1;
        let p: Vec<f64> = moved.iter().enumerate().map(|(i, v)| v + 0.5 * if i == 0 { a.cos() } else { a.sin() }).collect();
        engine.set_target(1, &p).expect("a finite position of the right length");
        engine.trajectory_into(&mut trajectory).expect("a buffer of n × D");
        black_box(&trajectory);
    });

    let poses = workload::writing_poses(&model, args.samples);
    let mut path = Vec::with_capacity(poses.len());
    workload::ik_path(&Robot::UR5, &poses, &mut path)
        .ok_or_else(|| CliError::Internal("benchmark IK path: a writing pose is unreachable on the UR5".into()))?;
    let ik_path_1000_ms = median_ms(args.clock, args.repeats, || {
        black_box(workload::ik_path(&Robot::UR5, black_box(&poses), &mut path));
    });

    let figures = BenchFigures {
        em_fit_ms,
        em_iterations: report.iterations,
        em_ms_per_iteration: em_fit_ms / report.iterations as f64,
        gmr_1000_ms,
        transfer_ms,
        interactive_update_ms,
        ik_path_1000_ms,
    };
    if args.json {
        return write_output(None, &to_json_line(&figures)?);
    }
    let n = args.samples;
    let out = format!(
        "stage                                  median\n\
         EM fit ({} samples, K = {}, {} iterations{}) {:>10.3} ms\n\
         EM per iteration                       {:>10.4} ms\n\
         GMR of {n} samples (means)             {:>10.4} ms\n\
         GMR of {n} samples (means, Σ̂, β)       {:>10.4} ms\n\
         transfer ({}, {} via-points)           {:>10.4} ms\n\
         interactive update ({n} samples)       {:>10.4} ms\n\
         IK path of {n} poses (UR5)             {:>10.4} ms\n",
        samples.len(),
        args.k,
        report.iterations,
        if report.converged { "" } else { ", not converged" },
        figures.em_fit_ms,
        figures.em_ms_per_iteration,
        figures.gmr_1000_ms,
        gmr_full_ms,
        case.name(),
        task.source_via.len(),
        figures.transfer_ms,
        figures.interactive_update_ms,
        figures.ik_path_1000_ms,
    );
    write_output(None, &out)
}

/// The `--dump-samples` document.
fn dump(
    samples: &Samples,
    start: &mkt_gmm::gmm::Gmm,
    fitted: &mkt_gmm::gmm::Gmm,
    report: &mkt_gmm::gmm::EmReport,
    params: &mkt_gmm::gmm::EmParams,
    reg_covar: f64,
    gmr_samples: usize,
) -> CliResult<String> {
    let rows: Vec<&[f64]> = samples.rows().collect();
    let doc = serde_json::json!({
        "description": "mkt bench --dump-samples: the aligned samples [t, x, y(, z)] EM ran on, the time-bin initial \
                        mixture, the fitted mixture, and the settings (scalar regulariser added to every diagonal \
                        entry; tolerance on the relative change of the total log-likelihood)",
        "samples": rows,
        "k": start.n_components(),
        "reg_covar": reg_covar,
        "tolerance": params.tolerance,
        "max_iterations": params.max_iterations,
        "init": GmmJson::from(start),
        "fitted": GmmJson::from(fitted),
        "iterations": report.iterations,
        "log_likelihood": report.log_likelihood,
        "gmr_samples": gmr_samples,
    });
    serde_json::to_string(&doc).map_err(|e| CliError::Internal(format!("JSON output: {e}")))
}
