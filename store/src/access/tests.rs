use serde_json::json;

use super::*;
use crate::db::on_pool;
use crate::error::StoreError;
use crate::queue::{Outcome, RescueSettings};
use crate::records::{
    Author, Collection, JobFilter, JobId, KeyId, NewJob, NewKey, OrgId, OrgKind, Role, Scope,
    SpecId, SpecRecord, YARD,
};
use crate::{CancelOutcome, Enqueued, JobStatus, Store};

fn supplier(org: OrgId, name: &str) -> Author {
    Author {
        key_id: None,
        name: name.into(),
        role: Role::Supplier,
        organisation_id: org,
    }
}

fn ids(specs: &[SpecRecord]) -> Vec<SpecId> {
    specs.iter().map(|s| s.id).collect()
}

/// Every spec `scope` lists, page by page (`limit` each), checking that every page but the
/// last is full.
async fn all_pages(s: &Store, c: Collection, limit: i64, scope: Scope) -> Vec<SpecId> {
    let mut seen = Vec::new();
    let mut after: Option<String> = None;
    loop {
        let page = s
            .list_specs(c, after.as_deref(), limit, false, scope)
            .await
            .unwrap();
        seen.extend(ids(&page));
        if (page.len() as i64) < limit {
            return seen;
        }
        after = Some(page.last().unwrap().id.to_string());
    }
}

// One long scenario on purpose: each step reads the state the previous ones wrote (owned,
// shared, unshared, archived specs across two suppliers and the yard).
#[tokio::test]
async fn a_supplier_reads_its_own_and_shared_specs_and_writes_only_its_own() {
    let (s, _db) = crate::diag::TestDatabase::open().await;
    let a = s.create_organisation("Acme Mounts").await.unwrap();
    let b = s.create_organisation("Bolt Floors").await.unwrap();
    let (sa, sb) = (Scope::Supplier(a.id), Scope::Supplier(b.id));
    let (aa, ab) = (supplier(a.id, "acme key"), supplier(b.id, "bolt key"));

    // Cabins of both suppliers, interleaved: a's pages must step over b's rows.
    let mut mine = Vec::new();
    let mut theirs = Vec::new();
    for i in 0..3 {
        let c = s
            .create_spec(Collection::Cabin, &json!({"a": i}), a.id, &aa)
            .await
            .unwrap();
        assert_eq!((c.organisation_id, &c.author), (a.id, &aa));
        mine.push(c.id);
        for j in 0..2 {
            let c = s
                .create_spec(Collection::Cabin, &json!({"b": i, "j": j}), b.id, &ab)
                .await
                .unwrap();
            theirs.push(c.id);
        }
    }
    for limit in [1, 2, 3, 10] {
        assert_eq!(all_pages(&s, Collection::Cabin, limit, sa).await, mine);
        assert_eq!(all_pages(&s, Collection::Cabin, limit, sb).await, theirs);
    }
    assert_eq!(
        all_pages(&s, Collection::Cabin, 4, Scope::Yard).await.len(),
        9
    );

    // Vessels: the yard's, one shared with a.
    let shared = s
        .create_spec(
            Collection::Vessel,
            &json!({"v": 1}),
            YARD,
            &Author::local_engineer(),
        )
        .await
        .unwrap();
    let private = s
        .create_spec(
            Collection::Vessel,
            &json!({"v": 2}),
            YARD,
            &Author::local_engineer(),
        )
        .await
        .unwrap();
    s.share_spec(Collection::Vessel, shared.id, a.id)
        .await
        .unwrap()
        .unwrap();
    s.share_spec(Collection::Vessel, shared.id, a.id)
        .await
        .unwrap()
        .unwrap(); // idempotent
    let shares = s.list_shares(Collection::Vessel, shared.id).await.unwrap();
    assert_eq!(shares, Some(vec![a.clone()]));
    assert_eq!(
        s.list_shares(Collection::Vessel, private.id).await.unwrap(),
        Some(vec![])
    );
    assert_eq!(
        s.list_shares(Collection::Vessel, SpecId::new())
            .await
            .unwrap(),
        None
    );
    for limit in [1, 2, 10] {
        assert_eq!(
            all_pages(&s, Collection::Vessel, limit, sa).await,
            vec![shared.id]
        );
        assert!(all_pages(&s, Collection::Vessel, limit, sb)
            .await
            .is_empty());
    }
    // The yard still sees the catalogue vessel and both of its own.
    assert_eq!(
        all_pages(&s, Collection::Vessel, 1, Scope::Yard)
            .await
            .len(),
        3
    );

    let get = |c, id, scope| {
        let s = s.clone();
        async move { s.get_spec(c, id, None, scope).await.unwrap() }
    };
    assert!(get(Collection::Vessel, shared.id, sa).await.is_some());
    assert!(get(Collection::Vessel, shared.id, sb).await.is_none());
    assert!(get(Collection::Vessel, private.id, sa).await.is_none());
    assert!(get(Collection::Cabin, theirs[0], sa).await.is_none());
    assert!(get(Collection::Cabin, mine[0], sa).await.is_some());
    assert!(get(Collection::Cabin, mine[0], Scope::Yard).await.is_some());
    // A revision number of an invisible spec answers as missing too.
    assert!(s
        .get_spec(Collection::Cabin, theirs[0], Some(1), sa)
        .await
        .unwrap()
        .is_none());

    // Revisions follow reads.
    assert_eq!(
        s.list_revisions(Collection::Vessel, shared.id, sa)
            .await
            .unwrap()
            .map(|r| r.len()),
        Some(1)
    );
    assert!(s
        .list_revisions(Collection::Vessel, private.id, sa)
        .await
        .unwrap()
        .is_none());
    assert!(s
        .list_revisions(Collection::Cabin, theirs[0], sa)
        .await
        .unwrap()
        .is_none());

    // Writes: only the owner (or the yard).
    let body = json!({"v": 9});
    for (c, id) in [
        (Collection::Vessel, shared.id),
        (Collection::Cabin, theirs[0]),
    ] {
        assert!(matches!(
            s.revise_spec(c, id, &body, sa, &aa).await,
            Err(StoreError::NotFound)
        ));
        assert!(matches!(
            s.archive_spec(c, id, sa).await,
            Err(StoreError::NotFound)
        ));
    }
    let revised = s
        .revise_spec(Collection::Cabin, mine[0], &body, sa, &aa)
        .await
        .unwrap();
    assert_eq!(
        (revised.revision, revised.author.name.as_str()),
        (2, "acme key")
    );
    let by_yard = s
        .revise_spec(
            Collection::Cabin,
            theirs[0],
            &body,
            Scope::Yard,
            &Author::local_engineer(),
        )
        .await
        .unwrap();
    assert_eq!(
        by_yard.organisation_id, b.id,
        "a yard revision keeps the owner"
    );
    s.archive_spec(Collection::Cabin, mine[0], sa)
        .await
        .unwrap();
    // Archived and not writable: still NotFound (no Conflict telling it exists).
    s.archive_spec(Collection::Cabin, theirs[1], sb)
        .await
        .unwrap();
    assert!(matches!(
        s.revise_spec(Collection::Cabin, theirs[1], &body, sa, &aa)
            .await,
        Err(StoreError::NotFound)
    ));
    assert!(matches!(
        s.revise_spec(Collection::Cabin, mine[0], &body, sa, &aa)
            .await,
        Err(StoreError::Conflict(_))
    ));

    // A shared spectrum of the catalogue.
    let spectrum = SpecId::parse("00000000-0000-7000-8000-000000000101").unwrap();
    assert!(all_pages(&s, Collection::Spectrum, 5, sa).await.is_empty());
    s.share_spec(Collection::Spectrum, spectrum, a.id)
        .await
        .unwrap()
        .unwrap();
    assert_eq!(
        all_pages(&s, Collection::Spectrum, 5, sa).await,
        vec![spectrum]
    );
    assert_eq!(
        s.share_spec(Collection::Vessel, spectrum, a.id)
            .await
            .unwrap(),
        Err(ShareRefused::NoSpec)
    );

    // Sharing rules.
    assert_eq!(
        s.share_spec(Collection::Vessel, private.id, YARD)
            .await
            .unwrap(),
        Err(ShareRefused::Yard)
    );
    assert_eq!(
        s.share_spec(Collection::Vessel, private.id, OrgId::new())
            .await
            .unwrap(),
        Err(ShareRefused::NoOrganisation)
    );
    // The organisation is checked first: an unknown one with an unknown spec names it.
    assert_eq!(
        s.unshare_spec(Collection::Vessel, SpecId::new(), OrgId::new())
            .await
            .unwrap(),
        Err(ShareRefused::NoOrganisation)
    );
    assert_eq!(
        s.share_spec(Collection::Vessel, SpecId::new(), a.id)
            .await
            .unwrap(),
        Err(ShareRefused::NoSpec)
    );

    // After unsharing, the vessel is gone for a.
    s.unshare_spec(Collection::Vessel, shared.id, a.id)
        .await
        .unwrap()
        .unwrap();
    s.unshare_spec(Collection::Vessel, shared.id, a.id)
        .await
        .unwrap()
        .unwrap(); // idempotent
    assert!(get(Collection::Vessel, shared.id, sa).await.is_none());
    assert!(all_pages(&s, Collection::Vessel, 2, sa).await.is_empty());
    assert!(s
        .list_revisions(Collection::Vessel, shared.id, sa)
        .await
        .unwrap()
        .is_none());
    assert_eq!(
        s.list_shares(Collection::Vessel, shared.id).await.unwrap(),
        Some(vec![])
    );
    assert_eq!(
        s.unshare_spec(Collection::Vessel, SpecId::new(), a.id)
            .await
            .unwrap(),
        Err(ShareRefused::NoSpec)
    );
}

fn job(n: i64, org: OrgId, key: Option<&str>) -> NewJob {
    NewJob {
        kind: "modal".into(),
        input: json!({"n": n}),
        input_hash: format!("h{n}"),
        cabin_id: None,
        cabin_revision: None,
        priority: 0,
        max_attempts: 2,
        idempotency: key.map(|k| (k.to_string(), format!("request {n}"))),
        reuse_report: false,
        organisation_id: org,
    }
}

async fn list(s: &Store, scope: Scope, limit: i64) -> Vec<JobId> {
    let mut seen = Vec::new();
    let mut after = None;
    loop {
        let page = s
            .list_jobs(&JobFilter {
                after: after.clone(),
                limit,
                scope,
                ..Default::default()
            })
            .await
            .unwrap();
        seen.extend(page.iter().map(|j| j.id));
        if (page.len() as i64) < limit {
            return seen;
        }
        after = Some(page.last().unwrap().id.to_string());
    }
}

// One scenario over the same jobs (reads, pages, cancels, idempotency keys per organisation),
// hence its length.
#[tokio::test]
async fn jobs_are_seen_only_by_their_organisation_and_the_yard() {
    let (s, _db) = crate::diag::TestDatabase::open().await;
    let a = s.create_organisation("Acme Mounts").await.unwrap().id;
    let b = s.create_organisation("Bolt Floors").await.unwrap().id;
    let (sa, sb) = (Scope::Supplier(a), Scope::Supplier(b));

    // a's first job gets a report (the only job queued when the worker claims).
    let (ja, _) = s.enqueue(&job(1, a, None)).await.unwrap();
    assert_eq!(ja.organisation_id, a);
    let claimed = s.claim("w", 1, 1, 60_000).await.unwrap();
    assert_eq!(claimed[0].lease.job_id, ja.id);
    let done = s
        .finish(
            &[Outcome::Succeeded {
                lease: claimed[0].lease.clone(),
                input_hash: "h1".into(),
                report_json: r#"{"ok": true}"#.into(),
            }],
            RescueSettings {
                backoff_base_ms: 0,
                backoff_cap_ms: 0,
            },
        )
        .await
        .unwrap();
    assert_eq!(done, vec![true]);

    let mut of_a = vec![ja.id];
    let mut of_b = Vec::new();
    let mut all = vec![ja.id];
    for n in 2..8 {
        let org = [a, b, YARD][n as usize % 3];
        let (j, _) = s.enqueue(&job(n, org, None)).await.unwrap();
        all.push(j.id);
        if org == a {
            of_a.push(j.id);
        } else if org == b {
            of_b.push(j.id);
        }
    }
    for limit in [1, 2, 10] {
        assert_eq!(list(&s, sa, limit).await, of_a);
        assert_eq!(list(&s, sb, limit).await, of_b);
        assert_eq!(list(&s, Scope::Yard, limit).await, all);
    }

    assert!(s.get_job(ja.id, sa).await.unwrap().is_some());
    assert!(s.get_job(ja.id, Scope::Yard).await.unwrap().is_some());
    assert!(s.get_job(ja.id, sb).await.unwrap().is_none());
    assert!(s.get_report(ja.id, sa).await.unwrap().is_some());
    assert!(s.get_report(ja.id, Scope::Yard).await.unwrap().is_some());
    assert!(s.get_report(ja.id, sb).await.unwrap().is_none());
    assert!(s.get_report_with_input(ja.id, sa).await.unwrap().is_some());
    assert!(s.get_report_with_input(ja.id, sb).await.unwrap().is_none());

    // Cancel: another organisation's job is not found, queued or finished.
    let queued_b = of_b[0];
    assert!(matches!(
        s.cancel_job(queued_b, sa).await,
        Err(StoreError::NotFound)
    ));
    assert_eq!(
        s.get_job(queued_b, Scope::Yard)
            .await
            .unwrap()
            .unwrap()
            .status,
        JobStatus::Queued,
        "a refused cancel changes nothing"
    );
    assert!(matches!(
        s.cancel_job(queued_b, sb).await,
        Ok(CancelOutcome::Accepted(_))
    ));
    assert!(matches!(
        s.cancel_job(queued_b, sa).await,
        Err(StoreError::NotFound)
    ));
    assert!(matches!(
        s.cancel_job(queued_b, sb).await,
        Ok(CancelOutcome::AlreadyFinished(_))
    ));
    assert!(matches!(
        s.cancel_job(queued_b, Scope::Yard).await,
        Ok(CancelOutcome::AlreadyFinished(_))
    ));

    // One idempotency key, two organisations: two jobs; each replays its own.
    let (ka, ea) = s.enqueue(&job(20, a, Some("same"))).await.unwrap();
    let (kb, eb) = s.enqueue(&job(20, b, Some("same"))).await.unwrap();
    assert_eq!((ea, eb), (Enqueued::Created, Enqueued::Created));
    assert_ne!(ka.id, kb.id);
    assert_eq!(kb.organisation_id, b);
    let (ra, e) = s.enqueue(&job(20, a, Some("same"))).await.unwrap();
    assert_eq!((ra.id, e), (ka.id, Enqueued::Replayed));
    let (rb, e) = s.enqueue(&job(20, b, Some("same"))).await.unwrap();
    assert_eq!((rb.id, e), (kb.id, Enqueued::Replayed));

    // Report reuse stays within the organisation: b's job of a's input runs itself.
    let mut again = job(1, b, None);
    again.reuse_report = true;
    let (jb, _) = s.enqueue(&again).await.unwrap();
    assert_eq!((jb.status, jb.report_job_id), (JobStatus::Queued, None));
    let mut mine = job(1, a, None);
    mine.reuse_report = true;
    let (ja2, _) = s.enqueue(&mine).await.unwrap();
    assert_eq!(
        (ja2.status, ja2.report_job_id),
        (JobStatus::Succeeded, Some(ja.id))
    );
}

#[tokio::test]
async fn every_revision_records_its_author() {
    let (s, _db) = crate::diag::TestDatabase::open().await;
    let a = s.create_organisation("Acme Mounts").await.unwrap();
    let key = s
        .create_key(
            &NewKey {
                name: "acme ci".into(),
                role: Role::Supplier,
                organisation_id: a.id,
            },
            &"ab".repeat(32),
        )
        .await
        .unwrap();
    let by_key = Author {
        key_id: Some(key.id),
        name: key.name.clone(),
        role: key.role,
        organisation_id: a.id,
    };
    let c = s
        .create_spec(Collection::Cabin, &json!({"r": 1}), a.id, &by_key)
        .await
        .unwrap();
    s.revise_spec(
        Collection::Cabin,
        c.id,
        &json!({"r": 2}),
        Scope::Yard,
        &Author::local_engineer(),
    )
    .await
    .unwrap();
    // The record stands after the key is revoked.
    s.revoke_key(key.id).await.unwrap();
    let revs = s
        .list_revisions(Collection::Cabin, c.id, Scope::Supplier(a.id))
        .await
        .unwrap()
        .unwrap();
    assert_eq!(
        revs.iter()
            .map(|r| (r.revision, r.author.clone()))
            .collect::<Vec<_>>(),
        vec![(1, by_key.clone()), (2, Author::local_engineer())]
    );
    let first = s
        .get_spec(Collection::Cabin, c.id, Some(1), Scope::Yard)
        .await
        .unwrap()
        .unwrap();
    assert_eq!((first.author, first.organisation_id), (by_key, a.id));

    // The seeded catalogue: the yard's, written by the migration.
    let vessel = SpecId::parse("00000000-0000-7000-8000-000000000001").unwrap();
    let seeded = s
        .get_spec(Collection::Vessel, vessel, None, Scope::Yard)
        .await
        .unwrap()
        .unwrap();
    assert_eq!(seeded.organisation_id, YARD);
    assert_eq!(
        seeded.author,
        Author {
            key_id: None,
            name: "migration".into(),
            role: Role::Engineer,
            organisation_id: YARD,
        }
    );
}

#[tokio::test]
async fn keys_and_organisations() {
    let (s, _db) = crate::diag::TestDatabase::open().await;
    let orgs = s.list_organisations().await.unwrap();
    assert_eq!(orgs.len(), 1);
    assert_eq!(
        (orgs[0].id, orgs[0].kind, orgs[0].name.as_str()),
        (YARD, OrgKind::Yard, "yard")
    );
    let a = s.create_organisation("Acme Mounts").await.unwrap();
    assert_eq!(a.kind, OrgKind::Supplier);
    assert!(matches!(
        s.create_organisation("Acme Mounts").await,
        Err(StoreError::Conflict(_))
    ));
    assert!(matches!(
        s.create_organisation("yard").await,
        Err(StoreError::Conflict(_))
    ));
    assert_eq!(
        s.list_organisations()
            .await
            .unwrap()
            .iter()
            .map(|o| o.id)
            .collect::<Vec<_>>(),
        vec![YARD, a.id]
    );
    assert_eq!(s.get_organisation(a.id).await.unwrap(), Some(a.clone()));
    assert_eq!(s.get_organisation(OrgId::new()).await.unwrap(), None);

    let new = |name: &str, role, org| NewKey {
        name: name.into(),
        role,
        organisation_id: org,
    };
    let hash = "0123456789abcdef".repeat(4);
    let admin = s
        .create_key(&new("ops", Role::Admin, YARD), &hash)
        .await
        .unwrap();
    assert_eq!((admin.role, admin.organisation_id), (Role::Admin, YARD));
    assert_eq!((admin.last_used_at, admin.revoked_at), (None, None));
    let sup = s
        .create_key(&new("acme", Role::Supplier, a.id), &"f".repeat(64))
        .await
        .unwrap();
    for bad in [
        new("x", Role::Engineer, a.id),
        new("x", Role::Admin, a.id),
        new("x", Role::Supplier, YARD),
        new("x", Role::Supplier, OrgId::new()),
        new("x", Role::Engineer, OrgId::new()),
    ] {
        assert!(
            matches!(s.create_key(&bad, &hash).await, Err(StoreError::Invalid(_))),
            "{bad:?}"
        );
    }
    assert!(matches!(
        s.create_key(&new("x", Role::Admin, YARD), "not hex").await,
        Err(StoreError::Invalid(_))
    ));
    assert_eq!(s.count_active_keys().await.unwrap(), 2);
    assert_eq!(
        s.list_keys()
            .await
            .unwrap()
            .iter()
            .map(|k| k.id)
            .collect::<Vec<_>>(),
        vec![admin.id, sup.id]
    );
    assert_eq!(s.get_key(sup.id).await.unwrap(), Some(sup.clone()));

    let (rec, stored) = s.key_secret(admin.id).await.unwrap().unwrap();
    assert_eq!((rec, stored), (admin.clone(), hash.clone()));
    assert!(s.key_secret(KeyId::new()).await.unwrap().is_none());

    let revoked = s.revoke_key(admin.id).await.unwrap();
    let at = revoked.revoked_at.expect("revoked");
    let (seen, _) = s.key_secret(admin.id).await.unwrap().unwrap();
    assert_eq!(seen.revoked_at, Some(at), "the revocation is seen at once");
    tokio::time::sleep(std::time::Duration::from_millis(3)).await;
    assert_eq!(s.revoke_key(admin.id).await.unwrap().revoked_at, Some(at));
    assert!(matches!(
        s.revoke_key(KeyId::new()).await,
        Err(StoreError::NotFound)
    ));
    assert_eq!(s.count_active_keys().await.unwrap(), 1);

    for (at, expect) in [(100, 100), (50, 100), (200, 200)] {
        s.touch_key(sup.id, at).await.unwrap();
        let (k, _) = s.key_secret(sup.id).await.unwrap().unwrap();
        assert_eq!(k.last_used_at, Some(expect));
    }
    s.touch_key(KeyId::new(), 1).await.unwrap();
}

#[tokio::test]
async fn the_schema_itself_refuses_keys_and_owners_that_break_the_rules() {
    // Writes that bypass the store's statements: the constraints and triggers of the
    // access migration refuse them on both backends.
    let (s, _db) = crate::diag::TestDatabase::open().await;
    let a = s.create_organisation("Acme Mounts").await.unwrap().id;
    let key = |role: &str, org: String| {
        format!(
            "INSERT INTO api_keys (id, organisation_id, role, name, secret_sha256, created_at) \
             VALUES ('{}', '{org}', '{role}', 'k', '{}', 1)",
            KeyId::new(),
            "a".repeat(64)
        )
    };
    let spec = |org: OrgId| {
        format!(
            "INSERT INTO specs (id, collection, organisation_id, latest_revision, created_at, \
             updated_at) VALUES ('{}', 'cabin', '{org}', 1, 1, 1)",
            SpecId::new()
        )
    };
    let job = |org: OrgId| {
        format!(
            "INSERT INTO jobs (id, kind, status, input, input_hash, max_attempts, run_at, \
             created_at, organisation_id) VALUES ('{}', 'modal', 'queued', '{{}}', 'h', 1, 1, \
             1, '{org}')",
            JobId::new()
        )
    };
    let refused = [
        key("engineer", a.to_string()),
        key("supplier", YARD.to_string()),
        key("supplier", OrgId::new().to_string()),
        spec(OrgId::new()),
        job(OrgId::new()),
        "INSERT INTO organisations (id, name, kind, created_at) \
         VALUES ('01937c1e-8f2a-7cc1-9a53-2f0d8e0e4b11', 'second yard', 'yard', 1)"
            .to_string(),
    ];
    for statement in refused {
        let done = on_pool!(s, writer, |pool, _sql| {
            sqlx::query(&statement).execute(pool).await.map(|_| ())
        });
        assert!(done.is_err(), "accepted: {statement}");
    }
    // The same statements with rows that keep the rules pass.
    for statement in [
        key("supplier", a.to_string()),
        key("admin", YARD.to_string()),
        spec(a),
        job(a),
    ] {
        on_pool!(s, writer, |pool, _sql| {
            sqlx::query(&statement).execute(pool).await.unwrap();
        });
    }
    assert_eq!(s.count_active_keys().await.unwrap(), 2);
}

/// The backend's migrations before the access migration, from a copy of its directory.
async fn migrations_before_access(postgres: bool) -> (sqlx::migrate::Migrator, tempfile::TempDir) {
    let src = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(if postgres {
        "../migrations/postgres"
    } else {
        "../migrations"
    });
    let dir = tempfile::tempdir().unwrap();
    for entry in std::fs::read_dir(&src).unwrap() {
        let path = entry.unwrap().path();
        let name = path.file_name().unwrap().to_string_lossy().to_string();
        if path.is_file() && name.ends_with(".sql") && name.as_str() < "20261220000005" {
            std::fs::copy(&path, dir.path().join(&name)).unwrap();
        }
    }
    let m = sqlx::migrate::Migrator::new(dir.path()).await.unwrap();
    assert!(m.iter().count() >= 3);
    (m, dir)
}

/// Rows as the previous schema held them: a cabin with two revisions, a job with an
/// idempotency key.
const OLD_ROWS: &str = "
    INSERT INTO specs (id, collection, latest_revision, created_at, updated_at)
    VALUES ('01937c1e-8f2a-7cc1-9a53-2f0d8e0e4b11', 'cabin', 2, 1, 2);
    INSERT INTO spec_revisions (spec_id, revision, body, created_at)
    VALUES ('01937c1e-8f2a-7cc1-9a53-2f0d8e0e4b11', 1, '{\"r\": 1}', 1),
           ('01937c1e-8f2a-7cc1-9a53-2f0d8e0e4b11', 2, '{\"r\": 2}', 2);
    INSERT INTO jobs (id, kind, status, input, input_hash, max_attempts, run_at, created_at,
                      idempotency_key, request_hash)
    VALUES ('01937c20-1b4e-7d2a-8f11-6a0c3d9e2f70', 'modal', 'queued', '{}', 'h', 3, 1, 1,
            'old-key', 'request 7');
";

#[tokio::test]
async fn the_access_migration_gives_existing_rows_to_the_yard() {
    let db = crate::diag::TestDatabase::create().await;
    let (old, _dir) = migrations_before_access(db.is_postgres()).await;
    if db.is_postgres() {
        let pool = sqlx::PgPool::connect(&db.url).await.unwrap();
        old.run(&pool).await.unwrap();
        sqlx::raw_sql(OLD_ROWS).execute(&pool).await.unwrap();
        pool.close().await;
    } else {
        use std::str::FromStr;
        let opts = sqlx::sqlite::SqliteConnectOptions::from_str(&db.url)
            .unwrap()
            .create_if_missing(true)
            .foreign_keys(true);
        let pool = sqlx::SqlitePool::connect_with(opts).await.unwrap();
        old.run(&pool).await.unwrap();
        sqlx::raw_sql(OLD_ROWS).execute(&pool).await.unwrap();
        pool.close().await;
    }
    let s = Store::open(&db.url).await.unwrap();
    let a = s.create_organisation("Acme Mounts").await.unwrap().id;

    let cabin = SpecId::parse("01937c1e-8f2a-7cc1-9a53-2f0d8e0e4b11").unwrap();
    let rec = s
        .get_spec(Collection::Cabin, cabin, None, Scope::Yard)
        .await
        .unwrap()
        .expect("the cabin survives");
    assert_eq!((rec.organisation_id, rec.revision), (YARD, 2));
    assert_eq!(
        rec.author,
        Author::local_engineer(),
        "earlier writes were the local engineer's"
    );
    assert!(s
        .get_spec(Collection::Cabin, cabin, None, Scope::Supplier(a))
        .await
        .unwrap()
        .is_none());
    s.revise_spec(
        Collection::Cabin,
        cabin,
        &json!({"r": 3}),
        Scope::Yard,
        &Author::local_engineer(),
    )
    .await
    .unwrap();

    let old_job = JobId::parse("01937c20-1b4e-7d2a-8f11-6a0c3d9e2f70").unwrap();
    let j = s.get_job(old_job, Scope::Yard).await.unwrap().unwrap();
    assert_eq!(j.organisation_id, YARD);
    assert!(s
        .get_job(old_job, Scope::Supplier(a))
        .await
        .unwrap()
        .is_none());
    // The stored key became the yard's: a replay finds the job, another organisation's
    // use of the same key makes its own.
    let (r, e) = s.enqueue(&job(7, YARD, Some("old-key"))).await.unwrap();
    assert_eq!((r.id, e), (old_job, Enqueued::Replayed));
    let (n, e) = s.enqueue(&job(7, a, Some("old-key"))).await.unwrap();
    assert_eq!(e, Enqueued::Created);
    assert_ne!(n.id, old_job);
}
