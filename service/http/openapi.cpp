// The OpenAPI 3 document of the REST API. Written by hand (it is documentation); the
// test "the OpenAPI document lists every route and only those" in tests/service/test_api.cpp
// checks that it and the router list the same routes.
#include "service/http/api.hpp"
#include "service/http/openapi_contract.hpp"

namespace vsl::service {

namespace {

constexpr const char* openapi_text = R"json(
{
  "openapi": "3.0.3",
  "info": {
    "title": "vsl — virtual soil laboratory",
    "version": "0.1.0",
    "description": "Batch service for DEM element tests: queue jobs (sample generation, drained / undrained / q-constant / cyclic / proportional / circular paths), follow them, fetch their series, compare them with laboratory references. Stresses are kPa. Every failure answers the one error shape (Error). Bound to a non-loopback address, POST and DELETE need 'Authorization: Bearer <token>' (the token file is PATH.token beside the database)."
  },
  "servers": [{"url": "http://127.0.0.1:8080"}],
  "paths": {
    "/": {
      "get": {
        "summary": "The web page (web/ when built, else a placeholder)",
        "responses": {"200": {"description": "HTML", "content": {"text/html": {}}}}
      }
    },
    "/api/health": {
      "get": {
        "summary": "Service status: database, job counts by state, workers",
        "responses": {
          "200": {"description": "OK", "content": {"application/json": {"schema": {"$ref": "#/components/schemas/Health"}}}},
          "500": {"$ref": "#/components/responses/Error"}
        }
      }
    },
    "/api/openapi.json": {
      "get": {
        "summary": "This document",
        "responses": {"200": {"description": "OpenAPI 3 document", "content": {"application/json": {}}}}
      }
    },
    "/api/kinds": {
      "get": {
        "summary": "The job kinds a spec may name",
        "responses": {"200": {"description": "OK", "content": {"application/json": {"schema": {"type": "object", "properties": {"kinds": {"type": "array", "items": {"type": "string"}}}}}}}}
      }
    },
    "/api/jobs": {
      "post": {
        "summary": "Queue a job",
        "description": "The body is a job spec, e.g. {\"kind\":\"drained\",\"sample\":{\"generate\":{\"spheres\":500,\"seed\":1}},\"axial_strain_max\":0.05}. It is validated before it is queued: every problem is listed at once (field + message). A spec naming sample {\"id\": N} must name a sample of this database. The stored spec is canonical (every default filled in).",
        "parameters": [
          {"name": "priority", "in": "query", "schema": {"type": "integer", "default": 0}, "description": "higher runs first"},
          {"name": "dry_run", "in": "query", "schema": {"type": "boolean", "default": false}, "description": "only check the spec: 200 with the canonical spec (and the job count of a campaign) when it is valid, the same 400 as a submission when not; nothing is queued"},
          {"name": "executor", "in": "query", "schema": {"type": "string", "enum": ["local", "slurm"]}, "description": "who runs it: the service's worker processes, or Slurm (a task of a job array); default: vsl serve --executor"}
        ],
        "requestBody": {"required": true, "content": {"application/json": {"schema": {"$ref": "#/components/schemas/JobSpec"}}}},
        "responses": {
          "200": {"description": "dry_run: the spec is valid; nothing queued", "content": {"application/json": {"schema": {"type": "object", "properties": {"valid": {"type": "boolean"}, "kind": {"type": "string"}, "executor": {"type": "string"}, "spec": {"type": "object"}}}}}},
          "201": {"description": "Queued", "headers": {"Location": {"schema": {"type": "string"}}},
                  "content": {"application/json": {"schema": {"type": "object", "properties": {"id": {"type": "integer"}, "state": {"type": "string"}, "kind": {"type": "string"}, "spec": {"type": "object"}}}}}},
          "400": {"$ref": "#/components/responses/Error"},
          "401": {"$ref": "#/components/responses/Error"},
          "413": {"$ref": "#/components/responses/Error"}
        }
      },
      "get": {
        "summary": "List jobs (paged)",
        "parameters": [
          {"name": "state", "in": "query", "schema": {"type": "string"}, "description": "comma list of queued, running, done, failed, cancelled"},
          {"name": "kind", "in": "query", "schema": {"type": "string"}},
          {"name": "campaign", "in": "query", "schema": {"type": "integer"}},
          {"name": "offset", "in": "query", "schema": {"type": "integer", "default": 0}},
          {"name": "limit", "in": "query", "schema": {"type": "integer", "default": 100, "maximum": 1000}},
          {"name": "order", "in": "query", "schema": {"type": "string", "enum": ["asc", "desc"], "default": "asc"}}
        ],
        "responses": {
          "200": {"description": "A page of jobs", "content": {"application/json": {"schema": {"type": "object", "properties": {"jobs": {"type": "array", "items": {"$ref": "#/components/schemas/Job"}}, "total": {"type": "integer"}, "offset": {"type": "integer"}, "limit": {"type": "integer"}}}}}},
          "400": {"$ref": "#/components/responses/Error"}
        }
      }
    },
    "/api/jobs/{id}": {
      "parameters": [{"name": "id", "in": "path", "required": true, "schema": {"type": "integer"}}],
      "get": {
        "summary": "One job: state, progress, ETA, spec, summary, its series and samples",
        "responses": {
          "200": {"description": "OK", "content": {"application/json": {"schema": {"$ref": "#/components/schemas/JobDetail"}}}},
          "400": {"$ref": "#/components/responses/Error"},
          "404": {"$ref": "#/components/responses/Error"}
        }
      },
      "delete": {
        "summary": "Cancel a job",
        "description": "A queued job is cancelled at once (200); a running one is asked to stop and does so within a second (202).",
        "responses": {
          "200": {"description": "Cancelled", "content": {"application/json": {}}},
          "202": {"description": "Cancel requested", "content": {"application/json": {}}},
          "401": {"$ref": "#/components/responses/Error"},
          "404": {"$ref": "#/components/responses/Error"},
          "409": {"$ref": "#/components/responses/Error"}
        }
      }
    },
    "/api/jobs/{id}/series": {
      "parameters": [{"name": "id", "in": "path", "required": true, "schema": {"type": "integer"}}],
      "get": {
        "summary": "A series of a job, as JSON (column-major) or CSV",
        "parameters": [
          {"name": "name", "in": "query", "schema": {"type": "string", "default": "main"}},
          {"name": "x", "in": "query", "schema": {"type": "string"}, "description": "a column, e.g. eps1"},
          {"name": "y", "in": "query", "schema": {"type": "string"}, "description": "a column, e.g. q_kPa"},
          {"name": "columns", "in": "query", "schema": {"type": "string"}, "description": "comma list of columns (default: all, or x and y)"},
          {"name": "begin", "in": "query", "schema": {"type": "integer", "default": 0}},
          {"name": "end", "in": "query", "schema": {"type": "integer"}},
          {"name": "stride", "in": "query", "schema": {"type": "integer", "default": 1}},
          {"name": "format", "in": "query", "schema": {"type": "string", "enum": ["json", "csv"]}, "description": "or Accept: text/csv"}
        ],
        "responses": {
          "200": {"description": "The rows", "content": {"application/json": {"schema": {"$ref": "#/components/schemas/Series"}}, "text/csv": {}}},
          "400": {"$ref": "#/components/responses/Error"},
          "404": {"$ref": "#/components/responses/Error"}
        }
      }
    },
    "/api/campaigns": {
      "post": {
        "summary": "Queue a campaign: a liquefaction curve or a parameter sweep",
        "description": "A liquefaction curve: {\"kind\":\"liquefaction_curve\",\"sample\":{\"generate\":{...}} or {\"id\":N},\"test\":{cyclic_undrained fields},\"amplitudes\":[q_cyc/(2 p0), ...],\"seeds\":[1,2],\"max_cycles\":50}: one generation job per seed, then one cyclic undrained job per amplitude on that sample (each waits for its generation). A sweep: {\"kind\":\"sweep\",\"base\":{job spec},\"rows\":[{\"contact.mu_max\":0.5}, ...]}: one job per row, the base with the row's dotted-path overrides. Every job is validated before anything is queued; problems name the campaign's fields. The campaign and its jobs are queued in one transaction.",
        "parameters": [
          {"name": "dry_run", "in": "query", "schema": {"type": "boolean", "default": false}, "description": "only check the spec: 200 with the canonical spec (and the job count of a campaign) when it is valid, the same 400 as a submission when not; nothing is queued"}
        ],
        "requestBody": {"required": true, "content": {"application/json": {"schema": {"type": "object"}}}},
        "responses": {
          "200": {"description": "dry_run: the campaign and every job of it are valid; nothing queued", "content": {"application/json": {"schema": {"type": "object", "properties": {"valid": {"type": "boolean"}, "kind": {"type": "string"}, "jobs": {"type": "integer", "description": "how many jobs it would queue"}, "spec": {"type": "object"}}}}}},
          "201": {"description": "Queued", "headers": {"Location": {"schema": {"type": "string"}}},
                  "content": {"application/json": {"schema": {"type": "object", "properties": {"id": {"type": "integer"}, "kind": {"type": "string"}, "state": {"type": "string"}, "jobs": {"type": "array", "items": {"type": "integer"}}, "spec": {"type": "object"}}}}}},
          "400": {"$ref": "#/components/responses/Error"},
          "401": {"$ref": "#/components/responses/Error"},
          "413": {"$ref": "#/components/responses/Error"}
        }
      },
      "get": {
        "summary": "List campaigns with their state, job counts and progress",
        "parameters": [
          {"name": "offset", "in": "query", "schema": {"type": "integer", "default": 0}},
          {"name": "limit", "in": "query", "schema": {"type": "integer", "default": 50, "maximum": 500}}
        ],
        "responses": {
          "200": {"description": "A page of campaigns", "content": {"application/json": {"schema": {"type": "object", "properties": {"campaigns": {"type": "array", "items": {"$ref": "#/components/schemas/Campaign"}}}}}}},
          "400": {"$ref": "#/components/responses/Error"}
        }
      }
    },
    "/api/campaigns/{id}": {
      "parameters": [{"name": "id", "in": "path", "required": true, "schema": {"type": "integer"}}],
      "get": {
        "summary": "One campaign: state (queued, running, done, partial, failed, cancelling, cancelled), its jobs, its table; for a liquefaction curve N_liq per run (null: no liquefaction within the cap), mean and spread per amplitude, and the regression of q_cyc/(2 p0) on log10 N (capped runs left out)",
        "responses": {
          "200": {"description": "OK", "content": {"application/json": {"schema": {"$ref": "#/components/schemas/Campaign"}}}},
          "400": {"$ref": "#/components/responses/Error"},
          "404": {"$ref": "#/components/responses/Error"}
        }
      },
      "delete": {
        "summary": "Cancel a campaign: every job of it that has not ended",
        "responses": {
          "202": {"description": "Cancel requested", "content": {"application/json": {}}},
          "401": {"$ref": "#/components/responses/Error"},
          "404": {"$ref": "#/components/responses/Error"}
        }
      }
    },
    "/api/jobs/{id}/snapshot": {
      "parameters": [{"name": "id", "in": "path", "required": true, "schema": {"type": "integer"}}],
      "get": {
        "summary": "The job's sample in 3D: spheres and contact forces from its checkpoint, else its test's last snapshot, else the sample it made or started from",
        "parameters": [
          {"$ref": "#/components/parameters/SnapshotFormat"},
          {"$ref": "#/components/parameters/SnapshotPart"}
        ],
        "responses": {
          "200": {"description": "OK", "content": {"application/json": {}, "application/xml": {}}},
          "400": {"$ref": "#/components/responses/Error"},
          "404": {"$ref": "#/components/responses/Error"},
          "422": {"$ref": "#/components/responses/Error"}
        }
      }
    },
    "/api/jobs/{id}/snapshots": {
      "parameters": [{"name": "id", "in": "path", "required": true, "schema": {"type": "integer"}}],
      "get": {
        "summary": "The job's stored snapshots along its test (the 3D view's slider), by record; a job that stored none lists the one state /snapshot shows",
        "responses": {
          "200": {"description": "OK", "content": {"application/json": {"schema": {"$ref": "#/components/schemas/SnapshotList"}}}},
          "422": {"$ref": "#/components/responses/Error"}
        }
      }
    },
    "/api/jobs/{id}/snapshots/{index}": {
      "parameters": [{"name": "id", "in": "path", "required": true, "schema": {"type": "integer"}},
                     {"name": "index", "in": "path", "required": true, "schema": {"type": "integer", "minimum": 0}, "description": "its place in /snapshots, from 0"}],
      "get": {
        "summary": "One snapshot: the /snapshot JSON plus index and displacement_m (each sphere's displacement since snapshot 0, x y z flat, m), or its .vtu",
        "parameters": [
          {"$ref": "#/components/parameters/SnapshotFormat"},
          {"$ref": "#/components/parameters/SnapshotPart"}
        ],
        "responses": {
          "200": {"description": "OK", "content": {"application/json": {}, "application/xml": {}}},
          "422": {"$ref": "#/components/responses/Error"}
        }
      }
    },
    "/api/jobs/{id}/snapshots/{index}/fabric": {
      "parameters": [{"name": "id", "in": "path", "required": true, "schema": {"type": "integer"}},
                     {"name": "index", "in": "path", "required": true, "schema": {"type": "integer", "minimum": 0}}],
      "get": {
        "summary": "The rose of a snapshot's contact normals in a plane (fractions of the contacts and of their normal force per bin over 0 to 180 degrees) and its fabric tensor",
        "parameters": [
          {"name": "plane", "in": "query", "schema": {"type": "string", "enum": ["xy", "xz", "yz", "yx", "zx", "zy"], "default": "xy"}, "description": "the angle runs from the first axis toward the second; x is the axial (eps1) direction"},
          {"name": "bins", "in": "query", "schema": {"type": "integer", "minimum": 2, "maximum": 180, "default": 18}}
        ],
        "responses": {
          "200": {"description": "OK", "content": {"application/json": {"schema": {"$ref": "#/components/schemas/ContactRose"}}}},
          "422": {"$ref": "#/components/responses/Error"}
        }
      }
    },
    "/api/samples/{id}": {
      "parameters": [{"name": "id", "in": "path", "required": true, "schema": {"type": "integer"}}],
      "get": {
        "summary": "A sample (consolidated packing) made by a generation job",
        "parameters": [
          {"name": "format", "in": "query", "schema": {"type": "string", "enum": ["json", "packing"], "default": "json"}, "description": "packing: the plain-text packing (cell matrix, then x y z r per sphere)"}
        ],
        "responses": {
          "200": {"description": "OK", "content": {"application/json": {}, "text/plain": {}}},
          "400": {"$ref": "#/components/responses/Error"},
          "404": {"$ref": "#/components/responses/Error"},
          "422": {"$ref": "#/components/responses/Error"}
        }
      }
    },
    "/api/references": {
      "post": {
        "summary": "Upload a reference (laboratory) curve as CSV",
        "description": "Header: named columns with units in brackets, e.g. 'eps1 [-],q_kPa [kPa]'; '#' lines are comments.",
        "parameters": [{"name": "name", "in": "query", "required": true, "schema": {"type": "string"}}],
        "requestBody": {"required": true, "content": {"text/csv": {"schema": {"type": "string"}}}},
        "responses": {
          "201": {"description": "Stored", "content": {"application/json": {"schema": {"$ref": "#/components/schemas/Reference"}}}},
          "400": {"$ref": "#/components/responses/Error"},
          "401": {"$ref": "#/components/responses/Error"},
          "409": {"$ref": "#/components/responses/Error"},
          "413": {"$ref": "#/components/responses/Error"}
        }
      },
      "get": {
        "summary": "List references (without data)",
        "parameters": [
          {"name": "offset", "in": "query", "schema": {"type": "integer", "default": 0, "minimum": 0}},
          {"name": "limit", "in": "query", "schema": {"type": "integer", "default": 1000, "minimum": 1, "maximum": 1000}}
        ],
        "responses": {"200": {"description": "OK", "content": {"application/json": {"schema": {"type": "object", "properties": {"references": {"type": "array", "items": {"$ref": "#/components/schemas/Reference"}}, "offset": {"type": "integer"}, "limit": {"type": "integer"}, "total": {"type": "integer"}}}}}},
                      "400": {"$ref": "#/components/responses/Error"}}
      }
    },
    "/api/references/{id}": {
      "parameters": [{"name": "id", "in": "path", "required": true, "schema": {"type": "integer"}}],
      "get": {
        "summary": "A reference with its data (JSON, or CSV with format=csv / Accept: text/csv)",
        "parameters": [{"name": "format", "in": "query", "schema": {"type": "string", "enum": ["json", "csv"]}}],
        "responses": {
          "200": {"description": "OK", "content": {"application/json": {}, "text/csv": {}}},
          "404": {"$ref": "#/components/responses/Error"}
        }
      },
      "delete": {
        "summary": "Delete a reference",
        "responses": {
          "200": {"description": "Deleted", "content": {"application/json": {}}},
          "401": {"$ref": "#/components/responses/Error"},
          "404": {"$ref": "#/components/responses/Error"}
        }
      }
    },
    "/api/compare": {
      "get": {
        "summary": "Compare job curves and references against one of them",
        "description": "mode function (x monotonic along every curve): each curve y(x) is resampled by linear interpolation on 'points' evenly spaced x values over the range every curve covers; per curve the RMS and max of the difference to the reference curve, and the error at the reference's peak. mode path (x turns back along some curve, as q-p' of a cyclic test): each curve is resampled at 'points' points along its length and measured by its distance from the reference path, both ways, in fractions of the reference's extent on each axis: rms and max_abs are the RMS and largest distance, error_at_peak the difference of the largest y; no grid and no y per curve.",
        "parameters": [
          {"name": "jobs", "in": "query", "schema": {"type": "string"}, "description": "comma list of job ids"},
          {"name": "refs", "in": "query", "schema": {"type": "string"}, "description": "comma list of reference ids"},
          {"name": "x", "in": "query", "required": true, "schema": {"type": "string"}},
          {"name": "y", "in": "query", "required": true, "schema": {"type": "string"}},
          {"name": "series", "in": "query", "schema": {"type": "string", "default": "main"}},
          {"name": "points", "in": "query", "schema": {"type": "integer", "default": 200}},
          {"name": "reference", "in": "query", "schema": {"type": "string"}, "description": "ref:ID or job:ID; default the first of refs, else the first job"}
        ],
        "responses": {
          "200": {"description": "The comparison", "content": {"application/json": {"schema": {"$ref": "#/components/schemas/Comparison"}}}},
          "400": {"$ref": "#/components/responses/Error"},
          "404": {"$ref": "#/components/responses/Error"},
          "422": {"$ref": "#/components/responses/Error"}
        }
      }
    }
  },
  "components": {
    "responses": {
      "Error": {"description": "The one error shape", "content": {"application/json": {"schema": {"$ref": "#/components/schemas/Error"}}}}
    },
    "parameters": {
      "SnapshotFormat": {"name": "format", "in": "query", "schema": {"type": "string", "enum": ["json", "vtu"], "default": "json"}, "description": "vtu: a VTK XML unstructured grid (ParaView, OVITO)"},
      "SnapshotPart": {"name": "part", "in": "query", "schema": {"type": "string", "enum": ["particles", "contacts"], "default": "particles"}, "description": "with format=vtu: the spheres (with radius, coordination, mean stress, angular velocity and, from /snapshots/{index}, displacement_m), or the contacts as lines with their forces"}
    },
    "schemas": {
      "Error": {
        "type": "object", "required": ["error"],
        "properties": {"error": {"type": "object", "required": ["code", "message", "problems"],
          "properties": {
            "code": {"type": "string", "example": "invalid_spec"},
            "message": {"type": "string"},
            "problems": {"type": "array", "items": {"type": "object", "properties": {"field": {"type": "string"}, "message": {"type": "string"}}}}
          }}}
      },
      "JobSpec": {"type": "object", "required": ["kind"], "additionalProperties": true,
        "properties": {"kind": {"type": "string", "enum": ["generate", "drained", "undrained", "q_constant", "cyclic_undrained", "proportional", "circular", "program"]}, "name": {"type": "string"}, "campaign_id": {"type": "integer"}}},
      "Campaign": {"type": "object", "properties": {
        "id": {"type": "integer"}, "kind": {"type": "string", "enum": ["liquefaction_curve", "sweep"]},
        "name": {"type": "string"}, "executor": {"type": "string"}, "state": {"type": "string"},
        "counts": {"type": "object"}, "jobs_total": {"type": "integer"}, "progress": {"type": "number"},
        "spec": {"type": "object"}, "jobs": {"type": "array", "items": {"type": "object"}},
        "table": {"type": "object", "properties": {"columns": {"type": "array", "items": {"type": "string"}}, "rows": {"type": "array", "items": {"type": "array"}}}},
        "liquefaction": {"type": "object", "properties": {"runs": {"type": "array"}, "per_amplitude": {"type": "array"}, "regression": {"type": "object", "nullable": true, "properties": {"slope": {"type": "number"}, "intercept": {"type": "number"}, "r2": {"type": "number"}, "points": {"type": "integer"}}}}}}},
      "Job": {"type": "object", "properties": {
        "id": {"type": "integer"}, "kind": {"type": "string"}, "name": {"type": "string", "nullable": true, "description": "the spec's name"},
        "state": {"type": "string", "enum": ["queued", "running", "done", "failed", "cancelled"]},
        "progress": {"type": "number"}, "eta_s": {"type": "number", "nullable": true}, "stage": {"type": "string"},
        "priority": {"type": "integer"}, "attempts": {"type": "integer"}, "worker": {"type": "string", "nullable": true},
        "campaign_id": {"type": "integer", "nullable": true}, "created_ms": {"type": "integer"},
        "started_ms": {"type": "integer", "nullable": true}, "finished_ms": {"type": "integer", "nullable": true},
        "updated_ms": {"type": "integer"}, "error": {"type": "string", "nullable": true},
        "cancel_requested": {"type": "boolean"}, "has_checkpoint": {"type": "boolean"},
        "snapshots": {"type": "integer", "description": "stored snapshots of its test (/snapshots)"}, "has_sample": {"type": "boolean", "description": "it made a sample"},
        "executor": {"type": "string", "enum": ["local", "slurm"]},
        "external_id": {"type": "string", "nullable": true, "description": "its Slurm task, e.g. 4711_3"}}},
      "JobDetail": {"allOf": [{"$ref": "#/components/schemas/Job"}, {"type": "object", "properties": {
        "spec": {"type": "object"}, "summary": {"type": "object", "nullable": true},
        "series": {"type": "array", "items": {"type": "object", "properties": {"name": {"type": "string"}, "columns": {"type": "array", "items": {"type": "string"}}, "rows": {"type": "integer"}}}},
        "samples": {"type": "array", "items": {"type": "integer"}}}}]},
      "SnapshotList": {"type": "object", "properties": {
        "job_id": {"type": "integer"}, "count": {"type": "integer"},
        "snapshots": {"type": "array", "items": {"type": "object", "properties": {
          "index": {"type": "integer"}, "source": {"type": "string"},
          "record": {"type": "integer", "nullable": true, "description": "the row of the main series it was taken at (null: not a stored snapshot)"},
          "axial_strain": {"type": "number", "nullable": true}, "time_s": {"type": "number", "nullable": true, "description": "s since the loading started"},
          "end": {"type": "boolean", "description": "the test's last state"}, "bytes": {"type": "integer"}}}}}},
      "ContactRose": {"type": "object", "properties": {
        "job_id": {"type": "integer"}, "index": {"type": "integer"}, "plane": {"type": "string"}, "bins": {"type": "integer"}, "bin_deg": {"type": "number"},
        "contacts": {"type": "integer", "description": "touching contacts with a direction in the plane"},
        "count_fraction": {"type": "array", "items": {"type": "number"}}, "force_fraction": {"type": "array", "items": {"type": "number"}},
        "fabric": {"type": "array", "items": {"type": "number"}, "minItems": 9, "maxItems": 9, "description": "<n n> row-major, trace 1"},
        "anisotropy": {"type": "number", "description": "(F_aa - F_bb) / (F_aa + F_bb) of the plane's axes"}}},
      "Series": {"type": "object", "properties": {
        "job_id": {"type": "integer"}, "name": {"type": "string"}, "partial": {"type": "boolean", "description": "the job has not finished: the rows so far (written every few seconds while it runs)"}, "columns": {"type": "array", "items": {"type": "string"}},
        "rows": {"type": "integer"}, "data": {"type": "array", "description": "data[column][row]", "items": {"type": "array", "items": {"type": "number", "nullable": true}}}}},
      "Reference": {"type": "object", "properties": {
        "id": {"type": "integer"}, "name": {"type": "string"}, "columns": {"type": "array", "items": {"type": "string"}},
        "units": {"type": "object", "additionalProperties": {"type": "string"}}, "rows": {"type": "integer"}, "created_ms": {"type": "integer"}}},
      "Health": {"type": "object", "properties": {
        "status": {"type": "string"}, "version": {"type": "string"}, "database": {"type": "string"},
        "schema_version": {"type": "integer"}, "jobs": {"type": "object"}, "workers": {"type": "object", "nullable": true},
        "token_required": {"type": "boolean"}}},
      "Comparison": {"type": "object", "properties": {
        "x": {"type": "string"}, "y": {"type": "string"}, "mode": {"type": "string", "enum": ["function", "path"]}, "series": {"type": "string"}, "points": {"type": "integer"},
        "reference": {"type": "object", "properties": {"type": {"type": "string"}, "id": {"type": "integer"}}},
        "grid": {"type": "array", "items": {"type": "number"}},
        "curves": {"type": "array", "items": {"type": "object", "properties": {
          "type": {"type": "string"}, "id": {"type": "integer"}, "label": {"type": "string"},
          "y": {"type": "array", "items": {"type": "number"}}, "rms": {"type": "number"}, "max_abs": {"type": "number"},
          "error_at_peak": {"type": "number"}, "peak": {"type": "object", "properties": {"x": {"type": "number"}, "y": {"type": "number"}}}}}}}}
    }
  }
}
)json";

} // namespace

const nlohmann::json& openapi_document() {
    static const nlohmann::json doc = [] {
        auto d = nlohmann::json::parse(openapi_text);
        complete_contract(d);
        return d;
    }();
    return doc;
}

} // namespace vsl::service
