<?xml version="1.0" encoding="UTF-8" ?>
<!--
  The default Fast DDS profile of masl_ros processes: DDS on this machine only.

  UDPv4 only on the loopback interface, shared memory between processes, no multicast:
  discovery by unicast to 127.0.0.1 (participants 0..31 of the domain), so no socket is
  bound to 0.0.0.0 or to an external address. Loaded through FASTRTPS_DEFAULT_PROFILES_FILE
  (Fast DDS 2.x, the Jazzy wheels) and FASTDDS_DEFAULT_PROFILES_FILE (3.x) unless either is
  set already; with it the processes use ROS_AUTOMATIC_DISCOVERY_RANGE=SYSTEM_DEFAULT (this
  profile), as rmw's LOCALHOST range adds a metatraffic locator on every interface.
  For a graph across hosts see the README ("Sockets and hosts").
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>masl_loopback_udpv4</transport_id>
        <type>UDPv4</type>
        <maxInitialPeersRange>32</maxInitialPeersRange>
        <interfaceWhiteList>
          <address>127.0.0.1</address>
        </interfaceWhiteList>
      </transport_descriptor>
      <transport_descriptor>
        <transport_id>masl_shm</transport_id>
        <type>SHM</type>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="masl_loopback" is_default_profile="true">
      <rtps>
        <userTransports>
          <transport_id>masl_loopback_udpv4</transport_id>
          <transport_id>masl_shm</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <builtin>
          <!-- A unicast metatraffic locator and no multicast one: no multicast at all. -->
          <metatrafficUnicastLocatorList>
            <locator>
              <udpv4>
                <address>127.0.0.1</address>
              </udpv4>
            </locator>
          </metatrafficUnicastLocatorList>
          <initialPeersList>
            <locator>
              <udpv4>
                <address>127.0.0.1</address>
              </udpv4>
            </locator>
          </initialPeersList>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
