openapi: 3.1.0
info:
  title: meshrig
  version: 0.1.0
  summary: Turns a character mesh into a rig (skeleton, skinning weights, COLLADA/glTF/JSON).
  description: |
    Jobs are asynchronous: POST a mesh, get 202 and a job; follow it with GET or
    Server-Sent Events; download the results when it has `succeeded`.

    A 202 means the upload is on disk (fsync'd) and the job is recorded in the
    store; it survives a crash or `kill -9` of the server and runs after a restart.

    The mesh is read and checked by a worker, not by the POST handler: a mesh the
    pipeline cannot take (open, non-manifold, several components, malformed bytes,
    over the vertex limit) gives a job that ends `failed` with the intake's error
    code and message in `error`, and every result download of that job then answers
    with the error's HTTP status (422 for `open_mesh`, 413 for `too_large`, ...).

    Every error body is `{"error": {"code": "...", "message": "..."}}`.
servers:
  - url: http://127.0.0.1:8080
security:
  - {}
  - bearer: []
tags:
  - name: jobs
  - name: results
  - name: operations
paths:
  /api/v1/jobs:
    post:
      tags: [jobs]
      operationId: createJob
      summary: Upload a mesh and queue a rigging job.
      description: |
        Either the raw mesh bytes as the body (format from `format`, else from the
        extension of `name`, else sniffed), or `multipart/form-data` with a `mesh`
        file part (its filename gives name and format) and an optional `options` JSON
        part. Options may also be given as query parameters (raw uploads).
        The same bytes with the same name and options are answered from the stored
        result: the new job is `succeeded` at once with `cached: true`.
        The body is streamed to disk; a declared `Content-Length` over the limit is
        refused before it is read (also on `Expect: 100-continue`), a chunked body
        as soon as it grows over the limit.
      parameters:
        - {name: format, in: query, schema: {type: string, enum: [obj, off, ply, stl]}}
        - {name: name, in: query, description: "display name, e.g. elephant.off (never used as a path)", schema: {type: string, maxLength: 200}}
        - {name: max_influences, in: query, schema: {type: integer, minimum: 1, maximum: 8}}
        - {name: detail, in: query, schema: {type: number, minimum: 0, maximum: 1}}
        - {name: max_joints, in: query, schema: {type: integer, minimum: 0, maximum: 1000}}
        - {name: fill_holes, in: query, description: "fill holes of at most N boundary edges first (true: 200; 0 or false: off)", schema: {oneOf: [{type: integer, minimum: 0, maximum: 1000}, {type: boolean}]}}
        - {name: up_axis, in: query, schema: {type: string, enum: [y, z]}}
        - {name: extraction, in: query, description: "stable (the default: a remeshed proxy) or qem (the QEM proxy); see JobOptions", schema: {type: string, enum: [stable, qem], default: stable}}
        - {name: outputs, in: query, description: comma-separated output names, schema: {type: string, example: "skeleton.json,rig.glb"}}
      requestBody:
        required: true
        content:
          application/octet-stream:
            schema: {type: string, contentMediaType: application/octet-stream}
          multipart/form-data:
            schema:
              type: object
              required: [mesh]
              properties:
                mesh: {type: string, contentMediaType: application/octet-stream}
                options: {$ref: '#/components/schemas/JobOptions'}
            encoding:
              options: {contentType: application/json}
      responses:
        '202':
          description: Accepted; the upload is on disk.
          headers:
            Location: {schema: {type: string}, description: "/api/v1/jobs/ID"}
          content:
            application/json:
              schema: {$ref: '#/components/schemas/Job'}
        '400': {$ref: '#/components/responses/BadRequest'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '413': {$ref: '#/components/responses/TooLarge'}
        '415': {$ref: '#/components/responses/UnsupportedFormat'}
        '429': {$ref: '#/components/responses/QueueFull'}
        '503': {$ref: '#/components/responses/NotReady'}
    get:
      tags: [jobs]
      operationId: listJobs
      summary: Jobs, newest first, paginated.
      parameters:
        - {name: limit, in: query, schema: {type: integer, minimum: 1, maximum: 500, default: 50}}
        - {name: cursor, in: query, description: next_cursor of the previous page, schema: {type: string}}
        - {name: state, in: query, schema: {$ref: '#/components/schemas/JobState'}}
      responses:
        '200':
          description: A page of jobs.
          content:
            application/json:
              schema:
                type: object
                required: [jobs, next_cursor, next]
                properties:
                  jobs: {type: array, items: {$ref: '#/components/schemas/Job'}}
                  next_cursor: {type: [string, 'null']}
                  next: {type: [string, 'null'], description: URL of the next page}
        '400': {$ref: '#/components/responses/BadRequest'}
        '401': {$ref: '#/components/responses/Unauthorized'}
  /api/v1/jobs/{id}:
    parameters:
      - $ref: '#/components/parameters/JobId'
    get:
      tags: [jobs]
      operationId: getJob
      summary: State, stage, progress, timestamps, per-stage seconds, error, links.
      responses:
        '200':
          description: The job.
          content:
            application/json:
              schema: {$ref: '#/components/schemas/Job'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '404': {$ref: '#/components/responses/NotFound'}
    delete:
      tags: [jobs]
      operationId: deleteJob
      summary: Cancel (if running, within a second) and delete the job and its files.
      responses:
        '204': {description: Deleted.}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '404': {$ref: '#/components/responses/NotFound'}
  /api/v1/jobs/{id}/cancel:
    parameters:
      - $ref: '#/components/parameters/JobId'
    post:
      tags: [jobs]
      operationId: cancelJob
      summary: Cancel a queued or running job; it ends `canceled` (within a second) and stays listed.
      responses:
        '200':
          description: The job (a running job may still show `running` for up to a second).
          content:
            application/json:
              schema: {$ref: '#/components/schemas/Job'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '404': {$ref: '#/components/responses/NotFound'}
  /api/v1/jobs/{id}/events:
    parameters:
      - $ref: '#/components/parameters/JobId'
    get:
      tags: [jobs]
      operationId: jobEvents
      summary: Server-Sent Events of the job's state and progress.
      description: |
        `event: job` with the Job JSON as data, first at once and then on every
        change (progress at most ten times a second); the stream ends after a terminal
        state. `event: deleted` if the job is deleted. A comment line every 15 s
        keeps idle connections open.
      responses:
        '200':
          description: The event stream.
          content:
            text/event-stream:
              schema: {type: string}
              example: "retry: 2000\nevent: job\ndata: {\"id\":\"...\",\"state\":\"running\",\"stage\":\"contraction\",\"progress\":0.31}\n\n"
        '401': {$ref: '#/components/responses/Unauthorized'}
        '404': {$ref: '#/components/responses/NotFound'}
  /api/v1/jobs/{id}/skeleton.json:
    parameters:
      - $ref: '#/components/parameters/JobId'
    get:
      tags: [results]
      operationId: getSkeletonJson
      summary: Skeleton JSON v1 (joints, parents, positions, weights).
      responses:
        '200':
          description: The file (Content-Disposition attachment).
          headers:
            Content-Disposition: {schema: {type: string}}
            ETag: {schema: {type: string}, description: the file's SHA-256}
          content:
            application/json:
              schema: {type: object}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '404': {$ref: '#/components/responses/NotFound'}
        '409': {$ref: '#/components/responses/NotFinished'}
        '413': {$ref: '#/components/responses/TooLarge'}
        '415': {$ref: '#/components/responses/UnsupportedFormat'}
        '422': {$ref: '#/components/responses/Unprocessable'}
        '500': {$ref: '#/components/responses/Internal'}
  /api/v1/jobs/{id}/rig.dae:
    parameters:
      - $ref: '#/components/parameters/JobId'
    get:
      tags: [results]
      operationId: getCollada
      summary: COLLADA 1.5 file with the mesh, the joints and the skin.
      responses:
        '200':
          description: The file (Content-Disposition attachment).
          headers:
            Content-Disposition: {schema: {type: string}}
          content:
            model/vnd.collada+xml:
              schema: {type: string}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '404': {$ref: '#/components/responses/NotFound'}
        '409': {$ref: '#/components/responses/NotFinished'}
        '422': {$ref: '#/components/responses/Unprocessable'}
        '500': {$ref: '#/components/responses/Internal'}
  /api/v1/jobs/{id}/rig.glb:
    parameters:
      - $ref: '#/components/parameters/JobId'
    get:
      tags: [results]
      operationId: getGlb
      summary: glTF 2.0 binary with the skinned mesh.
      responses:
        '200':
          description: The file (Content-Disposition attachment).
          headers:
            Content-Disposition: {schema: {type: string}}
          content:
            model/gltf-binary:
              schema: {type: string, contentMediaType: model/gltf-binary}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '404': {$ref: '#/components/responses/NotFound'}
        '409': {$ref: '#/components/responses/NotFinished'}
        '422': {$ref: '#/components/responses/Unprocessable'}
        '500': {$ref: '#/components/responses/Internal'}
  /api/v1/jobs/{id}/mesh:
    parameters:
      - $ref: '#/components/parameters/JobId'
    get:
      tags: [results]
      operationId: getMesh
      summary: The uploaded mesh, byte for byte (any state).
      responses:
        '200':
          description: The upload.
          content:
            application/octet-stream:
              schema: {type: string}
            model/obj:
              schema: {type: string}
            model/stl:
              schema: {type: string}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '404': {$ref: '#/components/responses/NotFound'}
        '500': {$ref: '#/components/responses/Internal'}
  /api/v1/jobs/{id}/skeleton:
    parameters:
      - $ref: '#/components/parameters/JobId'
    put:
      tags: [jobs]
      operationId: reskin
      summary: Upload an edited skeleton JSON; a new job re-skins the job's original mesh with it.
      description: The skeleton is checked at once (one tree, finite positions, unique names).
      parameters:
        - {name: max_influences, in: query, schema: {type: integer, minimum: 1, maximum: 8}}
      requestBody:
        required: true
        content:
          application/json:
            schema: {type: object, description: Skeleton JSON v1 (extra fields ignored)}
      responses:
        '202':
          description: The new job (kind reskin, parent_id = id).
          headers:
            Location: {schema: {type: string}}
          content:
            application/json:
              schema: {$ref: '#/components/schemas/Job'}
        '400': {$ref: '#/components/responses/BadRequest'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '404': {$ref: '#/components/responses/NotFound'}
        '413': {$ref: '#/components/responses/TooLarge'}
        '422': {$ref: '#/components/responses/Unprocessable'}
        '429': {$ref: '#/components/responses/QueueFull'}
        '503': {$ref: '#/components/responses/NotReady'}
  /healthz:
    get:
      tags: [operations]
      operationId: health
      summary: Alive (never needs the API key).
      security: [{}]
      responses:
        '200':
          description: Alive.
          content:
            application/json:
              schema: {type: object, properties: {status: {const: ok}}}
  /readyz:
    get:
      tags: [operations]
      operationId: ready
      summary: Store open and workers up; 503 while starting or shutting down.
      security: [{}]
      responses:
        '200':
          description: Ready.
          content:
            application/json:
              schema: {type: object, properties: {status: {const: ready}}}
        '503': {$ref: '#/components/responses/NotReady'}
  /metrics:
    get:
      tags: [operations]
      operationId: metrics
      summary: Prometheus text format.
      description: |
        meshrig_jobs{state}, meshrig_queue_depth, meshrig_queue_capacity, meshrig_workers,
        meshrig_workers_busy, meshrig_ready, meshrig_http_requests_total{status},
        meshrig_http_request_duration_seconds (histogram), meshrig_jobs_finished_total{state},
        meshrig_job_duration_seconds (histogram), meshrig_cache_hits_total, meshrig_upload_bytes_total.
      security: [{}]
      responses:
        '200':
          description: Metrics.
          content:
            text/plain:
              schema: {type: string}
components:
  securitySchemes:
    bearer:
      type: http
      scheme: bearer
      description: Needed on every /api call when the server runs with --api-key.
  parameters:
    JobId:
      name: id
      in: path
      required: true
      description: 32 lowercase hex characters (128 random bits).
      schema: {type: string, pattern: '^[0-9a-f]{32}$'}
  schemas:
    JobState:
      type: string
      enum: [queued, running, succeeded, failed, canceled]
    JobOptions:
      type: object
      additionalProperties: false
      properties:
        max_influences: {type: integer, minimum: 1, maximum: 8, default: 4, description: joints per vertex}
        detail: {type: number, minimum: 0, maximum: 1, default: 0.5, description: "fewer (0) to more (1) joints; in the stable extraction the spacing of the joints along end branches, 0.06 x 2^(1 - 2 detail) of the bounding-box diagonal"}
        max_joints: {type: integer, minimum: 0, maximum: 1000, default: 0, description: 0 = no cap}
        fill_holes:
          oneOf: [{type: integer, minimum: 0, maximum: 1000}, {type: boolean}]
          default: 0
          description: |
            0 (or false): an open mesh fails with open_mesh. N (3..1000): holes of at most N
            boundary edges are closed before the extraction (true: 200); larger ones stay
            open and the job fails with open_mesh. The result files keep the mesh as
            uploaded; skeleton.json's `mesh` then tells `holes_filled` and
            `hole_edges_filled`. Jobs echo the number.
        up_axis: {type: string, enum: [y, z], default: y, description: COLLADA up axis}
        extraction:
          type: string
          enum: [stable, qem]
          default: stable
          description: |
            stable: the skeleton is extracted from an isotropically remeshed proxy with the
            intrinsic Delaunay Laplacian; its leaves and joints stay within 0.03
            bounding-box diagonals after Loop subdivision on man, homer and elephant, the
            same at any scale.
            qem: from a QEM-decimated proxy with the cotangent Laplacian (the default
            until session 7; its old name "default" is still read and echoed as "qem").
        outputs:
          type: array
          minItems: 1
          items: {type: string, enum: [skeleton.json, rig.dae, rig.glb]}
          default: [skeleton.json, rig.dae, rig.glb]
    Error:
      type: object
      required: [error]
      properties:
        error:
          type: object
          required: [code, message]
          properties:
            code:
              type: string
              description: |
                Request codes: bad_request, invalid_options, unauthorized, not_found,
                method_not_allowed, not_finished, canceled, too_large, unsupported_format,
                queue_full, not_ready, io_error, internal. Job codes (the pipeline's):
                malformed_file, unsupported_format, empty_mesh, too_large, open_mesh,
                non_manifold, multiple_components, non_finite, invalid_options,
                invalid_skeleton, io_error, canceled, timeout, internal.
            message: {type: string}
    Job:
      type: object
      required: [id, kind, name, state, stage, progress, options, created_at, links]
      properties:
        id: {type: string, pattern: '^[0-9a-f]{32}$'}
        kind: {type: string, enum: [rig, reskin]}
        name: {type: string}
        format: {type: [string, 'null'], enum: [obj, off, ply, stl, null]}
        state: {$ref: '#/components/schemas/JobState'}
        stage: {type: string, description: 'intake, fill_holes (with the fill_holes option), decimation, contraction, surgery, refinement, joint_tree, weights, export, done'}
        progress: {type: number, minimum: 0, maximum: 1}
        options: {$ref: '#/components/schemas/JobOptions'}
        created_at: {type: number, description: Unix seconds}
        started_at: {type: [number, 'null']}
        finished_at: {type: [number, 'null']}
        stage_seconds:
          type: array
          items:
            type: object
            properties:
              stage: {type: string}
              seconds: {type: number}
        error:
          oneOf:
            - type: 'null'
            - type: object
              required: [code, message, status]
              properties:
                code: {type: string}
                message: {type: string}
                status: {type: integer, description: the HTTP status this error maps to}
        mesh_bytes: {type: integer}
        cached: {type: boolean, description: answered from a stored result}
        fill_holes:
          type: object
          description: with the fill_holes option, once the mesh was read
          properties:
            holes_filled: {type: integer}
            edges_filled: {type: integer}
        attempts: {type: integer, description: times a worker started it (a restart adds one)}
        parent_id: {type: string, description: reskin jobs}
        links:
          type: object
          properties:
            self: {type: string}
            events: {type: string}
            mesh: {type: string}
            results:
              type: object
              description: output name -> URL, once succeeded
              additionalProperties: {type: string}
  responses:
    BadRequest:
      description: Bad request or options (bad_request, invalid_options).
      content: {application/json: {schema: {$ref: '#/components/schemas/Error'}}}
    Unauthorized:
      description: Missing or wrong API key (unauthorized).
      headers:
        WWW-Authenticate: {schema: {type: string}}
      content: {application/json: {schema: {$ref: '#/components/schemas/Error'}}}
    NotFound:
      description: Unknown job or output (not_found).
      content: {application/json: {schema: {$ref: '#/components/schemas/Error'}}}
    NotFinished:
      description: The job is queued or running (not_finished), or was canceled (canceled).
      content: {application/json: {schema: {$ref: '#/components/schemas/Error'}}}
    TooLarge:
      description: Upload over --max-upload-mb, or a mesh over --max-vertices (too_large).
      content: {application/json: {schema: {$ref: '#/components/schemas/Error'}}}
    UnsupportedFormat:
      description: Unknown format (unsupported_format).
      content: {application/json: {schema: {$ref: '#/components/schemas/Error'}}}
    Unprocessable:
      description: The job failed on its mesh or skeleton (open_mesh, non_manifold, multiple_components, malformed_file, empty_mesh, non_finite, invalid_skeleton).
      content: {application/json: {schema: {$ref: '#/components/schemas/Error'}}}
    QueueFull:
      description: The queue holds --queue-capacity jobs (queue_full).
      headers:
        Retry-After: {schema: {type: integer}, description: seconds}
      content: {application/json: {schema: {$ref: '#/components/schemas/Error'}}}
    NotReady:
      description: Starting or shutting down (not_ready).
      headers:
        Retry-After: {schema: {type: integer}}
      content: {application/json: {schema: {$ref: '#/components/schemas/Error'}}}
    Internal:
      description: A stored file failed its hash check, or a bug (io_error, internal; 504 for timeout).
      content: {application/json: {schema: {$ref: '#/components/schemas/Error'}}}
