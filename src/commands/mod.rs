//! One module per subcommand.

pub mod continue_cmd;
pub mod continue_codim2;
pub mod continue_cycles;
pub mod continue_family;
pub mod continue_forced;
pub mod continue_from;
pub mod continue_homoclinic;
pub mod continue_slow_flow;
pub mod continue_switch;
pub mod explore;
pub mod export;
pub mod plot;
pub mod problems;
pub mod random_road;
pub mod reproduce;
pub mod simulate;
pub mod simulate_flow;
pub mod sweep;
