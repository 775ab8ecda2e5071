//! One module per subcommand.

pub mod fit;
pub mod inject;
pub mod monitor;
