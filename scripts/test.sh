#!/usr/bin/env bash
# Runs every test of deckvib: unit, validation, end-to-end, and the OpenAPI 3.1 validation of
# the checked-in document. Installs what the tests need (quietly; tolerates it being there).
#
# Two passes: everything on SQLite (the default backend), then the store's tests and the
# end-to-end suite again on PostgreSQL, plus the PostgreSQL-only scale tests (chaos, NOTIFY
# pick-up). The PostgreSQL pass uses the server of DECKVIB_TEST_POSTGRES_URL (default: the
# local one every project machine and CI run, postgres://postgres@127.0.0.1:5432/postgres);
# each test makes and drops its own database. DECKVIB_SKIP_POSTGRES=1 skips that pass, loudly.
set -euo pipefail
cd "$(dirname "$0")/.."
export SQLX_OFFLINE=true
log="$(mktemp)"
pglog="$(mktemp)"
browserlog="$(mktemp)"
artifacts="$(mktemp)"
timings="$(mktemp)"
target="${CARGO_TARGET_DIR:-target}"
trap 'rm -f "$log" "$pglog" "$browserlog" "$artifacts" "$timings" "${installlog:-}"' EXIT
# Where the time goes (BENCHMARKS.md, "CI"): each section's wall-clock seconds, printed at the end.
section_start=$(date +%s)
section() { # section NAME: closes the running section under NAME
    local now; now=$(date +%s)
    printf '%-44s %5d s\n' "$1" $((now - section_start)) >> "$timings"
    section_start=$now
}

# ---- the tools the later sections need, installed in the background while cargo builds --------
# Each install is skipped when what it installs is there: a Python venv with the contract
# tools (openapi-spec-validator, openapi-python-client, schemathesis, pinned) under target/,
# and for the browser test Debian's chromium and node and the npm packages of web/.
venv="$target/openapi-venv"
installlog="$(mktemp)"
apt_install() {
    command -v apt-get >/dev/null || return 1
    apt-get update -qq >/dev/null 2>&1 || true
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "$@" >/dev/null 2>&1
}
install_tools() {
    set -e
    if [ ! -x "$venv/bin/python" ]; then
        command -v python3 >/dev/null || apt_install python3 python3-venv
        python3 -m venv "$venv" >/dev/null 2>&1 || { rm -rf "$venv"; apt_install python3-venv && python3 -m venv "$venv"; }
    fi
    "$venv/bin/python" - <<'PY' 2>/dev/null ||
from importlib.metadata import version
assert version("openapi-spec-validator").startswith("0.7.")
assert version("openapi-python-client") == "0.29.1" and version("schemathesis") == "4.32.5"
PY
        "$venv/bin/python" -m pip install -q --disable-pip-version-check \
            'openapi-spec-validator>=0.7,<0.8' 'openapi-python-client==0.29.1' 'schemathesis==4.32.5' >/dev/null
    if [ "${DECKVIB_SKIP_BROWSER:-}" != 1 ]; then
        command -v chromium >/dev/null || apt_install chromium || true
        command -v node >/dev/null || apt_install nodejs npm || true
        if command -v node >/dev/null && ! (cd web && npm ls --no-audit --no-fund >/dev/null 2>&1); then
            (cd web && npm ci --no-audit --no-fund --loglevel=error)
        fi
    fi
}
install_tools > "$installlog" 2>&1 &
install_pid=$!

# ---- build once -------------------------------------------------------------------------------
# Every test binary of the workspace, and each criterion bench in test mode (so benches cannot
# rot), in one build. The PostgreSQL pass and the contract checks below run these same
# binaries: nothing is compiled twice (a `cargo test -p …` or `cargo build -p …` would unify
# features differently and rebuild).
cargo test --workspace --all-targets --no-run --message-format=json-render-diagnostics > "$artifacts"
section "build (all test binaries and benches)"

# ---- pass 1: SQLite ---------------------------------------------------------------------------
# The PostgreSQL-only tests show as "ignored" here.
(unset DECKVIB_TEST_POSTGRES_URL; cargo test --workspace --all-targets) 2>&1 | tee "$log"
section "pass 1: every test on SQLite"
(unset DECKVIB_TEST_POSTGRES_URL; cargo test --workspace --doc) 2>&1 | tee -a "$log"
section "doc tests"

# ---- pass 2: PostgreSQL ---------------------------------------------------------------------
# The store's tests and the end-to-end suite again, on PostgreSQL, with the PostgreSQL-only
# scale tests (chaos, NOTIFY pick-up): the test binaries pass 1 ran, each from its package's
# directory as cargo runs it.
if [ "${DECKVIB_SKIP_POSTGRES:-}" = 1 ]; then
    pg_skipped=1
    {
        echo
        echo "################################################################################"
        echo "##  POSTGRESQL PASS SKIPPED (DECKVIB_SKIP_POSTGRES=1): the PostgreSQL backend,  ##"
        echo "##  the chaos test and the NOTIFY test did NOT run. Do not merge on this run.   ##"
        echo "################################################################################"
        echo
    } >&2
else
    pg_skipped=0
    export DECKVIB_TEST_POSTGRES_URL="${DECKVIB_TEST_POSTGRES_URL:-postgres://postgres@127.0.0.1:5432/postgres}"
    echo "---- PostgreSQL pass on $DECKVIB_TEST_POSTGRES_URL ----"
    # (package dir, test binary) of the store's and the end-to-end crate's lib and test targets.
    python3 - "$artifacts" > "$pglog.bins" <<'PY'
import json, os, sys
for line in open(sys.argv[1]):
    try:
        m = json.loads(line)
    except ValueError:
        continue
    if m.get("reason") != "compiler-artifact" or not m.get("executable") or not m["profile"]["test"]:
        continue
    name, kinds = m["target"]["name"], m["target"]["kind"]
    pkg = m["package_id"]
    if ("deckvib-store" in pkg or "deckvib-tests" in pkg) and ("lib" in kinds or "test" in kinds):
        print(os.path.dirname(m["manifest_path"]), m["executable"])
PY
    [ -s "$pglog.bins" ] || { echo "no store or end-to-end test binary was built" >&2; exit 1; }
    # A PostgreSQL that cannot be reached fails the tests (the first one to connect says so).
    pg_failed=0
    while read -r dir bin; do
        echo "     Running $bin (PostgreSQL)"
        (cd "$dir" && "$bin" --include-ignored) 2>&1 | tee -a "$pglog" || pg_failed=1
    done < "$pglog.bins"
    rm -f "$pglog.bins"
    cat "$pglog" >> "$log"
    [ "$pg_failed" = 0 ] || { echo "the PostgreSQL pass failed" >&2; exit 1; }
fi
section "pass 2: store and end-to-end on PostgreSQL"

# ---- OpenAPI 3.1: openapi/openapi.json must be a valid document ------------------------------
# (tests/api/openapi.rs checks that it equals what the server generates; regenerate with
#  `cargo run -p deckvib-server -- openapi > openapi/openapi.json`.)
# The tools (installed in the background since the start) are needed from here on.
wait "$install_pid" || { cat "$installlog" >&2; echo "installing the test tools failed" >&2; exit 1; }
section "waiting for the installs (after the cargo passes)"
"$venv/bin/python" - openapi/openapi.json <<'PY'
import json, sys
from openapi_spec_validator import validate
from openapi_spec_validator.validation import OpenAPIV31SpecValidator
doc = json.load(open(sys.argv[1]))
assert doc["openapi"].startswith("3.1"), doc["openapi"]
validate(doc, cls=OpenAPIV31SpecValidator)
print(f"{sys.argv[1]}: valid OpenAPI {doc['openapi']} ({len(doc['paths'])} paths)")
PY
section "contract: OpenAPI 3.1 validation (venv)"

# ---- the contract from the outside: a generated client and schemathesis ---------------------
# (docs/design.md, "The API contract and limits"; VALIDATION.md, "The OpenAPI contract".)
# A Python client generated from the checked-in document drives a fresh server through the
# supplier's path with nothing hand-written (tests/client/smoke.py), then schemathesis runs
# every check and every phase (examples, coverage, fuzzing, stateful) with a fixed seed and a
# bounded number of cases against another fresh server, and fails on any finding. Each server
# is the debug `deckvib-server` on a free port with a temporary SQLite database
# (tests/client/serve.py).
# The debug server the test build made (the same binary the end-to-end tests start).
server_bin="$(realpath "$target/debug/deckvib-server")"
client_dir="$(mktemp -d)"
trap 'rm -f "$log" "$pglog" "$browserlog" "$artifacts" "$timings" "$installlog"; rm -rf "$client_dir"' EXIT
"$venv/bin/openapi-python-client" generate --path openapi/openapi.json --meta none \
    --config tests/client/generator.yaml --output-path "$client_dir/deckvib_client" >/dev/null
PYTHONPATH="$client_dir" "$venv/bin/python" tests/client/serve.py --workers 2 "$server_bin" -- \
    "$venv/bin/python" tests/client/smoke.py 2>&1 | tee -a "$log"
# No workers here: the jobs schemathesis submits stay queued (their reports answer 409), so
# its random inputs cost no analysis time; the smoke test above ran real jobs. Once under an
# admin key and once under a supplier's: the contract is the same for every role (a route a
# role may not use answers its documented 403).
for role in admin supplier; do
    echo "---- schemathesis as $role ----" | tee -a "$log"
    if [ "$role" = supplier ]; then config=tests/client/schemathesis-supplier.toml
    else config=tests/client/schemathesis.toml; fi
    SCHEMATHESIS_CONFIG="$config" "$venv/bin/python" tests/client/serve.py --workers 0 --role "$role" "$server_bin" -- sh -c \
        'exec "$0" --config-file "$SCHEMATHESIS_CONFIG" run --checks all --exclude-checks use_after_free --seed 1 \
            --max-examples 20 --workers 1 -H "Authorization: Bearer $DECKVIB_API_KEY" "$DECKVIB_URL/openapi.json"' \
        "$venv/bin/schemathesis" 2>&1 | tee -a "$log"
done
section "contract: generated client and schemathesis"

# ---- the web forms in a real browser (headless Chromium, Debian's package; playwright-core) --
# web/check.sh first checks that the committed app.js and generated types are current, then
# web/tests/forms.mjs starts the debug server on a free port with a fresh database; it leaves a
# screenshot of each page in target/browser-screenshots/. DECKVIB_SKIP_BROWSER=1 skips, loudly.
if [ "${DECKVIB_SKIP_BROWSER:-}" = 1 ]; then
    echo "## BROWSER TESTS SKIPPED (DECKVIB_SKIP_BROWSER=1): the web forms were NOT tested. ##" >&2
else
    command -v chromium >/dev/null || { echo "chromium is not installed and could not be" >&2; exit 1; }
    command -v node >/dev/null || { echo "node is not installed and could not be" >&2; exit 1; }
    # The forms' committed build output is current: types generated from openapi/openapi.json,
    # app.js compiled from web/src/app.ts, vendored files by checksum. A stale one fails the run.
    bash web/check.sh 2>&1 | tee -a "$log"
    # The debug server built for the contract tests above.
    SCREENSHOT_DIR="${CARGO_TARGET_DIR:-target}/browser-screenshots" \
        node web/tests/forms.mjs "$server_bin" 2>&1 | tee "$browserlog" || true
    # One "test result:" line for the closing count (ok/FAILED lines of the script).
    awk '/^ok  / { p++ } /^FAILED  / { f++ } END { printf "test result: browser. %d passed; %d failed\n", p, f }' "$browserlog" | tee -a "$log"
    grep -q "^browser tests: ok" "$browserlog"
fi
section "browser: web/check.sh and the forms in Chromium"

# ---- module graphs: no cycle in any crate; analysis' numerics never import presentation ----
python3 scripts/check-module-graph.py analysis/src render/src store/src server/src worker/src \
    bench/src tests 2>&1 | tee -a "$log"

echo "---- where the time went ----"
cat "$timings"

# One closing line for the whole run (cargo prints one summary per test binary), and the
# PostgreSQL pass's share of it.
awk '/^test result:/ { p += $4; f += $6 } END { printf "tests: %d passed, %d failed\n", p, f }' "$log"
if [ "$pg_skipped" = 1 ]; then
    echo "PostgreSQL pass: SKIPPED (DECKVIB_SKIP_POSTGRES=1)" >&2
else
    awk '/^test result:/ { p += $4; f += $6 } END { printf "of which the PostgreSQL pass: %d passed, %d failed\n", p, f }' "$pglog"
fi
