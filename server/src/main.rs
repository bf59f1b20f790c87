use clap::{Parser, Subcommand};

/// deckvib-server: the HTTP API with an in-process worker pool. Every flag can also be set in
/// the environment (`DECKVIB_…`, shown in `--help`).
#[derive(Parser)]
#[command(
    name = "deckvib-server",
    version,
    args_conflicts_with_subcommands = true
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
    #[command(flatten)]
    config: server::Config,
}

#[derive(Subcommand)]
enum Command {
    /// Print the OpenAPI 3.1 document (regenerate the checked-in copy with
    /// `cargo run -p deckvib-server -- openapi > openapi/openapi.json`).
    Openapi,
}

#[tokio::main]
async fn main() -> std::process::ExitCode {
    let cli = Cli::parse();
    if let Some(Command::Openapi) = cli.command {
        print!("{}", server::openapi_json());
        return std::process::ExitCode::SUCCESS;
    }
    worker::init_tracing();
    match server::run(cli.config).await {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            tracing::error!("deckvib-server failed: {e:#}");
            std::process::ExitCode::from(1)
        }
    }
}
