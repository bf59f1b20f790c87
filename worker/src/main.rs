use clap::{Parser, Subcommand};

/// deckvib worker: claims analysis jobs from the database and runs them (default), or runs one
/// analysis offline (`analyze`).
#[derive(Parser)]
#[command(
    name = "deckvib-worker",
    version,
    args_conflicts_with_subcommands = true
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
    #[command(flatten)]
    worker: worker::WorkerArgs,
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
        Some(Command::Analyze { kind, input }) => {
            let code = worker::analyze::analyze(
                &kind,
                &input,
                &mut std::io::stdout(),
                &mut std::io::stderr(),
            );
            std::process::ExitCode::from(code)
        }
        None => {
            worker::init_tracing();
            let rt = match tokio::runtime::Runtime::new() {
                Ok(rt) => rt,
                Err(e) => {
                    eprintln!("deckvib-worker: cannot start the runtime: {e}");
                    return std::process::ExitCode::from(1);
                }
            };
            match rt.block_on(worker::run(cli.worker)) {
                Ok(()) => std::process::ExitCode::SUCCESS,
                Err(e) => {
                    tracing::error!("deckvib-worker failed: {e:#}");
                    std::process::ExitCode::from(1)
                }
            }
        }
    }
}
