#!/usr/bin/env bash
# GET /api/v1/spectra/{id}/samples with 1,000 frequencies at 50 concurrent connections,
# measured with wrk (a C load generator, so the server keeps most of the 2 cores). Loopback
# only, 10 s per case, then the server is stopped.
#   bash scripts/bench-spectra-samples.sh
# Cases: a JONSWAP sea state (the PSD of wave elevation), the same in velocity, and a vessel
# response built on a stored sea state (its reference resolved on every request).
set -euo pipefail
cd "$(dirname "$0")/.."
command -v wrk >/dev/null || { apt-get update -qq >/dev/null 2>&1 || true; DEBIAN_FRONTEND=noninteractive apt-get install -y -qq wrk >/dev/null; }
cargo build -q --release -p deckvib-server
bin="${CARGO_TARGET_DIR:-target}/release/deckvib-server"
dir="$(mktemp -d)"
trap 'kill $(jobs -p) 2>/dev/null || true; rm -rf "$dir"' EXIT
port=$((19000 + RANDOM % 1000))
base="http://127.0.0.1:$port/api/v1"
DECKVIB_LOG=warn "$bin" --workers 0 --database-url "sqlite://$dir/spectra.db" --bind "127.0.0.1:$port" >/dev/null 2>&1 &
pid=$!
for _ in $(seq 100); do curl -sf "http://127.0.0.1:$port/health" >/dev/null && break; sleep 0.1; done
post() { curl -sf -H 'content-type: application/json' -d "$1" "$base/spectra" | python3 -c 'import json,sys; print(json.load(sys.stdin)["id"])'; }
sea=$(post '{"name": "bench sea", "kind": "jonswap", "hs_m": 2.5, "tp_s": 8.0, "gamma": 3.3}')
zero='{"amplitude": [[0.0, 0.0, 0.0]], "phase_deg": [[0.0, 0.0, 0.0]]}'
rao="{\"reference_point_m\": [0,0,0], \"frequencies_hz\": [0.05, 0.2, 0.5], \"headings_deg\": [0], \"surge\": $zero, \"sway\": $zero, \"heave\": {\"amplitude\": [[1.0, 0.8, 0.1]], \"phase_deg\": [[0, -10, -90]]}, \"roll\": $zero, \"pitch\": $zero, \"yaw\": $zero}"
resp=$(post "{\"name\": \"bench response\", \"kind\": \"vessel_response\", \"sea_state_id\": \"$sea\", \"rao\": $rao, \"heading_deg\": 0, \"position_m\": [10, 0, 4]}")
freqs=$(python3 -c 'print(",".join(str(round(0.001 * i, 3)) for i in range(1, 1001)))')
for case in "sea:$sea:" "sea-velocity:$sea:&quantity=velocity" "vessel-response:$resp:&dof=heave"; do
    IFS=: read -r name id extra <<<"$case"
    url="$base/spectra/$id/samples?frequency_hz=$freqs$extra"
    n=$(curl -sf "$url" | python3 -c 'import json,sys; print(len(json.load(sys.stdin)["value"]))')
    echo "== $name: $n frequencies, 50 connections, 10 s"
    wrk -t1 -c50 -d10s --latency "$url" | grep -E "^\s+(50|90|99)%|Requests/sec|Non-2xx"
done
echo "server RSS after: $(grep VmRSS /proc/$pid/status)"
kill "$pid"; wait "$pid" 2>/dev/null || true
