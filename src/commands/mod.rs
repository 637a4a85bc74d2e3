//! One module per subcommand.

pub mod continue_cmd;
pub mod problems;
pub mod random_road;
pub mod simulate;
pub mod sweep;
