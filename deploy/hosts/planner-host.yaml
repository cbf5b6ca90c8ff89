# Several hosts (docs/deployment.md, "Several hosts"): a planner host, one planner per CPU. Run with
# this host's address and the discovery server's:
#   FOOTFALL_INTERFACE=ADDR FOOTFALL_DISCOVERY_SERVER=SERVER footfall-launch planner-host.yaml
profile: discovery-server
processes:
  - name: planner
    command: footfall-planner
    count: ${FOOTFALL_PLANNERS:-auto}
    cpus: per-instance
    args: [--id, "{host}-{name}"]
