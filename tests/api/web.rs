//! The web forms' files: served from the binary with their types and ETags, no CDN, and the
//! page names only what it serves itself (the browser test in web/tests/ drives the forms).

use deckvib_tests::TestApp;

#[tokio::test]
async fn the_forms_and_their_assets_are_served_from_the_binary() {
    let app = TestApp::spawn(0).await;
    let page = app.get("/").await;
    assert_eq!(page.status(), 200);
    assert!(page.headers()["content-type"]
        .to_str()
        .unwrap()
        .starts_with("text/html"));
    let csp = page.headers()["content-security-policy"]
        .to_str()
        .unwrap()
        .to_string();
    assert!(csp.contains("default-src 'self'"), "{csp}");
    let html = page.text().await.unwrap();
    // Every script and stylesheet is ours, and each one is served; so is every module the
    // forms' script imports (`app.js` is an ES module importing the vendored openapi-fetch).
    let mut refs: Vec<String> = html
        .split(['"', '\''])
        .filter(|s| s.starts_with("/assets/"))
        .map(str::to_string)
        .collect();
    let script = app.get("/assets/app.js").await.text().await.unwrap();
    let imports: Vec<String> = script
        .split("from \"./")
        .skip(1)
        .filter_map(|s| s.split('"').next())
        .map(|m| format!("/assets/{m}"))
        .collect();
    assert!(
        imports.contains(&"/assets/vendor/openapi-fetch.js".to_string()),
        "{imports:?}"
    );
    refs.extend(imports);
    assert!(refs.len() >= 5, "{refs:?}");
    assert!(
        !html.contains("https://") && !html.contains("http://"),
        "no outside URL"
    );
    for r in &refs {
        let res = app.get(r).await;
        assert_eq!(res.status(), 200, "{r}");
        let ctype = res.headers()["content-type"].to_str().unwrap().to_string();
        assert!(
            ctype.starts_with(if r.ends_with(".css") {
                "text/css"
            } else if r.ends_with(".svg") {
                "image/svg+xml"
            } else {
                "text/javascript"
            }),
            "{r}: {ctype}"
        );
        let tag = res.headers()["etag"].to_str().unwrap().to_string();
        assert!(!res.bytes().await.unwrap().is_empty());
        // Unchanged since the last visit: 304, no body.
        let again = reqwest::Client::new()
            .get(app.url(r))
            .header("if-none-match", &tag)
            .send()
            .await
            .unwrap();
        assert_eq!(again.status(), 304, "{r}");
    }
    let missing = app.get("/assets/nothing.js").await;
    assert_eq!(missing.status(), 404);
    assert_eq!(
        missing.headers()["content-type"],
        "application/problem+json"
    );
    app.stop().await;
}
