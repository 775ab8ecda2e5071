//! One module per subcommand.

pub mod convert;
pub mod crossval;
pub mod demo;
pub mod evaluate;
pub mod export;
pub mod fit;
pub mod inject;
pub mod inspect;
pub mod monitor;
pub mod simulate;
