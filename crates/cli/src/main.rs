//! `forcegen`: learn force-control policies from demonstrations, generalize them to new
//! motions, and run them on the simulated plant. A thin layer over the workspace crates.

mod commands;

use std::process::ExitCode;

use clap::{CommandFactory, FromArgMatches, Parser, Subcommand};

/// Learn feedforward force-control policies from demonstrations and generalize them.
#[derive(Parser)]
#[command(name = "forcegen", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Fit a regression (lr, wls, lwr, lwpr) on a CSV and predict a query CSV.
    Regress(commands::regress::Args),
    /// Dynamic time warping distance between two numeric CSV series.
    Dtw(commands::dtw::Args),
    /// Align demonstrations onto one timeline and write them as CSV.
    Align(commands::align::Args),
    /// Learn a task policy from demonstrations and save it as a model file.
    Fit(commands::fit::Args),
    /// Turn a desired trajectory into a force profile with a saved policy.
    Predict(commands::predict::Args),
    /// Relevance of coupling inputs: Pearson (the paper's Eq. 15) or mutual information.
    Relevance(commands::relevance::Args),
    /// Mutual information of two single-column CSV series (KSG estimator, nats).
    Mi(commands::mi::Args),
    /// The simulated plant: demonstrate, execute, medium force, oracle.
    Plant(commands::plant::Args),
    /// Score an execution against a desired trajectory (Eq. 16).
    Score(commands::score::Args),
    /// A demonstration CSV from a ROS 2 bag (MCAP): wrench, pose and twist topics.
    Import(commands::import::Args),
    /// A demonstration or trajectory CSV onto a uniform grid at a given rate.
    Resample(commands::resample::Args),
    /// Choose a method's hyperparameters by leave-one-demonstration-out validation.
    Tune(commands::tune::Args),
}

/// The command line, where every option or argument that takes a value takes a negative
/// number too: `--rate -5` is then a rate the command refuses with its reason, not an
/// unknown flag `-5`.
fn command_line() -> clap::Command {
    fn negative_numbers(cmd: clap::Command) -> clap::Command {
        cmd.mut_args(
            |a| {
                if a.get_action().takes_values() { a.allow_negative_numbers(true) } else { a }
            },
        )
        .mut_subcommands(negative_numbers)
    }
    negative_numbers(Cli::command())
}

/// On SIGINT or SIGTERM, removes the temporary files of outputs being written (an existing
/// output is never touched by it) and exits as the signal would (128 + its number).
#[cfg(unix)]
fn remove_temporaries_on_signals() {
    use signal_hook::consts::{SIGINT, SIGTERM};
    let Ok(mut signals) = signal_hook::iterator::Signals::new([SIGINT, SIGTERM]) else {
        return;
    };
    std::thread::spawn(move || {
        if let Some(signal) = signals.forever().next() {
            motion::remove_pending_temporaries();
            std::process::exit(128 + signal);
        }
    });
}

fn main() -> ExitCode {
    #[cfg(unix)]
    remove_temporaries_on_signals();
    let cli = Cli::from_arg_matches(&command_line().get_matches()).unwrap_or_else(|e| e.exit());
    let result = match cli.command {
        Command::Regress(a) => commands::regress::run(a),
        Command::Dtw(a) => commands::dtw::run(a),
        Command::Align(a) => commands::align::run(a),
        Command::Fit(a) => commands::fit::run(a),
        Command::Predict(a) => commands::predict::run(a),
        Command::Relevance(a) => commands::relevance::run(a),
        Command::Mi(a) => commands::mi::run(a),
        Command::Plant(a) => commands::plant::run(a),
        Command::Score(a) => commands::score::run(a),
        Command::Import(a) => commands::import::run(a),
        Command::Resample(a) => commands::resample::run(a),
        Command::Tune(a) => commands::tune::run(a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) if e.is::<commands::StdoutClosed>() => ExitCode::from(commands::STDOUT_CLOSED_EXIT),
        Err(e) => {
            commands::print_stderr(&format!("forcegen: error: {e}"));
            ExitCode::FAILURE
        }
    }
}
