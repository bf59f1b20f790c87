use clap::{Parser, Subcommand};

/// deckvib worker: runs vibration-isolation analyses.
#[derive(Parser)]
#[command(name = "deckvib-worker", version)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run one analysis offline and print its report JSON (exit 0; invalid input: exit 2).
    Analyze {
        /// Analysis kind: modal, transmissibility, nsm_sizing, nonlinear_transmissibility.
        kind: String,
        /// Input JSON file, or `-` for stdin.
        input: String,
    },
}

fn main() -> std::process::ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Command::Analyze { kind, input } => {
            let code = worker::analyze::analyze(&kind, &input, &mut std::io::stdout(), &mut std::io::stderr());
            std::process::ExitCode::from(code)
        }
    }
}
