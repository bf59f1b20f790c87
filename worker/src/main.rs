use clap::{Parser, Subcommand};

/// deckvib worker: claims analysis jobs from the database and runs them (default), runs one
/// analysis offline (`analyze`), or checks a design for approval (`check`).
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
    /// Design-approval check of a design file, the input of an `approval_check` job (`cabin`,
    /// `vessel`, `use`, and the kind's optional fields): exit 0 on pass, 1 on fail, 2 on
    /// invalid input. Offline unless `--server` is given.
    Check {
        /// Design file (JSON).
        design: String,
        /// Run the check as a job of this deckvib server (e.g. `http://localhost:8080`).
        #[arg(long, value_name = "URL")]
        server: Option<String>,
        /// With `--server`: the API key of a server that requires keys.
        #[arg(
            long,
            env = "DECKVIB_API_KEY",
            value_name = "KEY",
            hide_env_values = true
        )]
        api_key: Option<String>,
        /// With `--server`: seconds to wait for the job to finish.
        #[arg(long, value_name = "SECONDS", default_value_t = 300)]
        timeout: u64,
        /// `text`: verdict, one line per finding, the rule set used; `json`: the report JSON.
        #[arg(long, value_enum, default_value_t = worker::check::Format::Text)]
        format: worker::check::Format,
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
        Some(Command::Check {
            design,
            server,
            api_key,
            timeout,
            format,
        }) => {
            let opts = worker::check::CheckOptions {
                design,
                server,
                api_key,
                timeout: std::time::Duration::from_secs(timeout),
                format,
            };
            let code = worker::check::check(&opts, &mut std::io::stdout(), &mut std::io::stderr());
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
