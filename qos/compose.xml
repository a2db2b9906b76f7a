<?xml version="1.0" encoding="UTF-8" ?>
<!--
  mmt QoS for docker-compose (docker/docker-compose.yml): the two services on one bridge network, UDP ONLY, so
  every packet leaves through eth0 where `tc qdisc ... netem` delays it (SHM, or a shared loopback, would bypass
  netem). Discovery is unicast to the service names (Fast DDS resolves them when the file is loaded, inside the
  containers), because multicast on docker bridge networks is not dependable.
  The endpoint profiles below are the same as qos/mmt.xml's; keep them in step.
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

    <!-- mmt/scene: sent once, must arrive, late joiners need it (thesis §4.3 "discovery" packets). -->
    <data_writer profile_name="scene_writer">
      <topic><historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos></topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <!-- Non-default: disable data-sharing so every sample takes the transport path (SHM/UDP) that the
             latency benchmark measures and the network emulator can delay. -->
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <!-- Non-default (3 s): repair a lost discovery sample within ~100 ms instead of seconds. -->
      <times><heartbeatPeriod><nanosec>100000000</nanosec></heartbeatPeriod></times>
    </data_writer>
    <data_reader profile_name="scene_reader">
      <topic><historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos></topic>
      <qos>
        <!-- Non-default (reader default is best-effort/volatile): must match the writer and get the history. -->
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
    </data_reader>

    <!-- mmt/objects: keyed by object_id, the latest descriptor of every object, late joiners included. -->
    <data_writer profile_name="objects_writer">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
        <!-- Non-default: max_instances is 10 by default; a scene may hold more objects. -->
        <resourceLimitsQos>
          <max_samples>256</max_samples>
          <max_instances>256</max_instances>
          <max_samples_per_instance>1</max_samples_per_instance>
        </resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <!-- Non-default (3 s): repair a lost discovery sample within ~100 ms instead of seconds. -->
      <times><heartbeatPeriod><nanosec>100000000</nanosec></heartbeatPeriod></times>
    </data_writer>
    <data_reader profile_name="objects_reader">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
        <resourceLimitsQos>
          <max_samples>256</max_samples>
          <max_instances>256</max_instances>
          <max_samples_per_instance>1</max_samples_per_instance>
        </resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
    </data_reader>

    <!-- mmt/poses and mmt/ground_truth: per-frame maintenance; the next frame supersedes a lost one, so
         best-effort (a reliable writer could block the tracking thread) and only the latest per object. -->
    <data_writer profile_name="poses_writer">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
        <resourceLimitsQos><max_samples>256</max_samples><max_instances>256</max_instances>
          <max_samples_per_instance>1</max_samples_per_instance></resourceLimitsQos>
      </topic>
      <qos>
        <!-- Non-default (writer default is reliable): never block or retransmit a stale pose. -->
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <!-- Non-default (writer default is transient-local): a late joiner wants the next pose, not an old one. -->
        <durability><kind>VOLATILE</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
        <!-- Non-default (infinite): a tracker that stops publishing (30 Hz, p99 ~30 ms) is counted within 200 ms.
             Must be <= the reader's deadline, or the pair never matches. -->
        <deadline><period><nanosec>200000000</nanosec></period></deadline>
        <!-- Non-default (infinite lease): a frozen or cut-off controlled node is seen as not alive after 1 s,
             well before the 3 s participant lease; announced every 250 ms so one lost announcement is harmless. -->
        <liveliness>
          <kind>AUTOMATIC</kind>
          <lease_duration><sec>1</sec></lease_duration>
          <announcement_period><nanosec>250000000</nanosec></announcement_period>
        </liveliness>
      </qos>
    </data_writer>
    <data_reader profile_name="poses_reader">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
        <resourceLimitsQos><max_samples>256</max_samples><max_instances>256</max_instances>
          <max_samples_per_instance>1</max_samples_per_instance></resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
        <!-- Non-default: a pose gap over 250 ms (several lost frames, a stalled tracker or a paused link) counts as
             a missed deadline in the master's status and summary; >= the writer's 200 ms so they match. -->
        <deadline><period><nanosec>250000000</nanosec></period></deadline>
        <!-- Non-default: accept the writer's 1 s automatic liveliness (a reader lease must be >= the writer's). -->
        <liveliness>
          <kind>AUTOMATIC</kind>
          <lease_duration><sec>1</sec></lease_duration>
        </liveliness>
      </qos>
    </data_reader>

    <!-- mmt/operator: the operator station's device/proxy state at 250 Hz, latest wins. Exclusively owned: the
         slave receives only the strongest live writer's samples (each master's strength is its
         --operator-strength), so a second station stands by or observes without moving anything, and takes
         over when the owner leaves or its liveliness lapses (0.3 s lease: a killed, frozen or cut-off station).
         MANUAL_BY_TOPIC: each write asserts the writer's own liveliness; Fast DDS 2.9's AUTOMATIC kind kept a
         killed writer alive while another participant's writer announced (Handover.AKilledStations...). -->
    <data_writer profile_name="operator_writer">
      <topic><historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos></topic>
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
        <ownership><kind>EXCLUSIVE</kind></ownership>
        <liveliness>
          <kind>MANUAL_BY_TOPIC</kind>
          <lease_duration><sec>0</sec><nanosec>300000000</nanosec></lease_duration>
          <announcement_period><sec>0</sec><nanosec>100000000</nanosec></announcement_period>
        </liveliness>
      </qos>
    </data_writer>
    <data_reader profile_name="operator_reader">
      <topic><historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos></topic>
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
        <ownership><kind>EXCLUSIVE</kind></ownership>
        <liveliness>
          <kind>MANUAL_BY_TOPIC</kind>
          <lease_duration><sec>0</sec><nanosec>300000000</nanosec></lease_duration>
        </liveliness>
      </qos>
    </data_reader>

    <!-- mmt/slave: the slave's state at >= 250 Hz, best effort; the master pairs each sample with the
         operator command it executed (transparency), so its reader keeps a few. -->
    <data_writer profile_name="slave_writer">
      <topic><historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos></topic>
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
    </data_writer>
    <data_reader profile_name="slave_reader">
      <topic><historyQos><kind>KEEP_LAST</kind><depth>8</depth></historyQos></topic>
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
    </data_reader>

    <!-- mmt/status: 1 Hz monitoring from both nodes; keep a few so two nodes' samples do not evict each other. -->
    <data_writer profile_name="status_writer">
      <topic><historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos></topic>
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
    </data_writer>
    <data_reader profile_name="status_reader">
      <!-- Non-default depth: two writers (controlled and master) share the topic. -->
      <topic><historyQos><kind>KEEP_LAST</kind><depth>4</depth></historyQos></topic>
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
    </data_reader>
  </profiles>
</dds>
