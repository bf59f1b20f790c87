//! The checked-in OpenAPI document is the one the server generates (and serves).

use deckvib_tests::TestApp;

const REGENERATE: &str = "cargo run -p deckvib-server -- openapi > openapi/openapi.json";

#[test]
fn checked_in_openapi_document_is_current() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../openapi/openapi.json");
    let on_disk = std::fs::read_to_string(path).unwrap_or_default();
    let generated = server::openapi_json();
    assert!(
        on_disk == generated,
        "openapi/openapi.json is stale (or missing). Regenerate it with:\n    {REGENERATE}"
    );
    let doc: serde_json::Value = serde_json::from_str(&generated).unwrap();
    assert_eq!(doc["openapi"], "3.1.0");
    // Every route of the API is in the document.
    let paths = doc["paths"].as_object().unwrap();
    for p in [
        "/health",
        "/api/v1/cabins",
        "/api/v1/cabins/{id}",
        "/api/v1/cabins/{id}/revisions/{revision}",
        "/api/v1/vessels",
        "/api/v1/vessels/{id}",
        "/api/v1/vessels/{id}/revisions/{revision}",
        "/api/v1/jobs",
        "/api/v1/jobs/{id}",
        "/api/v1/jobs/{id}/cancel",
        "/api/v1/jobs/{id}/report",
    ] {
        assert!(
            paths.contains_key(p),
            "{p} missing from the OpenAPI document"
        );
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn served_document_equals_generated() {
    let app = TestApp::spawn(0).await;
    let served = app.get_json("/openapi.json").await;
    let generated: serde_json::Value = serde_json::from_str(&server::openapi_json()).unwrap();
    assert_eq!(served, generated);
    app.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn landing_page_links_the_docs() {
    let app = TestApp::spawn(0).await;
    let res = app.client.get(app.url("/")).send().await.unwrap();
    assert_eq!(res.status(), 200);
    assert!(res.headers()["content-type"]
        .to_str()
        .unwrap()
        .starts_with("text/html"));
    let body = res.text().await.unwrap();
    assert!(body.contains("/docs/") && body.contains("/openapi.json"));
    app.stop().await;
}
