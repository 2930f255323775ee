//! `mkt fit` and `mkt reproduce`.

use std::path::PathBuf;

use clap::{Args, ValueEnum};
use mkt_gmm::align::AlignParams;
use mkt_gmm::gmm::{EmParams, Init, KChoice};
use mkt_gmm::gmr::TrajectoryJson;
use mkt_gmm::model::{FitParams, Model};

use crate::io::{read_demos_with, read_model, write_output, CliError, CliResult};

/// K on the command line: a number or `auto`.
#[derive(Debug, Clone, Copy)]
pub struct KArg(pub KChoice);

impl std::str::FromStr for KArg {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        if s == "auto" {
            return Ok(Self(KChoice::AUTO));
        }
        s.parse::<usize>().map(|k| Self(KChoice::Fixed(k))).map_err(|_| format!("`{s}` is not a number of components or `auto`"))
    }
}

/// EM initialisation on the command line.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum InitArg {
    /// K equal time bins (deterministic).
    Time,
    /// k-means++ with `--seed`.
    Kmeans,
}

/// Learning options shared by `fit`, `transfer`, `compare` and `bench`.
#[derive(Debug, Args)]
pub struct LearnArgs {
    /// Number of components, or `auto`: the K of least BIC with the effective sample count,
    /// over 2..=15 (the BIC of every K tried is printed and stored in the model).
    #[arg(long, default_value = "auto")]
    pub k: KArg,
    /// EM initialisation.
    #[arg(long, value_enum, default_value = "time")]
    pub init: InitArg,
    /// Seed of the k-means++ initialisation.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Samples per demo after alignment.
    #[arg(long, default_value_t = mkt_gmm::align::DEFAULT_SAMPLES)]
    pub samples: usize,
    /// Align the demos by DTW to the demo of median duration before resampling.
    #[arg(long)]
    pub dtw: bool,
}

impl LearnArgs {
    /// The core's fit parameters.
    pub fn params(&self) -> FitParams {
        let init = match self.init {
            InitArg::Time => Init::Time,
            InitArg::Kmeans => Init::Kmeans,
        };
        FitParams {
            align: AlignParams { samples: self.samples, dtw: self.dtw, reference: None },
            k: self.k.0,
            em: EmParams::default().with_init(init).with_seed(self.seed),
        }
    }
}

/// Arguments of `mkt fit`.
#[derive(Debug, Args)]
pub struct FitArgs {
    /// Demonstration files: JSON, CSV (one demo per file), MATLAB .mat, or UR RTDE recordings (one demo per file).
    #[arg(long, num_args = 1.., required = true)]
    pub demos: Vec<PathBuf>,
    #[command(flatten)]
    pub learn: LearnArgs,
    /// Where to write the model JSON.
    #[arg(long)]
    pub out: PathBuf,
    #[command(flatten)]
    pub rtde: RtdeArgs,
}

/// How UR RTDE recordings with joint angles only (`actual_q_0..5`, no `actual_TCP_pose`) become
/// TCP positions: the robot they were recorded on and its TCP. Flatten it into any command
/// that reads demonstrations recorded on the robot.
#[derive(Debug, Args)]
pub struct RtdeArgs {
    /// RTDE recordings of joint angles only: the robot they were recorded on (forward kinematics of its DH table).
    #[arg(long)]
    pub rtde_robot: Option<crate::ur5::RobotArg>,
    /// RTDE recordings of joint angles only: the flange→TCP offset x,y,z[,rx,ry,rz] (m, rad) of the recorded point.
    #[arg(long, default_value = "0,0,0.15", allow_hyphen_values = true)]
    pub rtde_tcp: crate::ur5::TcpArg,
}

impl RtdeArgs {
    /// The core's RTDE import options.
    pub fn options(&self) -> mkt_gmm::import::RtdeOptions {
        mkt_gmm::import::RtdeOptions { robot: self.rtde_robot.map(|r| r.0), tcp: self.rtde_tcp.0 }
    }
}

/// Runs `mkt fit`.
pub fn fit(args: &FitArgs) -> CliResult<()> {
    let set = read_demos_with(&args.demos, &args.rtde.options())?;
    let (model, _) = Model::fit(&set, &args.learn.params()).map_err(|e| CliError::BadInput(format!("{}: {e}", args.demos[0].display())))?;
    write_output(Some(&args.out), &(model.to_json() + "\n"))?;
    let fit = model.fit.as_ref().expect("a fitted model has fit info");
    if fit.bic.len() > 1 {
        eprintln!(
            "K  BIC (all {} samples)  BIC (effective samples {:.0})",
            set.len() * args.learn.samples,
            fit.effective_samples.unwrap_or(f64::NAN)
        );
        for s in &fit.bic {
            eprintln!("{:<2} {:>20.2}  {:>28.2}{}", s.k, s.bic, s.effective_bic, if s.k == fit.k { "  <- chosen" } else { "" });
        }
    }
    eprintln!(
        "fitted K = {} on {} demos ({} EM iterations{}, log-likelihood {:.4}); wrote {}",
        fit.k,
        set.len(),
        fit.iterations,
        if fit.converged { "" } else { ", not converged" },
        fit.log_likelihood,
        args.out.display()
    );
    Ok(())
}

/// Arguments of `mkt reproduce`.
#[derive(Debug, Args)]
pub struct ReproduceArgs {
    /// Model JSON written by `mkt fit`.
    #[arg(long)]
    pub model: PathBuf,
    /// Number of time samples over the model's time range.
    #[arg(long, default_value_t = mkt_gmm::align::DEFAULT_SAMPLES)]
    pub samples: usize,
    /// Output file (stdout when absent).
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// Runs `mkt reproduce`.
pub fn reproduce(args: &ReproduceArgs) -> CliResult<()> {
    if !(2..=mkt_gmm::align::MAX_SAMPLES).contains(&args.samples) {
        return Err(CliError::BadInput(format!("--samples {} is outside 2..={}", args.samples, mkt_gmm::align::MAX_SAMPLES)));
    }
    let model = read_model(&args.model)?;
    let reproduction = model.reproduce(args.samples);
    if !reproduction.is_finite() {
        return Err(CliError::BadInput(format!(
            "{}: the model's reproduction is not finite (its covariances are too ill-conditioned); refit it with `mkt fit`",
            args.model.display()
        )));
    }
    // Compact: a reproduction is n·(1 + D + D² + K) numbers, machine-read (plots, `transfer`).
    write_output(args.out.as_deref(), &crate::io::to_compact_json_line(&TrajectoryJson::from(&reproduction))?)
}
