//! One module per subcommand.

pub mod continue_cmd;
pub mod export;
pub mod plot;
pub mod problems;
pub mod random_road;
pub mod reproduce;
pub mod simulate;
pub mod sweep;
