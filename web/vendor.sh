#!/usr/bin/env bash
# Copies the pinned Vega builds and openapi-fetch's ESM build (package-lock.json) into
# server/assets/vendor/, which the server embeds and serves at /assets/vendor/ (no CDN); app.js
# imports ./vendor/openapi-fetch.js by relative path. Run after changing a version here;
# commit the copied files. The checked-in copies are what a fresh clone serves: building the
# server never needs npm.
set -euo pipefail
cd "$(dirname "$0")"
npm ci --no-audit --no-fund >/dev/null
out=../server/assets/vendor
for p in vega vega-lite vega-embed; do
    cp "node_modules/$p/build/$p.min.js" "$out/$p.min.js"
done
cp node_modules/openapi-fetch/dist/index.mjs "$out/openapi-fetch.js"
# vega's package carries no LICENSE file; the three are BSD-3-Clause, openapi-fetch is MIT
# (package.json says so).
node -e 'for (const p of ["vega","vega-lite","vega-embed","openapi-fetch"]) { const j = require(`./node_modules/${p}/package.json`); console.log(`${p} ${j.version} ${j.license} ${j.homepage || ""}`) }' > "$out/VERSIONS"
(cd "$out" && sha256sum ./*.js > SHA256SUMS)
cat "$out/VERSIONS"
