<?xml version="1.0" encoding="UTF-8" ?>
<!--
  mmt QoS for a real two-host deployment: controlled and master on different machines of one LAN, UDPv4 on every
  interface, no SHM (the peers are never on one host, and a netem qdisc on the NIC then sees every packet).
  Discovery is the default multicast; on networks without multicast add both hosts under <initialPeersList>, e.g.
    <initialPeersList><locator><udpv4><address>192.168.1.20</address></udpv4></locator></initialPeersList>
  and to keep DDS off other NICs add an <interfaceWhiteList> with the LAN address to the transport.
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
        <!-- Non-default: UDPv4 on every interface, no SHM (see the header). -->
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
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
