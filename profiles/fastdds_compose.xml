<?xml version="1.0" encoding="UTF-8" ?>
<!-- An explicit, non-default profile for containers on one compose network: UDPv4 on the
     container's own interfaces (no shared memory across containers). The project's default
     participants stay loopback-only; this file is used only where passed with - -profile. -->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <transport_descriptors>
    <transport_descriptor>
      <transport_id>compose_udp</transport_id>
      <type>UDPv4</type>
    </transport_descriptor>
  </transport_descriptors>
  <participant profile_name="fjr_compose" is_default_profile="true">
    <rtps>
      <userTransports>
        <transport_id>compose_udp</transport_id>
      </userTransports>
      <useBuiltinTransports>false</useBuiltinTransports>
      <builtin>
        <discovery_config>
          <leaseDuration><sec>3</sec></leaseDuration>
          <leaseAnnouncement><nanosec>500000000</nanosec></leaseAnnouncement>
        </discovery_config>
      </builtin>
    </rtps>
  </participant>
</profiles>
