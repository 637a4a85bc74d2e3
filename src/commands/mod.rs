//! One module per subcommand.

pub mod problems;
