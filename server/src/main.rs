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
    /// Manage API keys in the database (works while a server runs; a server started without
    /// keys goes on serving the local engineer until it is restarted).
    Keys {
        #[command(flatten)]
        db: server::cli::DatabaseArg,
        #[command(subcommand)]
        command: server::cli::KeysCommand,
    },
    /// Manage supplier organisations in the database.
    Organisations {
        #[command(flatten)]
        db: server::cli::DatabaseArg,
        #[command(subcommand)]
        command: server::cli::OrganisationsCommand,
    },
}

#[tokio::main]
async fn main() -> std::process::ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Some(Command::Openapi) => {
            print!("{}", server::openapi_json());
            return std::process::ExitCode::SUCCESS;
        }
        Some(Command::Keys { db, command }) => server::cli::keys(&db, command).await,
        Some(Command::Organisations { db, command }) => {
            server::cli::organisations(&db, command).await
        }
        None => {
            worker::init_tracing();
            server::run(cli.config).await
        }
    };
    match result {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("deckvib-server: {e:#}");
            std::process::ExitCode::from(1)
        }
    }
}
