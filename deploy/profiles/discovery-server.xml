<?xml version="1.0" encoding="UTF-8"?>
<!-- Footfall's `discovery-server` deployment profile (docs/deployment.md): for networks without
     multicast, or too many participants for it. Every process is a client of one Fast DDS
     discovery server, started on one host with
         fastdds discovery -i 0 -l ADDRESS -p PORT
     (server id 0: GUID prefix 44.53.00.5f.45.50.52.4f.53.49.4d.41). Set on every host:
         FOOTFALL_DISCOVERY_SERVER   the server's ADDRESS (default 127.0.0.1)
         FOOTFALL_DISCOVERY_PORT     its PORT (default 11811)
         FOOTFALL_INTERFACE          this host's address on that network: UDP uses only it
                                     (default 127.0.0.1, one host)
     Data goes over UDPv4 with 4 MiB socket buffers (as `lan`), also between processes of one host.
     Chosen with `--profile discovery-server` or FOOTFALL_PROFILE=discovery-server. -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>footfall_ds_udp</transport_id>
        <type>UDPv4</type>
        <sendBufferSize>4194304</sendBufferSize>
        <receiveBufferSize>4194304</receiveBufferSize>
        <interfaceWhiteList><address>${FOOTFALL_INTERFACE:-127.0.0.1}</address></interfaceWhiteList>
      </transport_descriptor>
      <transport_descriptor>
        <transport_id>footfall_ds_server_udp</transport_id>
        <type>UDPv4</type>
        <interfaceWhiteList><address>${FOOTFALL_DISCOVERY_SERVER:-127.0.0.1}</address></interfaceWhiteList>
      </transport_descriptor>
    </transport_descriptors>
    <!-- The server (footfall-discovery): on FOOTFALL_DISCOVERY_SERVER:FOOTFALL_DISCOVERY_PORT only. -->
    <participant profile_name="footfall-discovery-server-server">
      <rtps>
        <prefix>44.53.00.5f.45.50.52.4f.53.49.4d.41</prefix>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>footfall_ds_server_udp</transport_id>
        </userTransports>
        <builtin>
          <discovery_config>
            <discoveryProtocol>SERVER</discoveryProtocol>
            <!-- A restarted server starts its discovery writers anew under the same GUID: clients
                 must have dropped the dead one first (its lease), or they keep asking the new one
                 for the old one's samples and never match through it. Lease 2 s; footfall-launch
                 restarts it after 3 s (deploy/hosts/gateway-host.yaml). -->
            <leaseDuration><sec>2</sec></leaseDuration>
            <leaseAnnouncement><sec>0</sec><nanosec>500000000</nanosec></leaseAnnouncement>
          </discovery_config>
          <metatrafficUnicastLocatorList>
            <locator>
              <udpv4>
                <address>${FOOTFALL_DISCOVERY_SERVER:-127.0.0.1}</address>
                <port>${FOOTFALL_DISCOVERY_PORT:-11811}</port>
              </udpv4>
            </locator>
          </metatrafficUnicastLocatorList>
        </builtin>
      </rtps>
    </participant>
    <participant profile_name="footfall-discovery-server">
      <rtps>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>footfall_ds_udp</transport_id>
        </userTransports>
        <sendSocketBufferSize>4194304</sendSocketBufferSize>
        <listenSocketBufferSize>4194304</listenSocketBufferSize>
        <builtin>
          <discovery_config>
            <discoveryProtocol>CLIENT</discoveryProtocol>
            <discoveryServersList>
              <RemoteServer prefix="44.53.00.5f.45.50.52.4f.53.49.4d.41">
                <metatrafficUnicastLocatorList>
                  <locator>
                    <udpv4>
                      <address>${FOOTFALL_DISCOVERY_SERVER:-127.0.0.1}</address>
                      <port>${FOOTFALL_DISCOVERY_PORT:-11811}</port>
                    </udpv4>
                  </locator>
                </metatrafficUnicastLocatorList>
              </RemoteServer>
            </discoveryServersList>
            <!-- A client pings a server it has not heard from every 0.5 s (a restarted server is
                 found again within that), lease 5 s. -->
            <clientAnnouncementPeriod><sec>0</sec><nanosec>500000000</nanosec></clientAnnouncementPeriod>
            <leaseDuration><sec>5</sec></leaseDuration>
            <leaseAnnouncement><sec>0</sec><nanosec>500000000</nanosec></leaseAnnouncement>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
