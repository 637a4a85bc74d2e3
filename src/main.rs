//! `bifurcar`: numerical continuation and bifurcation analysis from the command line.

mod assign;
mod commands;
mod registry;

use clap::{Parser, Subcommand};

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
    Continue(Box<commands::continue_cmd::Args>),
    /// Find every branch in a parameter range, isolas included (deflated Newton seeds).
    Explore(commands::explore::Args),
    /// Integrate the half-car equations of motion and extract the harmonic amplitudes.
    Simulate(commands::simulate::Args),
    /// Slow frequency sweep up and down with the half-car equations of motion.
    Sweep(commands::sweep::Args),
    /// Draw branch files as an SVG or PNG figure (stable solid, unstable dashed).
    Plot(commands::plot::Args),
    /// Write a branch file as CSV: one row per point, one column per quantity.
    Export(commands::export::Args),
    /// Regenerate the thesis figures (Chapter 4) with their branch files and a report
    Reproduce(commands::reproduce::Args),
}

fn main() {
    let cli = Cli::parse();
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
    if let Err(err) = result {
        eprintln!("error: {err:#}");
        std::process::exit(1);
    }
}
