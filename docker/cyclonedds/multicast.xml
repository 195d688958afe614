<?xml version="1.0" encoding="UTF-8"?>
<!-- LAN with multicast: SPDP discovery by multicast on one interface. Set DDS_INTERFACE to the
     interface name (e.g. eth0); the default lets Cyclone pick the first multicast-capable one.
     SPDPInterval 1 s: rediscovery after an outage in ~0.1 s instead of ~3 s (measured between
     network namespaces on a bridge: 0.13 s vs 2.8 s after an 11 s link cut; docs/cluster.md,
     "Rediscovery after an outage"). -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface autodetermine="${DDS_AUTODETERMINE:-true}" name="${DDS_INTERFACE:-}" multicast="true"/>
      </Interfaces>
      <AllowMulticast>true</AllowMulticast>
    </General>
    <Discovery>
      <ParticipantIndex>none</ParticipantIndex>
      <SPDPInterval>1s</SPDPInterval>
      <Tag>${DPTUNE_DDS_TAG:-}</Tag>
    </Discovery>
  </Domain>
</CycloneDDS>
