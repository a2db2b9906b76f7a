<?xml version="1.0" encoding="UTF-8" ?>
<!--
  mmt endpoint QoS: every data_writer and data_reader profile, for every deployment. The participant files (mmt.xml,
  lan.xml, wan.xml, compose.xml, secure.xml) hold only the participant and its transports; the executables load
  this file beside the one --qos names (common/dds/participant.cpp, load_qos_profiles): endpoints.xml next to it,
  else this one. A --qos file that defines endpoint profiles of its own is taken as complete, and this file is not
  loaded.
  Fast DDS 2.9 rules: history and resource limits go under <topic>; one bad element rejects the whole file.
  Profile names are mirrored in common/dds/names.hpp.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <!-- mmt/scene: sent once, must arrive, late joiners need it (thesis §4.3 "discovery" packets). -->
    <data_writer profile_name="scene_writer">
      <topic><historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos></topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <!-- Non-default: disable data-sharing so every sample takes the transport path (UDP, or SHM where a
             participant file uses it) that the latency benchmark measures and the network emulator can delay. -->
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
