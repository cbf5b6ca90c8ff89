<?xml version="1.0" encoding="UTF-8"?>
<!-- Footfall's `lan` deployment profile (docs/deployment.md): processes on several hosts of one
     network, found by the standard multicast discovery. Shared memory between the processes of a
     host, UDPv4 between hosts with 4 MiB socket buffers: 200 kB samples took 5.8 ms median over UDP
     with the default buffers (receive overflow, fragments resent) and about 0.33 ms with 4 MiB
     (net.core.rmem_max and wmem_max must allow them). Chosen with `--profile lan` or
     FOOTFALL_PROFILE=lan. UDP uses every interface (Fast DDS has no whitelist entry meaning "all"):
     to keep it on one network, use discovery-server, whose FOOTFALL_INTERFACE does that. -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>footfall_lan_shm</transport_id>
        <type>SHM</type>
        <segment_size>4194304</segment_size>
      </transport_descriptor>
      <transport_descriptor>
        <transport_id>footfall_lan_udp</transport_id>
        <type>UDPv4</type>
        <sendBufferSize>4194304</sendBufferSize>
        <receiveBufferSize>4194304</receiveBufferSize>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="footfall-lan">
      <rtps>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>footfall_lan_shm</transport_id>
          <transport_id>footfall_lan_udp</transport_id>
        </userTransports>
        <sendSocketBufferSize>4194304</sendSocketBufferSize>
        <listenSocketBufferSize>4194304</listenSocketBufferSize>
        <builtin>
          <discovery_config>
            <leaseDuration><sec>5</sec></leaseDuration>
            <leaseAnnouncement><sec>0</sec><nanosec>500000000</nanosec></leaseAnnouncement>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
