//! `aerofdi export`: a model as C source for flight software (crates/aerofdi-ffi).

use std::path::PathBuf;

use crate::console::say;

#[derive(clap::Args)]
pub struct Args {
    /// Model file from `aerofdi fit`.
    #[arg(long)]
    pub model: PathBuf,
    /// Folder for `aerofdi_model.h` and `aerofdi_model.c` (created if missing).
    #[arg(long = "c", value_name = "DIR")]
    pub c_dir: PathBuf,
}

pub fn run(args: Args) -> anyhow::Result<()> {
    let model = aerofdi::ModelFile::read(&args.model)?;
    for path in aerofdi::export::write_c(&model, &args.model, &args.c_dir)? {
        say!("{}", path.display())?;
    }
    Ok(())
}
