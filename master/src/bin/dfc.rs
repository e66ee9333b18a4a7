//! `dfc`: the command line of the digital flight control suite.
//!
//! For now: `dfc case-study --fmus DIR --out DIR` (the F-4E study over the
//! FMU variants that `cargo xtask case-study` packages) and `dfc info FMU`.

use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::{Parser, Subcommand};

#[derive(Parser)]
#[command(name = "dfc", about = "Digital flight control co-simulation")]
struct Cli {
    #[command(subcommand)]
    command: Cmd,
}

#[derive(Subcommand)]
enum Cmd {
    /// Run the F-4E case study: three laws x four converter wordlengths x
    /// step and doublet; write CSVs and summary.md, print the summary.
    CaseStudy {
        /// Folder with the case-study FMUs (`cargo xtask case-study` makes it).
        #[arg(long, default_value = "target/fmu/case-study")]
        fmus: PathBuf,
        /// Output folder.
        #[arg(long, default_value = "target/case-study")]
        out: PathBuf,
    },
    /// Print what an FMU declares: name, GUID, variables.
    Info {
        /// The `.fmu` file.
        fmu: PathBuf,
    },
}

fn main() -> Result<()> {
    match Cli::parse().command {
        Cmd::CaseStudy { fmus, out } => {
            let (analyses, results) =
                master::case_study::run(&fmus, &out, (1.0, 10.0)).map_err(anyhow::Error::msg)?;
            let text = master::case_study::summary(&analyses, &results);
            let path = out.join("summary.md");
            std::fs::write(&path, &text).with_context(|| format!("writing {}", path.display()))?;
            println!("{text}\nCSV files and summary.md are in {}", out.display());
        }
        Cmd::Info { fmu } => {
            let f = master::import::Fmu::open(&fmu)?;
            let d = &f.description;
            println!(
                "{} ({})\nGUID {}",
                d.model_name,
                d.description.as_deref().unwrap_or(""),
                d.guid
            );
            for v in &d.model_variables {
                println!(
                    "  {:>5}  {:<24} {:<10} {}",
                    v.value_reference,
                    v.name,
                    v.causality.as_str(),
                    v.description.as_deref().unwrap_or("")
                );
            }
        }
    }
    Ok(())
}
