<?xml version="1.0" encoding="UTF-8"?>
<!-- fieldsim multi-host example: several fieldsimd servers, a gateway and
     controllers on a LAN joined in one DDS domain. Replace the interface
     name and the peer addresses with yours. Unicast discovery to a list of
     known hosts works where multicast is blocked (many switches, clouds);
     to use multicast instead, set AllowMulticast to true and drop <Peers>.
       CYCLONEDDS_URI=file:///etc/fieldsim/cyclonedds-lan.xml fieldsimd -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface name="eth0"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>30</MaxAutoParticipantIndex>
      <Peers>
        <Peer address="10.0.0.11"/> <!-- sim host 1: fieldsimd -->
        <Peer address="10.0.0.12"/> <!-- sim host 2: fieldsimd -->
        <Peer address="10.0.0.20"/> <!-- gateway host: fieldsimd --gateway-only -->
        <Peer address="10.0.0.30"/> <!-- controller workstation -->
      </Peers>
    </Discovery>
    <Internal>
      <SocketReceiveBufferSize min="default" max="4MB"/>
      <SocketSendBufferSize min="default" max="4MB"/>
    </Internal>
  </Domain>
</CycloneDDS>
