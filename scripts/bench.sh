#!/usr/bin/env bash
# Re-runs every benchmark of BENCHMARKS.md and prints the tables to paste there, each with
# the commit, the date and the machine:
#   1. every criterion bench (analysis: linear, continuation, nonlinear, spectra, approval,
#      report; render: report_html), medians with their 95 % intervals;
#   2. the numpy/scipy reference beside the linear benches (scripts/bench_reference.py, in a
#      venv under target/), as ratios that survive a change of machine;
#   3. the end-to-end service bench (deckvib-bench: modal jobs per second and GET latency with
#      2 worker processes, a modal job's round trip on the in-process pool; SQLite, and
#      PostgreSQL when one answers on 127.0.0.1:5432).
#
#   bash scripts/bench.sh            # everything, criterion's default 5 s per bench
#   bash scripts/bench.sh --quick    # 1 s warm-up, 2 s measurement per bench
#   BENCH_FILTER=modal bash scripts/bench.sh --quick   # only criterion benches matching
#   BENCH_SKIP_SERVICE=1 bash scripts/bench.sh         # criterion and reference only
#
# Pin to one core for steadier figures: `taskset -c 0 bash scripts/bench.sh`. Nothing here
# asserts a time: the figures are read, compared and written down by a person.
set -euo pipefail
cd "$(dirname "$0")/.."
target="${CARGO_TARGET_DIR:-target}"
crit_args=()
if [[ "${1:-}" == "--quick" ]]; then
    crit_args=(--warm-up-time 1 --measurement-time 2)
fi
filter="${BENCH_FILTER:-}"
commit="$(git rev-parse --short HEAD)$( [[ -n "$(git status --porcelain)" ]] && echo '+uncommitted' || true)"
start=$(date +%s)
out="$target/bench-run"
mkdir -p "$out"

echo "== criterion benches (commit $commit)" >&2
for b in linear continuation nonlinear spectra approval report; do
    cargo bench -q -p deckvib-analysis --bench "$b" -- ${filter:+"$filter"} "${crit_args[@]}" >"$out/$b.log" 2>&1 \
        || { cat "$out/$b.log" >&2; exit 1; }
done
cargo bench -q -p deckvib-render --bench report_html -- ${filter:+"$filter"} "${crit_args[@]}" >"$out/report_html.log" 2>&1 \
    || { cat "$out/report_html.log" >&2; exit 1; }

echo "== numpy/scipy reference" >&2
venv="$target/bench-venv"
if [[ ! -x "$venv/bin/python" ]]; then
    python3 -m venv "$venv"
    "$venv/bin/pip" install -q numpy scipy
fi
cargo build -q --release -p deckvib-worker
python3 - >"$out/bench-cabin.json" <<'EOF'
import json
mounts = [{"name": f"m{i}", "position_m": [x, y, 0.0], "stiffness_n_per_m": [4e5, 4e5, 1e6],
           "damping_ratio": 0.05}
          for i, (x, y) in enumerate([(1.2, 1.0), (1.2, -1.0), (-1.2, 1.0), (-1.2, -1.0)])]
print(json.dumps({"cabin": {"mass_kg": 4000.0, "cog_m": [0.1, 0.0, 1.2],
                            "inertia_kg_m2": {"ixx": 4000.0, "iyy": 4900.0, "izz": 5100.0,
                                              "ixy": 50.0, "ixz": -120.0},
                            "mounts": mounts}}))
EOF
"$target/release/deckvib-worker" analyze modal "$out/bench-cabin.json" >"$out/bench-cabin-modal.json"
"$venv/bin/python" scripts/bench_reference.py "$out/bench-cabin-modal.json" >"$out/reference.jsonl"

echo
python3 scripts/bench_table.py "$target/criterion" "$start" "$commit" "$out/reference.jsonl"

if [[ -z "${BENCH_SKIP_SERVICE:-}" ]]; then
    echo >&2
    echo "== end to end (deckvib-bench)" >&2
    cargo build -q --release -p deckvib-server -p deckvib-worker -p deckvib-bench
    echo
    echo "### SQLite (5,000 modal jobs, 64 clients, 2 worker processes; then GET latency)"
    "$target/release/deckvib-bench" --worker-processes 2
    echo
    echo "### SQLite, in-process pool: 300 sequential round trips (POST -> report readable)"
    "$target/release/deckvib-bench" --jobs 500 --requests 0 --round-trips 300
    if (exec 3<>/dev/tcp/127.0.0.1/5432) 2>/dev/null; then
        echo
        echo "### PostgreSQL (the same, prefetch 16, 32 server connections)"
        "$target/release/deckvib-bench" --worker-processes 2 --worker-prefetch 16 \
            --server-connections 32 --postgres "postgres://postgres@127.0.0.1:5432/postgres"
    fi
fi
