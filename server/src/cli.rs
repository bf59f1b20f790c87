//! The administration commands of `deckvib-server`: API keys and organisations straight in the
//! database, for the first admin key (which the API cannot make: it needs an admin key) and
//! for scripts.

use store::{KeyId, NewKey, OrgId, Role, Store};

/// The database the command works on (the server's own flag and variable).
#[derive(Debug, Clone, clap::Args)]
pub struct DatabaseArg {
    /// Database URL: `sqlite://file` or `postgres://…` (migrated if needed).
    #[arg(
        long,
        env = "DECKVIB_DATABASE_URL",
        default_value = "sqlite://deckvib.db"
    )]
    pub database_url: String,
}

#[derive(Debug, Clone, clap::Subcommand)]
pub enum KeysCommand {
    /// Create a key and print its token (shown this once).
    Create {
        /// admin, engineer or supplier.
        #[arg(long, value_parser = parse_role)]
        role: Role,
        /// Who or what uses it (revisions made with it record this name).
        #[arg(long, default_value = "administrator")]
        name: String,
        /// A supplier key's organisation id (admin and engineer keys belong to the yard).
        #[arg(long)]
        organisation: Option<String>,
    },
    /// List keys (never their secrets).
    List,
    /// Revoke a key by id: every request with it fails from now on.
    Revoke { id: String },
}

#[derive(Debug, Clone, clap::Subcommand)]
pub enum OrganisationsCommand {
    /// Create a supplier organisation and print its id.
    Create {
        #[arg(long)]
        name: String,
    },
    /// List organisations.
    List,
}

fn parse_role(s: &str) -> Result<Role, String> {
    Role::parse(s).ok_or_else(|| format!("`{s}` is not a role: admin, engineer or supplier"))
}

async fn open(db: &DatabaseArg) -> anyhow::Result<Store> {
    Ok(Store::open(&db.database_url).await?)
}

fn time(ms: Option<i64>) -> String {
    ms.map(crate::views::rfc3339).unwrap_or_else(|| "-".into())
}

/// `deckvib-server keys …`.
pub async fn keys(db: &DatabaseArg, command: KeysCommand) -> anyhow::Result<()> {
    let store = open(db).await?;
    let out = match command {
        KeysCommand::Create {
            role,
            name,
            organisation,
        } => {
            let organisation_id = match (organisation, role) {
                (Some(o), _) => OrgId::parse(&o)
                    .ok_or_else(|| anyhow::anyhow!("`{o}` is not an organisation id"))?,
                (None, Role::Supplier) => {
                    anyhow::bail!("a supplier key needs --organisation <supplier organisation id>")
                }
                (None, _) => store::YARD,
            };
            let name = crate::auth::display_name(&name)
                .map_err(|rule| anyhow::anyhow!("--name {rule}"))?;
            let key = NewKey {
                name,
                role,
                organisation_id,
            };
            let (rec, token) = crate::auth::create_key(&store, &key)
                .await
                .map_err(|e| anyhow::anyhow!("{e}"))?;
            eprintln!(
                "created {} key `{}` ({}); the token below is shown only now:",
                rec.role.as_str(),
                rec.name,
                rec.id
            );
            println!("{token}");
            Ok(())
        }
        KeysCommand::List => {
            println!("id\trole\torganisation\tname\tcreated\tlast used\trevoked");
            for k in store.list_keys().await? {
                println!(
                    "{}\t{}\t{}\t{}\t{}\t{}\t{}",
                    k.id,
                    k.role.as_str(),
                    k.organisation_id,
                    k.name,
                    time(Some(k.created_at)),
                    time(k.last_used_at),
                    time(k.revoked_at)
                );
            }
            Ok(())
        }
        KeysCommand::Revoke { id } => {
            let kid = KeyId::parse(&id).ok_or_else(|| anyhow::anyhow!("`{id}` is not a key id"))?;
            let rec = store.revoke_key(kid).await?;
            eprintln!("revoked key `{}` ({})", rec.name, rec.id);
            Ok(())
        }
    };
    store.close().await;
    out
}

/// `deckvib-server organisations …`.
pub async fn organisations(db: &DatabaseArg, command: OrganisationsCommand) -> anyhow::Result<()> {
    let store = open(db).await?;
    let out = match command {
        OrganisationsCommand::Create { name } => {
            let name = crate::auth::display_name(&name)
                .map_err(|rule| anyhow::anyhow!("--name {rule}"))?;
            let org = store.create_organisation(&name).await?;
            println!("{}", org.id);
            Ok(())
        }
        OrganisationsCommand::List => {
            println!("id\tkind\tname\tcreated");
            for o in store.list_organisations().await? {
                println!(
                    "{}\t{}\t{}\t{}",
                    o.id,
                    o.kind.as_str(),
                    o.name,
                    time(Some(o.created_at))
                );
            }
            Ok(())
        }
    };
    store.close().await;
    out
}
