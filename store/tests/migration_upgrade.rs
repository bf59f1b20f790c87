//! A database made by the first schema survives the upgrade: the migration that widens the
//! spec collections rebuilds `specs` under foreign keys, so rows and the references to them
//! (revisions, jobs) must come through, and the new collection must be accepted afterwards.

use std::str::FromStr;

use sqlx::migrate::Migrate;
use sqlx::sqlite::SqliteConnectOptions;
use sqlx::{ConnectOptions, Connection};
use store::{Author, Collection, Scope, SpecId, Store, MIGRATOR, YARD};

#[tokio::test]
async fn first_schema_upgrades_with_rows_and_references_intact() {
    let dir = tempfile::tempdir().unwrap();
    let url = format!("sqlite://{}", dir.path().join("old.db").display());
    let mut conn = SqliteConnectOptions::from_str(&url)
        .unwrap()
        .create_if_missing(true)
        .foreign_keys(true)
        .connect()
        .await
        .unwrap();
    conn.ensure_migrations_table().await.unwrap();
    let first = MIGRATOR.iter().next().expect("a first migration");
    assert!(
        MIGRATOR.iter().count() >= 2,
        "the upgrade needs a later migration"
    );
    conn.apply(first).await.unwrap();

    let cabin_id = "01937c1e-8f2a-7cc1-9a53-2f0d8e0e4b11";
    let job_id = "01937c20-1b4e-7d2a-8f11-6a0c3d9e2f70";
    let body = r#"{"mass_kg": 4000.0}"#;
    sqlx::query("INSERT INTO specs (id, collection, latest_revision, created_at, updated_at) VALUES (?1, 'cabin', 2, 1, 2)")
        .bind(cabin_id)
        .execute(&mut conn)
        .await
        .unwrap();
    for rev in [1, 2] {
        sqlx::query("INSERT INTO spec_revisions (spec_id, revision, body, created_at) VALUES (?1, ?2, ?3, ?2)")
            .bind(cabin_id)
            .bind(rev)
            .bind(body)
            .execute(&mut conn)
            .await
            .unwrap();
    }
    sqlx::query("INSERT INTO jobs (id, kind, status, input, input_hash, cabin_id, cabin_revision, max_attempts, run_at, created_at) VALUES (?1, 'modal', 'queued', '{}', 'h', ?2, 2, 3, 1, 1)")
        .bind(job_id)
        .bind(cabin_id)
        .execute(&mut conn)
        .await
        .unwrap();
    conn.close().await.unwrap();

    // The rest of the migrations, as the service applies them at start-up.
    let store = Store::open(&url).await.unwrap();
    let sid = SpecId::parse(cabin_id).unwrap();
    let cabin = store
        .get_spec(Collection::Cabin, sid, Some(1), Scope::Yard)
        .await
        .unwrap()
        .expect("the cabin survives");
    assert_eq!(cabin.latest_revision, 2);
    assert_eq!(cabin.body, serde_json::json!({"mass_kg": 4000.0}));
    let job = store
        .get_job(store::JobId::parse(job_id).unwrap(), Scope::Yard)
        .await
        .unwrap()
        .expect("the job survives");
    assert_eq!(job.cabin_id, Some(sid));
    assert_eq!(job.cabin_revision, Some(2));
    let spectrum = store
        .create_spec(
            Collection::Spectrum,
            &serde_json::json!({"name": "sea", "kind": "jonswap", "hs_m": 2.0, "tp_s": 8.0}),
            YARD,
            &Author::local_engineer(),
        )
        .await
        .unwrap();
    assert_eq!(spectrum.revision, 1);
    store.close().await;

    // Every reference still resolves after the rebuild.
    let mut conn = SqliteConnectOptions::from_str(&url)
        .unwrap()
        .connect()
        .await
        .unwrap();
    let broken: Vec<(String,)> = sqlx::query_as("SELECT \"table\" FROM pragma_foreign_key_check")
        .fetch_all(&mut conn)
        .await
        .unwrap();
    assert!(broken.is_empty(), "dangling references: {broken:?}");
    conn.close().await.unwrap();
}

/// The embedded migrations (build.rs) are what sqlx's folder resolver makes of the folders,
/// the resolver `sqlx::migrate!` used when it recorded the checksums of existing databases: a
/// difference would make every existing database refuse to open ("migration was modified").
#[tokio::test]
async fn embedded_migrations_are_what_sqlx_reads_from_the_folders() {
    use store::PG_MIGRATOR;
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../migrations");
    for (embedded, dir) in [
        (&*MIGRATOR, root.clone()),
        (&*PG_MIGRATOR, root.join("postgres")),
    ] {
        let folder = sqlx::migrate::Migrator::new(dir.as_path()).await.unwrap();
        let facts = |m: &sqlx::migrate::Migrator| -> Vec<String> {
            m.iter()
                .map(|m| {
                    format!(
                        "{} {:?} {:?} {} {:02x?}",
                        m.version, m.description, m.migration_type, m.no_tx, m.checksum
                    )
                })
                .collect()
        };
        assert!(folder.iter().count() >= 4, "{}", dir.display());
        assert_eq!(facts(embedded), facts(&folder), "{}", dir.display());
    }
}
