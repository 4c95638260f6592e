//! `glint compare A B`: the course grader's comparison of two images. Exit status 0 when the
//! first is within the grader's bar of the second, 1 when not, 2 when they cannot be compared.

use super::console::{errln, outln};
use clap::Args;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// `compare`'s arguments.
#[derive(Args, Debug)]
pub struct CompareArgs {
    /// Your render (PNG, JPEG, PPM, TGA or BMP).
    pub image: PathBuf,
    /// The reference (the course's references are PNG and JPEG).
    pub reference: PathBuf,
    /// Also write a heat map of where they differ (grey within 8 levels, red beyond); it may
    /// not be either input.
    #[arg(long, value_name = "FILE")]
    pub diff: Option<PathBuf>,
}

/// Runs the comparison and gives the exit status.
pub fn run(args: &CompareArgs) -> ExitCode {
    match compare(args) {
        Ok(true) => ExitCode::SUCCESS,
        Ok(false) => ExitCode::from(1),
        Err(msg) => {
            errln!("glint: error: {msg}");
            ExitCode::from(2)
        }
    }
}

fn compare(args: &CompareArgs) -> Result<bool, String> {
    if let Some(d) = &args.diff {
        for input in [&args.image, &args.reference] {
            if d == input || glint::output::same_file(d, input) {
                return Err(format!(
                    "the difference image '{}' would overwrite the input '{}'",
                    d.display(),
                    input.display()
                ));
            }
        }
        glint::output::ImageFormat::from_path(d).map_err(|e| e.to_string())?;
    }
    let load = |p: &Path| {
        image::open(p)
            .map(|i| i.to_rgb8())
            .map_err(|e| format!("cannot read '{}': {e}", p.display()))
    };
    let (a, b) = (load(&args.image)?, load(&args.reference)?);
    let c = glint::compare::compare(&a, &b)?;
    let passed = c.percent_over(8) <= 0.5;
    outln!(
        "{} pixels; share differing by more than 0 / 1 / 2 / 8 levels: {:.3}% / {:.3}% / {:.3}% / {:.3}%; largest difference {}",
        c.pixels(),
        c.percent_over(0),
        c.percent_over(1),
        c.percent_over(2),
        c.percent_over(8),
        c.max_difference()
    );
    outln!(
        "course grader's bar (at most 0.5% of pixels more than 8 levels off): {}",
        if passed { "passed" } else { "failed" }
    );
    if let Some(path) = &args.diff {
        let picture = glint::compare::difference_image(&a, &b, 8);
        glint::output::write_rgb8(picture.as_raw(), picture.width(), picture.height(), path)
            .map_err(|e| e.to_string())?;
    }
    Ok(passed)
}
