#!/usr/bin/env bash
# GET /api/v1/jobs/{id} latency at 200 concurrent connections, measured with wrk (a C load
# generator: it leaves the server most of the 2 cores, where the reqwest client of
# deckvib-bench takes about half). Loopback only, 10 s per case, then the server is stopped.
#   bash scripts/bench-get-latency.sh
# Case 1: a succeeded job (served from the finished-job cache); case 2: a queued job (the
# server runs with --workers 0, so every GET reads the job row from SQLite).
set -euo pipefail
cd "$(dirname "$0")/.."
command -v wrk >/dev/null || { apt-get update -qq >/dev/null 2>&1 || true; DEBIAN_FRONTEND=noninteractive apt-get install -y -qq wrk >/dev/null; }
cargo build -q --release -p deckvib-server
bin="${CARGO_TARGET_DIR:-target}/release/deckvib-server"
dir="$(mktemp -d)"
trap 'kill $(jobs -p) 2>/dev/null || true; rm -rf "$dir"' EXIT
body="{\"kind\": \"modal\", \"input\": $(cat examples/modal.json)}"
for case in succeeded queued; do
    port=$((18000 + RANDOM % 1000))
    workers=2; [ "$case" = queued ] && workers=0
    DECKVIB_LOG=warn "$bin" --workers "$workers" --database-url "sqlite://$dir/$case.db" --bind "127.0.0.1:$port" >/dev/null 2>&1 &
    pid=$!
    for _ in $(seq 100); do curl -sf "http://127.0.0.1:$port/health" >/dev/null && break; sleep 0.1; done
    id=$(curl -sf -H 'content-type: application/json' -d "$body" "http://127.0.0.1:$port/api/v1/jobs" | python3 -c 'import json,sys; print(json.load(sys.stdin)["id"])')
    sleep 1
    status=$(curl -sf "http://127.0.0.1:$port/api/v1/jobs/$id" | python3 -c 'import json,sys; print(json.load(sys.stdin)["status"])')
    echo "== job $status, 200 connections, 10 s"
    wrk -t1 -c200 -d10s --latency "http://127.0.0.1:$port/api/v1/jobs/$id" | grep -E "^\s+(50|90|99)%|Requests/sec|Non-2xx"
    echo "server RSS after: $(grep VmRSS /proc/$pid/status)"
    kill "$pid"; wait "$pid" 2>/dev/null || true
done
