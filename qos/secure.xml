<?xml version="1.0" encoding="UTF-8" ?>
<!--
  mmt SECURED QoS (DDS Security): qos/mmt.xml plus PKI-DH authentication, Access-Permissions access control and
  AES-GCM-GMAC encryption. LOOPBACK ONLY, exactly like qos/mmt.xml: the same UDPv4-on-127.0.0.1 transport.
  This file is a TEMPLATE: @SECURITY_DIR@ (absolute directory with the CA, certificates, signed governance and
  permissions) and @IDENTITY@ (controlled or master) are filled in by scripts/make-security.sh, which writes one
  ready file per node: DIR/controlled.xml and DIR/master.xml. Never commit the generated keys.
  Every value below except the properties is qos/mmt.xml's; keep the two in step. The endpoint profiles are in
  qos/endpoints.xml, which the executables load beside this file (or from the source tree, for DIR/*.xml).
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
        <!-- Non-default: DDS Security. Authentication by the CA's certificates (PKI-DH), join and topic access by
             the signed governance and permissions, and AES-GCM encryption of RTPS, discovery and data
             (governance.xml: *_protection_kind ENCRYPT). -->
        <propertiesPolicy>
          <properties>
            <property><name>dds.sec.auth.plugin</name><value>builtin.PKI-DH</value></property>
            <property><name>dds.sec.auth.builtin.PKI-DH.identity_ca</name><value>file://@SECURITY_DIR@/ca.pem</value></property>
            <property><name>dds.sec.auth.builtin.PKI-DH.identity_certificate</name><value>file://@SECURITY_DIR@/@IDENTITY@.pem</value></property>
            <property><name>dds.sec.auth.builtin.PKI-DH.private_key</name><value>file://@SECURITY_DIR@/@IDENTITY@.key</value></property>
            <property><name>dds.sec.access.plugin</name><value>builtin.Access-Permissions</value></property>
            <property><name>dds.sec.access.builtin.Access-Permissions.permissions_ca</name><value>file://@SECURITY_DIR@/ca.pem</value></property>
            <property><name>dds.sec.access.builtin.Access-Permissions.governance</name><value>file://@SECURITY_DIR@/governance.p7s</value></property>
            <property><name>dds.sec.access.builtin.Access-Permissions.permissions</name><value>file://@SECURITY_DIR@/permissions.p7s</value></property>
            <property><name>dds.sec.crypto.plugin</name><value>builtin.AES-GCM-GMAC</value></property>
          </properties>
        </propertiesPolicy>
      </rtps>
    </participant>
  </profiles>
</dds>
