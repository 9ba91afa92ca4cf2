#pragma once
// Between cyclonedds_receive_check.c (C, Cyclone's ddsi headers) and the Cyclone DDS backend
// (C++). docs/reliability.md, "Malformed datagrams on the wire".
#include <dds/dds.h>
#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

// Puts the check in front of every UDP socket of the participant's domain (discovery and data,
// unicast and multicast). Returns how many sockets are checked, or -1 when the domain could not
// be found. Datagrams read before the call were not checked. Safe to call again for another
// participant of the same domain.
int amsys_cyclone_check_receive(dds_entity_t participant);

// Defined by the backend: 1 when the datagram (read from address/port, a Cyclone locator's kind,
// port and 16-byte address) is to be dropped, 0 when Cyclone may parse it.
int amsys_cyclone_datagram_refused(const unsigned char* data, size_t size,
                                   const unsigned char* address, uint32_t port, int32_t kind);

#ifdef __cplusplus
}
#endif
