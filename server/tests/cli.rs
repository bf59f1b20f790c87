//! `deckvib-server keys …` and `organisations …` as an administrator types them, and the
//! refusal to serve a non-loopback address without keys.

use std::process::Command;

fn server(db: &str, args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_deckvib-server"))
        .args(args)
        .env("DECKVIB_DATABASE_URL", db)
        .env_remove("DECKVIB_BIND")
        .output()
        .expect("deckvib-server runs")
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

#[test]
fn keys_and_organisations_from_the_command_line() {
    let dir = tempfile::tempdir().unwrap();
    let db = format!("sqlite://{}", dir.path().join("cli.db").display());

    // Without keys, a server on every interface refuses at once and says what to do.
    let refused = server(&db, &["--bind", "0.0.0.0:0", "--workers", "0"]);
    assert_eq!(refused.status.code(), Some(1), "{}", text(&refused.stderr));
    assert!(
        text(&refused.stderr).contains("keys create --role admin"),
        "{}",
        text(&refused.stderr)
    );

    let admin = server(
        &db,
        &["keys", "create", "--role", "admin", "--name", "first admin"],
    );
    assert!(admin.status.success(), "{}", text(&admin.stderr));
    let token = text(&admin.stdout).trim().to_string();
    assert!(token.starts_with("dvk_") && token.len() == 101, "{token}");
    assert!(text(&admin.stderr).contains("shown only now"));

    let org = server(
        &db,
        &["organisations", "create", "--name", "mount supplier"],
    );
    assert!(org.status.success(), "{}", text(&org.stderr));
    let org_id = text(&org.stdout).trim().to_string();
    let dup = server(
        &db,
        &["organisations", "create", "--name", "mount supplier"],
    );
    assert_eq!(dup.status.code(), Some(1), "a duplicate name is refused");

    let no_org = server(&db, &["keys", "create", "--role", "supplier"]);
    assert_eq!(no_org.status.code(), Some(1));
    assert!(text(&no_org.stderr).contains("--organisation"));
    let bad_role = server(&db, &["keys", "create", "--role", "root"]);
    assert_eq!(
        bad_role.status.code(),
        Some(2),
        "clap refuses an unknown role"
    );

    let supplier = server(
        &db,
        &[
            "keys",
            "create",
            "--role",
            "supplier",
            "--name",
            "portal",
            "--organisation",
            &org_id,
        ],
    );
    assert!(supplier.status.success(), "{}", text(&supplier.stderr));

    let list = server(&db, &["keys", "list"]);
    let listing = text(&list.stdout);
    assert!(
        listing.contains("first admin") && listing.contains("portal"),
        "{listing}"
    );
    assert!(!listing.contains(&token[37..]), "no secret is ever listed");
    let portal_id = listing
        .lines()
        .find(|l| l.contains("portal"))
        .and_then(|l| l.split('\t').next())
        .unwrap()
        .to_string();
    let revoke = server(&db, &["keys", "revoke", &portal_id]);
    assert!(revoke.status.success(), "{}", text(&revoke.stderr));
    let after = text(&server(&db, &["keys", "list"]).stdout);
    let row = after.lines().find(|l| l.contains("portal")).unwrap();
    assert!(
        !row.ends_with("\t-"),
        "the revocation time is listed: {row}"
    );
}
