//! `bifurcar`: numerical continuation and bifurcation analysis from the command line.
//!
//! Layers, each importing only the ones below it (no module imports one that imports it
//! back):
//! - `main`: the command line and the dispatch to the commands;
//! - `commands`: one module per subcommand; a command may hand its work to a leaf module
//!   of its own (`continue_cmd` to `continue_family` and `continue_from`, `continue_from`
//!   to `continue_codim2`, `continue_switch` and `continue_cycles`, `simulate` to
//!   `simulate_flow`), and a leaf never imports the command above it;
//! - shared pieces the commands import: option structs (`continue_options`,
//!   `simulation`), problem resolution (`registry`, `assign`), the start point of a run
//!   from a branch file (`from_point`), summaries (`summary`), branch files
//!   (`branch_file`), figures (`figure`), Ctrl-C (`interrupt`) and the one output helper
//!   (`output`).

mod assign;
mod branch_file;
mod commands;
mod continue_options;
mod figure;
mod from_point;
mod interrupt;
mod model_source;
mod numbers;
mod output;
mod progress;
mod registry;
mod simulation;
mod summary;

use clap::{CommandFactory, FromArgMatches, Parser, Subcommand};

/// Numerical continuation and bifurcation analysis of ODE equilibria.
#[derive(Parser)]
#[command(name = "bifurcar", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// List the built-in problems with their variables, parameters and defaults.
    Problems(commands::problems::Args),
    /// MR-damper quarter/half car on a random road: rms measures versus speed (covariance).
    RandomRoad(commands::random_road::Args),
    /// MR-damper random road: Monte Carlo of the nonlinear model versus the covariance.
    RandomRoadMc(commands::random_road::McArgs),
    /// Trace a branch of equilibria in one parameter, or start from a special point of a
    /// branch file (fold/Hopf curves, branch switching, cycles), and write branch JSON.
    Continue(Box<continue_options::Args>),
    /// Find every branch in a parameter range, isolas included (deflated Newton seeds).
    Explore(commands::explore::Args),
    /// Integrate the half-car equations of motion and extract the harmonic amplitudes.
    Simulate(simulation::Args),
    /// Slow frequency sweep up and down with the half-car equations of motion.
    Sweep(commands::sweep::Args),
    /// Draw branch files as an SVG or PNG figure (stable solid, unstable dashed).
    Plot(commands::plot::Args),
    /// Write a branch file as CSV: one row per point, one column per quantity.
    Export(commands::export::Args),
    /// Regenerate the thesis figures (Chapters 2-4) with their branch files and a report
    Reproduce(commands::reproduce::Args),
}

/// The command line, with every option that takes a value accepting a negative number
/// after a space (`--ds -0.01`, `--min -70`): without this clap reads `-0.01` as an
/// unknown option.
fn command_line() -> clap::Command {
    Cli::command().mut_subcommands(|sub| {
        sub.mut_args(|arg| {
            if arg.get_action().takes_values() {
                arg.allow_negative_numbers(true)
            } else {
                arg
            }
        })
    })
}

/// The error and its causes in one line, `a: b: c`, leaving out a cause whose text the
/// message before it already ends with (errors that print their cause themselves).
fn error_text(err: &anyhow::Error) -> String {
    let mut text = String::new();
    for cause in err.chain() {
        let part = cause.to_string();
        if text.is_empty() {
            text = part;
        } else if !text.ends_with(&part) {
            text.push_str(": ");
            text.push_str(&part);
        }
    }
    text
}

fn main() {
    let cli = match Cli::from_arg_matches(&command_line().get_matches()) {
        Ok(cli) => cli,
        Err(e) => e.exit(),
    };
    let interruptible = matches!(cli.command, Command::Continue(_) | Command::Explore(_));
    if interruptible {
        if let Err(e) = interrupt::install() {
            eprintln!("warning: Ctrl-C will quit without writing: {e}");
        }
    }
    let result = match cli.command {
        Command::Problems(args) => commands::problems::run(&args),
        Command::RandomRoad(args) => commands::random_road::run(&args),
        Command::RandomRoadMc(args) => commands::random_road::run_mc(&args),
        Command::Continue(args) => commands::continue_cmd::run(&args),
        Command::Explore(args) => commands::explore::run(&args),
        Command::Simulate(args) => commands::simulate::run(&args),
        Command::Sweep(args) => commands::sweep::run(&args),
        Command::Plot(args) => commands::plot::run(&args),
        Command::Export(args) => commands::export::run(&args),
        Command::Reproduce(args) => commands::reproduce::run(&args),
    };
    if let Err(err) = &result {
        eprintln!("error: {}", error_text(err));
    }
    if interruptible && interrupt::requested() {
        eprintln!(
            "interrupted: {}",
            if result.is_ok() {
                "what was computed is written (a curve cut short says 'interrupted')"
            } else {
                "the error above ended the run"
            }
        );
        std::process::exit(interrupt::INTERRUPTED_EXIT);
    }
    if result.is_err() {
        std::process::exit(1);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_cause_is_printed_once() {
        /// An error that prints its cause and also returns it as its source.
        #[derive(Debug)]
        struct Repeats(std::io::Error);
        impl std::fmt::Display for Repeats {
            fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                write!(f, "b.json: {}", self.0)
            }
        }
        impl std::error::Error for Repeats {
            fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
                Some(&self.0)
            }
        }
        let io = std::io::Error::new(std::io::ErrorKind::NotFound, "no such file");
        let err = anyhow::Error::new(Repeats(io)).context("cannot plot");
        assert_eq!(error_text(&err), "cannot plot: b.json: no such file");
        let err = anyhow::anyhow!("inner").context("outer");
        assert_eq!(error_text(&err), "outer: inner");
    }

    #[test]
    fn the_command_line_is_consistent() {
        command_line().debug_assert();
    }
}
