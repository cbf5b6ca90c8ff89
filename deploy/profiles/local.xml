<?xml version="1.0" encoding="UTF-8"?>
<!-- Footfall's `local` deployment profile (docs/deployment.md): every process on one host, over
     shared memory only. Chosen with `--profile local` or FOOTFALL_PROFILE=local. -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>footfall_local_shm</transport_id>
        <type>SHM</type>
        <!-- Each participant's segment holds the samples it has written until every reader took
             them: 4 MiB, as Footfall's default participant (services/participant.h): under the demo's
             bursts no "Buffer is being invalidated" beyond the one every process logs at its
             first send, from 512 KiB to 16 MiB (docs/deployment.md, "Shared-memory segment"). -->
        <segment_size>4194304</segment_size>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="footfall-local">
      <rtps>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>footfall_local_shm</transport_id>
        </userTransports>
        <builtin>
          <discovery_config>
            <!-- Announcements every 0.5 s (matched within 82 ms instead of up to ~3 s), lease 5 s. -->
            <leaseDuration><sec>5</sec></leaseDuration>
            <leaseAnnouncement><sec>0</sec><nanosec>500000000</nanosec></leaseAnnouncement>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
