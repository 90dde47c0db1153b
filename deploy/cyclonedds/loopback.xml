<?xml version="1.0" encoding="UTF-8" ?>
<!--
  ramone-tune's shipped default Cyclone DDS config: loopback only.

  Every process binds to 127.0.0.1, sends no multicast, and discovers its peers
  by unicast SPDP to 127.0.0.1 on the ports of participant indices
  0..MaxAutoParticipantIndex. A participant that stops renewing its lease
  (killed or stopped process) is dropped after LeaseDuration.

  Used by ramone-coordinator and ramone-worker when CYCLONEDDS_URI is unset,
  and by every test (CYCLONEDDS_URI=file://.../loopback.xml, one domain id each).
-->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface address="127.0.0.1" multicast="false"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <!-- One index per process; 64 leaves room for 32 workers plus coordinators and tools. -->
      <MaxAutoParticipantIndex>64</MaxAutoParticipantIndex>
      <Peers>
        <Peer address="127.0.0.1"/>
      </Peers>
      <LeaseDuration>2 s</LeaseDuration>
    </Discovery>
  </Domain>
</CycloneDDS>
