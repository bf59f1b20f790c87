#!/usr/bin/env bash
# Runs every test of deckvib: unit, validation, end-to-end, and the OpenAPI 3.1 validation of
# the checked-in document. Installs what the tests need (quietly; tolerates it being there).
set -euo pipefail
cd "$(dirname "$0")/.."
export SQLX_OFFLINE=true
log="$(mktemp)"
trap 'rm -f "$log"' EXIT
# --all-targets also runs each criterion bench once in test mode, so benches cannot rot.
cargo test --workspace --all-targets 2>&1 | tee "$log"
cargo test --workspace --doc 2>&1 | tee -a "$log"

# ---- OpenAPI 3.1: openapi/openapi.json must be a valid document ------------------------------
# (tests/api/openapi.rs checks that it equals what the server generates; regenerate with
#  `cargo run -p deckvib-server -- openapi > openapi/openapi.json`.)
venv="${CARGO_TARGET_DIR:-target}/openapi-venv"
apt_install() {
    command -v apt-get >/dev/null || return 1
    apt-get update -qq >/dev/null 2>&1 || true
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "$@" >/dev/null 2>&1
}
if [ ! -x "$venv/bin/python" ]; then
    command -v python3 >/dev/null || apt_install python3 python3-venv
    python3 -m venv "$venv" >/dev/null 2>&1 || { rm -rf "$venv"; apt_install python3-venv && python3 -m venv "$venv"; }
fi
"$venv/bin/python" -c 'import openapi_spec_validator' 2>/dev/null ||
    "$venv/bin/python" -m pip install -q --disable-pip-version-check 'openapi-spec-validator>=0.7,<0.8' >/dev/null
"$venv/bin/python" - openapi/openapi.json <<'PY'
import json, sys
from openapi_spec_validator import validate
from openapi_spec_validator.validation import OpenAPIV31SpecValidator
doc = json.load(open(sys.argv[1]))
assert doc["openapi"].startswith("3.1"), doc["openapi"]
validate(doc, cls=OpenAPIV31SpecValidator)
print(f"{sys.argv[1]}: valid OpenAPI {doc['openapi']} ({len(doc['paths'])} paths)")
PY

# ---- analysis module graph: no cycle, numerics never import presentation (ARCHITECTURE.md) ----
python3 scripts/check-module-graph.py analysis/src 2>&1 | tee -a "$log"

# One closing line for the whole run (cargo prints one summary per test binary).
awk '/^test result:/ { p += $4; f += $6 } END { printf "tests: %d passed, %d failed\n", p, f }' "$log"
