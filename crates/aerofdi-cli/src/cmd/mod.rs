//! One module per subcommand.

pub mod convert;
pub mod fit;
pub mod inspect;
