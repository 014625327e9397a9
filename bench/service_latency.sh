#!/usr/bin/env bash
# Service latency: POST /api/jobs from 16 concurrent clients (p50 / p99 of 800 submissions) and
# GET of a 100 000-point series (JSON and CSV). Usage: bench/service_latency.sh [BUILD_DIR]
# Needs curl and sqlite3 (scripts/setup.sh installs both). Prints one line per measurement.
set -euo pipefail
build=${1:-build}
vsl=$(realpath "$build/vsl")
work=$(mktemp -d)
trap 'kill "$server" 2>/dev/null || true; wait "$server" 2>/dev/null || true; rm -rf "$work"' EXIT
cd "$work"
"$vsl" serve --db bench.db --port 0 --port-file port --workers 0 2>serve.log &
server=$!
for _ in $(seq 100); do [ -s port ] && break; sleep 0.1; done
url="http://127.0.0.1:$(cat port)"
cat >spec.json <<'SPEC'
{"kind":"drained","sample":{"generate":{"spheres":500,"seed":1,"target_porosity":0.38,"p0_kPa":300,"numerics":{"inertial_number":0.01,"density_scale":100}}},"axial_strain_max":0.05,"numerics":{"inertial_number":0.005,"records":60}}
SPEC
percentiles() { sort -n | awk '{v[NR]=$1} END {printf "p50 %.2f ms  p99 %.2f ms  (n=%d)\n", 1000*v[int(NR*0.5)], 1000*v[int(NR*0.99)], NR}'; }

# 16 clients, 50 submissions each, each client on its own connection sequence
for c in $(seq 16); do
    (for _ in $(seq 50); do
        curl -s -o /dev/null -w '%{time_total}\n' -X POST "$url/api/jobs" \
             -H 'Content-Type: application/json' --data-binary @spec.json
    done >"lat.$c") &
done
wait $(jobs -p | grep -v "^$server\$") 2>/dev/null || true
echo "POST /api/jobs, 16 concurrent clients: $(cat lat.* | percentiles)"

# a finished job with a 100 000-row series (eps1, q_kPa) of zeros, written as the store does:
# chunks of 8192 float64 values per column
sqlite3 bench.db <<'SQL'
INSERT INTO jobs (kind, spec, state, created_ms, updated_ms) VALUES ('drained', '{}', 'done', 0, 0);
INSERT INTO series (job_id, name, columns, row_count, chunk_rows)
    VALUES (last_insert_rowid(), 'main', '["eps1","q_kPa"]', 100000, 8192);
WITH RECURSIVE c(i) AS (SELECT 0 UNION ALL SELECT i + 1 FROM c WHERE i < 12)
INSERT INTO series_chunks (series_id, col, chunk, data)
    SELECT s.id, col.n, c.i, zeroblob(8 * min(8192, 100000 - 8192 * c.i))
    FROM c, (SELECT 0 AS n UNION ALL SELECT 1) AS col, (SELECT max(id) AS id FROM series) AS s;
SQL
job=$(sqlite3 bench.db 'SELECT job_id FROM series ORDER BY id DESC LIMIT 1')
rows=$(curl -s "$url/api/jobs/$job/series?name=main&format=csv" | wc -l)
[ "$rows" -eq 100001 ] || { echo "series fetch gave $rows lines, not 100001" >&2; exit 1; }
for fmt in json csv; do
    for _ in $(seq 20); do
        curl -s -o /dev/null -w '%{time_total}\n' "$url/api/jobs/$job/series?name=main&format=$fmt"
    done | { echo "GET 100 000-point series ($fmt): $(percentiles)"; }
done
