# vsl batch service image. Build from the repository root:
#   docker build -f docker/Dockerfile -t vsl .
# or with docker/compose.yaml (docker compose -f docker/compose.yaml up --build).
#
# Stage 1 builds exactly as the README says on a fresh Debian 12 machine (scripts/setup.sh
# installs the packages, scripts/build.sh configures and builds in build/).
FROM debian:12 AS build
WORKDIR /src
COPY . .
RUN bash scripts/setup.sh && bash scripts/build.sh
RUN install -D -m 0755 build/vsl /out/usr/local/bin/vsl && mkdir -p /out/opt/vsl/web \
 && if [ -d web ]; then cp -r web/. /out/opt/vsl/web/ && rm -rf /out/opt/vsl/web/node_modules; fi

# Stage 2: only the runtime libraries of the binary.
FROM debian:12-slim
RUN apt-get update -qq \
 && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends \
        libgomp1 libsqlite3-0 libspdlog1.10 libfmt9 libcpp-httplib0.11 libnlopt-cxx0 ca-certificates curl \
 && rm -rf /var/lib/apt/lists/* \
 && useradd --system --home-dir /data --create-home vsl
COPY --from=build /out/ /
USER vsl
WORKDIR /data
VOLUME ["/data"]
EXPOSE 8080
# Bound to 0.0.0.0 the write routes need the bearer token kept in /data/vsl.db.token.
HEALTHCHECK --interval=30s --timeout=5s CMD curl -fsS http://127.0.0.1:8080/api/health >/dev/null || exit 1
ENTRYPOINT ["vsl"]
CMD ["serve", "--host", "0.0.0.0", "--port", "8080", "--db", "/data/vsl.db", "--web", "/opt/vsl/web"]
