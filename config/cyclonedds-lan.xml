<?xml version="1.0" encoding="UTF-8"?>
<!-- fieldsim multi-host example: several fieldsimd servers, a gateway
     (fieldsimd in gateway-only mode) and controllers on one LAN, in one DDS domain.
       CYCLONEDDS_URI=file:///path/to/cyclonedds-lan.xml fieldsimd
     Give each server its own server id (fieldsimd option server-id), or let
     fieldsimd derive one.

     Discovery: multicast for discovery only (AllowMulticast spdp; data goes
     unicast), which works on a plain LAN and on a Docker bridge network
     (docker/compose.yaml). Where multicast is blocked (many switches, clouds),
     uncomment <Peers> and list the hosts: unicast discovery is then sent to
     them as well. The interface is chosen automatically; name it when a host
     has several. -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface autodetermine="true" priority="default"/>
        <!-- or: <NetworkInterface name="eth0"/> -->
      </Interfaces>
      <AllowMulticast>spdp</AllowMulticast>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>30</MaxAutoParticipantIndex>
      <!--
      <Peers>
        <Peer address="10.0.0.11"/>  sim host 1: fieldsimd server id 1
        <Peer address="10.0.0.12"/>  sim host 2: fieldsimd server id 2
        <Peer address="10.0.0.20"/>  gateway host: fieldsimd gateway-only
        <Peer address="10.0.0.30"/>  controller workstation
      </Peers>
      -->
    </Discovery>
    <Internal>
      <SocketReceiveBufferSize min="default" max="4MB"/>
      <SocketSendBufferSize min="default" max="4MB"/>
    </Internal>
  </Domain>
</CycloneDDS>
