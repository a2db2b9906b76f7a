<?xml version="1.0" encoding="UTF-8" ?>
<!--
  mmt QoS across the internet (the 8000 km case MMT exists for): controlled and master on hosts that multicast does
  not join, addresses not known when this file is written. UDPv4 only, no SHM, no multicast at all.
  Discovery goes through a Fast DDS Discovery Server: one host runs
      fastdds discovery -i 0 -l ADDR -p PORT          (package fastdds-tools)
  and both executables get the option discovery-server ADDR:PORT (server id 0; README, "Two machines"). Without it the
  participants fall back to SIMPLE discovery by unicast to <initialPeersList> (add the other host there) — the
  alternative when a server is not wanted. Open UDP PORT on the server's host and the participants' ports
  (7400 + 250·domain + 10 + 2·participant id and + 1, i.e. 11660-11661, 11662-11663 … for domain 17) on both.
  Periods are sized for 100-500 ms round trips: a lease of 10 s (announced every 1 s) survives seconds of loss; the
  writers' heartbeats stay at 100 ms (a lost sample is repaired one round trip plus 100 ms later).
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
        <!-- Non-default: UDPv4 only, no SHM (the peers are never on one host). -->
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>udp</transport_id>
        </userTransports>
        <builtin>
          <discovery_config>
            <!-- Non-default (20 s / 3 s): long enough for a 500 ms round trip with loss. -->
            <leaseDuration><sec>10</sec></leaseDuration>
            <leaseAnnouncement><sec>1</sec></leaseAnnouncement>
          </discovery_config>
          <!-- Non-default: no multicast anywhere (the internet does not carry it). -->
          <avoid_builtin_multicast>true</avoid_builtin_multicast>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
