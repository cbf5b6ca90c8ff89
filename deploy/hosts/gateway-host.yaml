# Several hosts (docs/deployment.md, "Several hosts"): the host of the discovery server, the
# gateway and the warm-start service. Run on it, with this host's address on the robot network:
#   FOOTFALL_INTERFACE=ADDR FOOTFALL_DISCOVERY_SERVER=ADDR footfall-launch gateway-host.yaml
# and deploy/hosts/planner-host.yaml on every planner host (FOOTFALL_DISCOVERY_SERVER=this ADDR).
profile: discovery-server
processes:
  # Fast DDS's discovery server (the profile's server participant, on FOOTFALL_DISCOVERY_SERVER);
  # restarted if it dies, once its 2 s lease has expired at every client (the profile says why):
  # the clients find the new one (they ping it every 0.5 s).
  - name: discovery-server
    command: footfall-discovery
    restart: always
    backoff: {initial: 3, max: 10}
  - name: warmstart
    command: footfall-warmstart
    args: [--library, "${FOOTFALL_STATE:-footfall-state}/library.ffl"]
  - name: gateway
    command: footfall-gateway
    args: [--state-dir, "${FOOTFALL_STATE:-footfall-state}/gateway"]
