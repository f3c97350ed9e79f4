<?xml version="1.0" encoding="UTF-8" ?>
<!-- For docker/remote-plant.yaml only: UDPv4 on the container's own interfaces, and unicast
     initial peers at the demo's fixed addresses, because multicast discovery does not cross
     the router between the controller side (10.77.11.0/24) and the plant side (10.77.12.0/24).
     Every participant announces itself to all four; a participant's own address among them is
     harmless. Used only where passed with - -profile or dds.profile. -->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <transport_descriptors>
    <transport_descriptor>
      <transport_id>remote_udp</transport_id>
      <type>UDPv4</type>
    </transport_descriptor>
  </transport_descriptors>
  <participant profile_name="fjr_remote_plant" is_default_profile="true">
    <rtps>
      <userTransports>
        <transport_id>remote_udp</transport_id>
      </userTransports>
      <useBuiltinTransports>false</useBuiltinTransports>
      <builtin>
        <discovery_config>
          <leaseDuration><sec>3</sec></leaseDuration>
          <leaseAnnouncement><nanosec>500000000</nanosec></leaseAnnouncement>
        </discovery_config>
        <initialPeersList>
          <locator><udpv4><address>10.77.11.11</address></udpv4></locator>
          <locator><udpv4><address>10.77.11.12</address></udpv4></locator>
          <locator><udpv4><address>10.77.11.13</address></udpv4></locator>
          <locator><udpv4><address>10.77.12.10</address></udpv4></locator>
        </initialPeersList>
      </builtin>
    </rtps>
  </participant>
</profiles>
