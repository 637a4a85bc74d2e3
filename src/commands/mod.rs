//! One module per subcommand.

pub mod continue_cmd;
pub mod problems;
pub mod simulate;
pub mod sweep;
