<?xml version="1.0" encoding="UTF-8" ?>
<!--
  ramone-tune's Cyclone DDS config for a job across several hosts.

  Used by the Slurm batch script, the Kubernetes manifests, the systemd worker
  unit and the multi-host test (network namespaces); add secure.xml after it in
  CYCLONEDDS_URI for DDS Security. Environment (Cyclone DDS expands ${...} when
  it reads the config; ${X:-d} is X or d when X is unset):

    RAMONE_DDS_INTERFACE  the network interface to use, by name (eth0) or
                          address: required, never guessed, so that a host
                          with several networks speaks only on the one meant
    RAMONE_DDS_PEER       a host (name or address) to send discovery to:
                          for workers the coordinator's host. Default: the
                          loopback address, i.e. nobody else.
    RAMONE_DDS_MULTICAST  true where the network carries multicast (one
                          broadcast domain, no cloud VPC): discovery then needs
                          no peers at all. Default false: unicast only.

  Discovery only has to reach one side: a worker that sends its participant
  announcement to the coordinator is answered directly, so workers need only
  the coordinator as a peer and the coordinator needs none (its own default,
  the loopback address, sends nothing off the host). More peers can be added
  by a further config source, as the Slurm batch script does for every node of
  its allocation: CYCLONEDDS_URI=file://cluster.xml,<Discovery><Peers>
  <Peer address="node2"/>...</Peers></Discovery>
-->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface name="${RAMONE_DDS_INTERFACE:?RAMONE_DDS_INTERFACE must name the network interface to use}"
                          multicast="${RAMONE_DDS_MULTICAST:-false}"/>
      </Interfaces>
      <AllowMulticast>${RAMONE_DDS_MULTICAST:-false}</AllowMulticast>
    </General>
    <Discovery>
      <!-- Unicast discovery is sent to the ports of participant indices
           0..MaxAutoParticipantIndex on every peer; each process takes the lowest
           free index of its host. 32 covers a coordinator, a monitor and a node
           full of single-slot workers; raise it for more processes per host
           (each index costs one more discovery packet per peer and period). -->
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>32</MaxAutoParticipantIndex>
      <Peers>
        <Peer address="${RAMONE_DDS_PEER:-127.0.0.1}"/>
      </Peers>
      <!-- A participant silent this long (host down, link cut, process killed)
           is dropped with its readers and writers. The coordinator's own worker
           timeout (2 s of missing heartbeats) notices a lost worker first; the
           lease is a little longer so that a loaded network does not make DDS
           drop a live one. -->
      <LeaseDuration>5 s</LeaseDuration>
    </Discovery>
  </Domain>
</CycloneDDS>
