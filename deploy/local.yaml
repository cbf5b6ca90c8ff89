# The whole pipeline on one host: `footfall-launch deploy/local.yaml` (docs/deployment.md), then,
# from the same host and with no flags, `footfall plan --problem examples/hopper_block_towr.yaml`.
# The domain is Footfall's default (FOOTFALL_DOMAIN, else 0) and so is the transport: the client
# finds the pipeline as it is. Relative paths are relative to the directory footfall-launch runs in;
# FOOTFALL_STATE (default footfall-state) holds the warm-start library and the gateways' state.
stop_timeout: 5
processes:
  # The topic recorder (footfall-record, issue 15), where it is installed; first, so that it hears
  # every writer from its start (docs/logs.md).
  - name: recorder
    command: footfall-record
    optional: true
    args: [--zstd, --out, "${FOOTFALL_STATE:-footfall-state}/recording.mcap"]
  - name: warmstart
    command: footfall-warmstart
    args: [--library, "${FOOTFALL_STATE:-footfall-state}/library.ffl",
           --library-requires-referee, "${FOOTFALL_LIBRARY_REQUIRES_REFEREE:-on}"]
  - name: gateway
    command: footfall-gateway
    # --weigh-gaits on: a discovered gait is refined phase-based (59.9), a given one weighed
    # against a discovered one (docs/deployment.md).
    args: [--state-dir, "${FOOTFALL_STATE:-footfall-state}/gateway", --weigh-gaits, "on"]
  # A hot standby: answers within 0.65 s of the active gateway's death (docs/topics.md).
  - name: gateway-standby
    command: footfall-gateway
    args: [--state-dir, "${FOOTFALL_STATE:-footfall-state}/gateway-standby", --weigh-gaits, "on"]
  # One planner per CPU, each pinned to its own.
  - name: planner
    command: footfall-planner
    count: ${FOOTFALL_PLANNERS:-auto}
    cpus: per-instance
    args: [--id, "{host}-{name}"]
