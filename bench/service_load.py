#!/usr/bin/env python3
"""Load on `vsl serve` (issue 22): SUBMISSIONS POSTs of a job spec from CLIENTS threads, first
each on a new connection (no keep-alive), then on one kept-alive connection per client, while
SLOW clients dribble one header line every 2 s (reconnecting when the server ends them) and a
prober GETs /api/health every 50 ms. Prints client-side latencies (connect included), the
health probe's, and every failed or dropped connection. Run by bench/service_load.sh."""
import http.client
import socket
import sys
import threading
import time

port = int(sys.argv[1])
submissions, clients, slow_clients = (int(a) for a in sys.argv[2:5])
spec = open(sys.argv[5], "rb").read()
headers = {"Content-Type": "application/json"}


def pct(values, p):
    v = sorted(values)
    return 1000 * v[min(len(v) - 1, int(len(v) * p))] if v else float("nan")


def slow_client(stop, ended):
    while not stop.is_set():
        s = None
        try:
            s = socket.create_connection(("127.0.0.1", port), timeout=10)
            s.sendall(b"GET /api/health HTTP/1.1\r\nHost: 127.0.0.1\r\n")
            while not stop.is_set():
                s.sendall(b"X-Slow: 1\r\n")
                time.sleep(2)
        except OSError:
            ended[0] += 1  # the server ended it (408 after its head timeout): reconnect
        finally:
            if s is not None:
                s.close()


def prober(stop, lat, errors):
    while not stop.is_set():
        t = time.perf_counter()
        try:
            c = http.client.HTTPConnection("127.0.0.1", port, timeout=10)
            c.request("GET", "/api/health")
            r = c.getresponse()
            r.read()
            c.close()
            if r.status != 200:
                errors.append(r.status)
            lat.append(time.perf_counter() - t)
        except OSError as e:
            errors.append(str(e))
        time.sleep(0.05)


def submitter(n, keep_alive, lat, errors):
    conn = None
    for _ in range(n):
        t = time.perf_counter()
        try:
            if conn is None:
                conn = http.client.HTTPConnection("127.0.0.1", port, timeout=10)
            conn.request("POST", "/api/jobs", body=spec, headers=headers)
            r = conn.getresponse()
            r.read()
            if r.status != 201:
                errors.append(r.status)
            lat.append(time.perf_counter() - t)
            if not keep_alive or r.getheader("Connection", "").lower() == "close":
                conn.close()
                conn = None
        except OSError as e:
            errors.append(type(e).__name__)
            conn = None


def phase(keep_alive):
    lat, errors, health, health_errors = [], [], [], []
    stop = threading.Event()
    ended = [0]
    background = [threading.Thread(target=slow_client, args=(stop, ended)) for _ in range(slow_clients)]
    background.append(threading.Thread(target=prober, args=(stop, health, health_errors)))
    for t in background:
        t.start()
    time.sleep(0.5)  # the slow clients are connected before the load starts
    per = [submissions // clients + (1 if i < submissions % clients else 0) for i in range(clients)]
    start = time.perf_counter()
    workers = [threading.Thread(target=submitter, args=(n, keep_alive, lat, errors)) for n in per]
    for t in workers:
        t.start()
    for t in workers:
        t.join()
    wall = time.perf_counter() - start
    stop.set()
    for t in background:
        t.join()
    name = "keep-alive" if keep_alive else "no keep-alive"
    print(f"{name}: {len(lat)} of {submissions} submissions answered in {wall:.1f} s "
          f"({len(lat) / wall:.0f}/s); client p50 {pct(lat, .5):.1f} ms p99 {pct(lat, .99):.1f} ms "
          f"max {pct(lat, 1):.1f} ms; failed or dropped: {len(errors)} {sorted(set(map(str, errors)))[:5]}")
    print(f"{name}: /api/health beside {slow_clients} slow clients: n={len(health)} "
          f"p50 {pct(health, .5):.1f} ms p99 {pct(health, .99):.1f} ms; failed: {len(health_errors)}; "
          f"slow connections ended by the server: {ended[0]}")
    return len(errors) + len(health_errors)


bad = phase(False) + phase(True)
sys.exit(1 if bad else 0)
