<?xml version="1.0" encoding="UTF-8"?>
<!-- fieldsim default Cyclone DDS configuration: loopback only, unicast
     discovery, no multicast. Works for many processes on one machine:
     every participant takes the lowest free participant index (auto) and
     sends discovery to the unicast ports of indices 0..MaxAutoParticipantIndex
     on 127.0.0.1, so 30+ processes (servers, gateway, controllers, tests)
     find each other without multicast. Select it with
       CYCLONEDDS_URI=file://$PWD/config/cyclonedds.xml
     (fieldsimd and the clients do that themselves when CYCLONEDDS_URI is
     unset). The domain id comes from the application (the domain option of fieldsimd and fieldsim-ctl). -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface address="127.0.0.1"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <!-- each index costs one unicast discovery packet per SPDP period;
           120 leaves room for 30+ processes with several participants -->
      <MaxAutoParticipantIndex>120</MaxAutoParticipantIndex>
      <Peers>
        <Peer address="127.0.0.1"/>
      </Peers>
    </Discovery>
    <Internal>
      <SocketReceiveBufferSize min="default" max="4MB"/>
      <SocketSendBufferSize min="default" max="4MB"/>
    </Internal>
  </Domain>
</CycloneDDS>
