<?xml version="1.0" encoding="UTF-8" ?>
<!--
  mmt QoS for docker-compose (docker/docker-compose.yml): the two services on one bridge network, UDP ONLY, so
  every packet leaves through eth0 where `tc qdisc ... netem` delays it (SHM, or a shared loopback, would bypass
  netem). Discovery is unicast to the service names (Fast DDS resolves them when the file is loaded, inside the
  containers), because multicast on docker bridge networks is not dependable.
  The endpoint profiles (data_writer, data_reader) are in qos/endpoints.xml, loaded beside this file.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>udp</transport_id>
        <type>UDPv4</type>
      </transport_descriptor>
    </transport_descriptors>

    <participant profile_name="mmt_participant" is_default_profile="true">
      <!-- Non-default: domain 17 keeps mmt away from other DDS apps on domain 0. -->
      <domainId>17</domainId>
      <rtps>
        <name>mmt</name>
        <!-- Non-default: UDPv4 only (no SHM), so netem on eth0 sees every packet. -->
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>udp</transport_id>
        </userTransports>
        <builtin>
          <discovery_config>
            <!-- Non-default (20 s / 3 s): a restarted peer is noticed within 3 s and rediscovered within 0.5 s. -->
            <leaseDuration><sec>3</sec></leaseDuration>
            <leaseAnnouncement><nanosec>500000000</nanosec></leaseAnnouncement>
          </discovery_config>
          <!-- Non-default: unicast discovery by compose service name (see the header). -->
          <initialPeersList>
            <locator><udpv4><address>controlled</address></udpv4></locator>
            <locator><udpv4><address>master</address></udpv4></locator>
          </initialPeersList>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
