<?xml version="1.0" encoding="UTF-8"?>
<!--
  The Fast DDS profile of every process the project starts (ros2_ws/env.sh exports it as
  FASTRTPS_DEFAULT_PROFILES_FILE for Fast DDS 2.x and FASTDDS_DEFAULT_PROFILES_FILE for 3.x):
  every DDS socket is bound to 127.0.0.1, so nothing on the network can reach it.
  - UDPv4 only through the loopback interface (interfaceWhiteList), no built-in transports;
    shared memory is kept for processes of this host.
  - Discovery: unicast on loopback, no multicast; initial peers are the first 100 participant
    ports of the domain on 127.0.0.1 (one participant per process; the rmw's LOCALHOST used 32).
  rmw_fastrtps applies it unchanged only with ROS_AUTOMATIC_DISCOVERY_RANGE=SYSTEM_DEFAULT:
  LOCALHOST appends a UDPv4 transport of its own, bound to every interface.
  Schema: share/fastRTPS_profiles.xsd of Fast DDS 2.14 (the ros-fastrtps wheel).
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>maple_udp_loopback</transport_id>
        <type>UDPv4</type>
        <maxInitialPeersRange>100</maxInitialPeersRange>
        <interfaceWhiteList>
          <address>127.0.0.1</address>
        </interfaceWhiteList>
      </transport_descriptor>
      <transport_descriptor>
        <transport_id>maple_shared_memory</transport_id>
        <type>SHM</type>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="maple_loopback" is_default_profile="true">
      <rtps>
        <builtin>
          <metatrafficUnicastLocatorList>
            <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
          </metatrafficUnicastLocatorList>
          <initialPeersList>
            <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
          </initialPeersList>
        </builtin>
        <userTransports>
          <transport_id>maple_shared_memory</transport_id>
          <transport_id>maple_udp_loopback</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
      </rtps>
    </participant>
  </profiles>
</dds>
