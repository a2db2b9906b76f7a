<?xml version="1.0" encoding="UTF-8" ?>
<!--
  mmt default QoS: LOOPBACK ONLY. Both domains on one host talk over UDPv4 on 127.0.0.1 (no shared memory, see
  the participant); DDS never sends on any other interface, so this file is safe on shared developer and CI machines.
  For two hosts use qos/lan.xml; for docker-compose use qos/compose.xml.
  Fast DDS 2.9 rules: history and resource limits go under <topic>; one bad element rejects the whole file.
  The endpoint profiles (data_writer, data_reader) are in qos/endpoints.xml, loaded beside this file; profile
  names are mirrored in common/dds/names.hpp.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>udp_loopback</transport_id>
        <type>UDPv4</type>
        <!-- Non-default: bind and send on 127.0.0.1 only (the default is every interface). -->
        <interfaceWhiteList>
          <address>127.0.0.1</address>
        </interfaceWhiteList>
        <!-- Non-default (4): unicast discovery probes participant ids 0-15 on 127.0.0.1 (see initialPeersList). -->
        <maxInitialPeersRange>16</maxInitialPeersRange>
      </transport_descriptor>
    </transport_descriptors>

    <participant profile_name="mmt_participant" is_default_profile="true">
      <!-- Non-default: domain 17 keeps mmt away from other DDS apps on domain 0. The executables override it with their domain option. -->
      <domainId>17</domainId>
      <rtps>
        <name>mmt</name>
        <!-- Non-default: replace the builtin transports (UDPv4 on all interfaces + SHM) with loopback UDP only.
             No SHM: after a kill -9 and restart, Fast DDS 2.9's SHM keeps writing into the dead peer's segment for
             1.3-2.7 s, while UDP reaches the new process at once; at 1 kHz SHM saved only ~15 us (mmt-bench-latency). -->
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>udp_loopback</transport_id>
        </userTransports>
        <builtin>
          <!-- Non-default: discovery by unicast on 127.0.0.1 (multicast on `lo` is not guaranteed). -->
          <initialPeersList>
            <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
          </initialPeersList>
          <discovery_config>
            <!-- Non-default (20 s / 3 s): a killed peer is dropped within 3 s; a restarted one is found at once. -->
            <leaseDuration><sec>3</sec></leaseDuration>
            <leaseAnnouncement><nanosec>500000000</nanosec></leaseAnnouncement>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
