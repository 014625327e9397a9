# docker compose -f docker/compose.yaml up --build
# The API is then on http://127.0.0.1:8080; the database lives in the volume vsl-data.
# Bound to 0.0.0.0 inside the container, write requests need the bearer token:
#   docker compose -f docker/compose.yaml exec vsl cat /data/vsl.db.token
# and the page is opened once from the URL the service logs at start (docker compose logs vsl:
# "open the page at http://127.0.0.1:8080/?token=..."), which signs it in with a session cookie.
services:
  vsl:
    build:
      context: ..
      dockerfile: docker/Dockerfile
    image: vsl:latest
    command: ["serve", "--host", "0.0.0.0", "--port", "8080", "--db", "/data/vsl.db",
              "--web", "/opt/vsl/web"]
    # workers default to the number of cores; set e.g. "--workers", "4" above to pin it
    ports:
      - "127.0.0.1:8080:8080"
    volumes:
      - vsl-data:/data
    init: true          # a real PID 1 reaps what the supervisor does not
    stop_grace_period: 20s   # running jobs are handed back to the queue on SIGTERM
    restart: unless-stopped

volumes:
  vsl-data:
