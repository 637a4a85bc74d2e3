//! One module per subcommand.

pub mod continue_cmd;
pub mod problems;
