//! `mkt`: the MKT-GMM command line. It parses arguments, reads files, calls the core and
//! writes the result; nothing else. Exit codes: 0 success, 2 bad input, 1 internal failure.

#[cfg(not(target_arch = "wasm32"))]
mod batch;
#[cfg(not(target_arch = "wasm32"))]
mod bench;
#[cfg(not(target_arch = "wasm32"))]
mod eval;
#[cfg(not(target_arch = "wasm32"))]
mod fit;
#[cfg(not(target_arch = "wasm32"))]
mod flags;
#[cfg(not(target_arch = "wasm32"))]
mod io;
#[cfg(not(target_arch = "wasm32"))]
mod pick_place;
#[cfg(not(target_arch = "wasm32"))]
mod transfer;
#[cfg(not(target_arch = "wasm32"))]
mod ur5;

#[cfg(target_arch = "wasm32")]
fn main() {}

#[cfg(not(target_arch = "wasm32"))]
#[derive(Debug, clap::Parser)]
#[command(name = "mkt", version, about = "MKT-GMM: learn a motion from demonstrations and transfer it to new via-points")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[cfg(not(target_arch = "wasm32"))]
#[derive(Debug, clap::Subcommand)]
enum Command {
    /// Align demonstrations and fit a GMM over (t, x, y[, z]).
    Fit(Box<fit::FitArgs>),
    /// Reproduce a model by GMR: mean, covariance and activations over time.
    Reproduce(fit::ReproduceArgs),
    /// Transfer the motion to new via-points (MKT-GMM, or a baseline) and write result.json.
    Transfer(transfer::TransferArgs),
    /// Run every method (mkt, mkt-similarity, affine, direct; promp with --demos) on one task and print their metrics.
    Compare(transfer::CompareArgs),
    /// Evaluate every method on perturbed tasks over the shipped letters and 3D sets; print a markdown table.
    Eval(eval::EvalArgs),
    /// Time the pipeline's stages (EM, GMR, transfer, interactive update, IK path) and print the medians.
    Bench(bench::BenchArgs),
    /// Run many transfer tasks (JSON lines) over one fitted model, in parallel; one result line per task.
    Batch(batch::BatchArgs),
    /// UR5/UR5e kinematics and joint-path export (fk, ik, path).
    Ur5(ur5::Ur5Args),
    /// Pick and place in one command: fit the demos, transfer to --pick/--place, plan the carry and export it (the options of `mkt ur5 path`).
    PickPlace(Box<pick_place::PickPlaceArgs>),
}

#[cfg(not(target_arch = "wasm32"))]
fn main() {
    use clap::Parser;
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            // --help and --version exit 0; usage errors are bad input (2), on one line.
            if !e.use_stderr() {
                let _ = e.print();
                std::process::exit(0);
            }
            eprintln!("{}", usage_error_line(&e.render().to_string()));
            std::process::exit(2);
        }
    };
    let result = match &cli.command {
        Command::Fit(a) => fit::fit(a),
        Command::Reproduce(a) => fit::reproduce(a),
        Command::Transfer(a) => transfer::transfer(a),
        Command::Compare(a) => transfer::compare(a),
        Command::Eval(a) => eval::eval(a),
        Command::Bench(a) => bench::bench(a),
        Command::Batch(a) => batch::batch(a),
        Command::Ur5(a) => ur5::run(a),
        Command::PickPlace(a) => pick_place::pick_place(a),
    };
    if let Err(e) = result {
        eprintln!("{e}");
        std::process::exit(e.exit_code());
    }
}

/// A clap usage error on one line: its message lines up to the usage block, joined, then a
/// pointer to `--help` (clap's own rendering spreads it over several lines).
#[cfg(not(target_arch = "wasm32"))]
fn usage_error_line(rendered: &str) -> String {
    let lines: Vec<&str> = rendered
        .lines()
        .map(str::trim)
        .take_while(|l| !l.starts_with("Usage:") && !l.starts_with("For more information"))
        .filter(|l| !l.is_empty() && !l.starts_with("tip:"))
        .collect();
    format!("{}; see `mkt --help`", lines.join(" ").trim_end_matches(':'))
}
