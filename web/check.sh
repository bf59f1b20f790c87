#!/usr/bin/env bash
# Checks that the web forms' committed build output is current (scripts/test.sh runs it before
# the browser test; it fails the run):
#   1. web/src/api.d.ts is what openapi-typescript generates from openapi/openapi.json now: the
#      contract did not change without the forms being rebuilt against it;
#   2. web/src/app.ts type-checks (strict) against those types, and compiling it gives exactly
#      the committed server/assets/app.js;
#   3. the vendored files match server/assets/vendor/SHA256SUMS.
# Regenerate with:  (cd web && npx openapi-typescript ../openapi/openapi.json -o src/api.d.ts
#                    && npx tsc -p tsconfig.json)
# One line per check; exits non-zero on the first stale or failing one.
set -euo pipefail
cd "$(dirname "$0")"
# Dependencies from the lock file, unless they are there already (at the locked versions).
if ! npm ls --no-audit --no-fund openapi-typescript typescript openapi-fetch >/dev/null 2>&1; then
    npm ci --no-audit --no-fund --loglevel=error >/dev/null
fi
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT

node_modules/.bin/openapi-typescript ../openapi/openapi.json -o "$tmp/api.d.ts" >/dev/null 2>&1 ||
    { echo "web check: FAILED generating types from openapi/openapi.json"; exit 1; }
if diff -q src/api.d.ts "$tmp/api.d.ts" >/dev/null; then
    echo "web check: ok      web/src/api.d.ts is current with openapi/openapi.json"
else
    diff -u src/api.d.ts "$tmp/api.d.ts" | head -40 || true
    echo "web check: FAILED  web/src/api.d.ts is stale: the contract changed; regenerate it and rebuild the forms"
    exit 1
fi

if node_modules/.bin/tsc -p tsconfig.json --outDir "$tmp/out" >"$tmp/tsc.log" 2>&1; then
    echo "web check: ok      web/src/app.ts type-checks (strict) against the generated types"
else
    cat "$tmp/tsc.log"
    echo "web check: FAILED  web/src/app.ts does not type-check"
    exit 1
fi
if diff -q ../server/assets/app.js "$tmp/out/app.js" >/dev/null; then
    echo "web check: ok      server/assets/app.js is the committed output of web/src/app.ts"
else
    diff -u ../server/assets/app.js "$tmp/out/app.js" | head -40 || true
    echo "web check: FAILED  server/assets/app.js is stale: run tsc -p web/tsconfig.json and commit it"
    exit 1
fi

if (cd ../server/assets/vendor && sha256sum --quiet -c SHA256SUMS); then
    echo "web check: ok      server/assets/vendor/ matches SHA256SUMS"
else
    echo "web check: FAILED  server/assets/vendor/ does not match SHA256SUMS (run web/vendor.sh)"
    exit 1
fi
