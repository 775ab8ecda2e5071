//! One module per subcommand.

pub mod demo;
pub mod evaluate;
pub mod fit;
pub mod inject;
pub mod monitor;
pub mod simulate;
