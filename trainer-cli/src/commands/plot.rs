//! `trainer-cli plot`.

use anyhow::Result;

use crate::cli::PlotArgs;

pub fn run(args: PlotArgs) -> Result<()> {
    let (svg, png) =
        crate::report::curves::training_curves(&args.runs, args.out.as_deref(), args.window)?;
    println!("wrote {} and {}", svg.display(), png.display());
    Ok(())
}
