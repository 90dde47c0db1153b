<?xml version="1.0" encoding="UTF-8" ?>
<!--
  ramone-tune's DDS Security layer: Cyclone DDS's authentication, access control
  and cryptography plugins, with the files scripts/make-certs writes.

  It holds only the <Security> section and is layered on top of a network config,
  later sources of CYCLONEDDS_URI adding to the earlier ones:

    CYCLONEDDS_URI=file://.../loopback.xml,file://.../secure.xml   (one machine)
    CYCLONEDDS_URI=file://.../cluster.xml,file://.../secure.xml    (a cluster)

  Environment (Cyclone DDS expands ${...} when it reads the config):
    RAMONE_DDS_CERTS     directory written by scripts/make-certs (required)
    RAMONE_DDS_IDENTITY  whose identity this process has: coordinator, monitor or
                         a worker id that make-certs was given (required); a worker
                         must run with that same worker id, because its
                         permissions let it read only the tasks of that id
    RAMONE_DDS_SECURITY_LIB  directory of the plugins; default: where Debian 12's
                         libddsc0debian (Cyclone DDS 0.10.2) installs them, outside
                         the loader's default path

  What the signed governance (governance.p7s) makes of it: a participant without
  a certificate of this CA is ignored (no discovery, no data either way); one
  with a certificate but without a grant for the domain cannot join; discovery,
  liveliness and every sample of the ramone_* topics are encrypted (AES-GCM,
  keys exchanged per participant pair after the handshake); and every reader
  and writer on them is checked against the signed permissions
  (permissions.p7s): workers read their own tasks and write their own results
  (partition ramone/<job>/<id>, only with the certificate CN=<id>) and publish
  status, the coordinator the reverse, the monitor only reads.

  Within those rules a worker could still publish status naming another worker
  id: the coordinator binds each worker id to the participant that announced it
  and drops what any other participant sends under that id, and takes a result
  under an id only from a writer in that id's partition.
-->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <Security>
      <Authentication>
        <Library path="${RAMONE_DDS_SECURITY_LIB:-/usr/lib/x86_64-linux-gnu/libddsc0debian}/libdds_security_auth.so"
                 initFunction="init_authentication" finalizeFunction="finalize_authentication"/>
        <IdentityCA>file:${RAMONE_DDS_CERTS:?RAMONE_DDS_CERTS must name the directory of scripts/make-certs}/ca.pem</IdentityCA>
        <IdentityCertificate>file:${RAMONE_DDS_CERTS}/${RAMONE_DDS_IDENTITY:?RAMONE_DDS_IDENTITY must be coordinator, monitor or a worker id}.pem</IdentityCertificate>
        <PrivateKey>file:${RAMONE_DDS_CERTS}/${RAMONE_DDS_IDENTITY}_key.pem</PrivateKey>
      </Authentication>
      <AccessControl>
        <Library path="${RAMONE_DDS_SECURITY_LIB:-/usr/lib/x86_64-linux-gnu/libddsc0debian}/libdds_security_ac.so"
                 initFunction="init_access_control" finalizeFunction="finalize_access_control"/>
        <PermissionsCA>file:${RAMONE_DDS_CERTS}/ca.pem</PermissionsCA>
        <Governance>file:${RAMONE_DDS_CERTS}/governance.p7s</Governance>
        <Permissions>file:${RAMONE_DDS_CERTS}/permissions.p7s</Permissions>
      </AccessControl>
      <Cryptographic>
        <Library path="${RAMONE_DDS_SECURITY_LIB:-/usr/lib/x86_64-linux-gnu/libddsc0debian}/libdds_security_crypto.so"
                 initFunction="init_crypto" finalizeFunction="finalize_crypto"/>
      </Cryptographic>
    </Security>
  </Domain>
</CycloneDDS>
