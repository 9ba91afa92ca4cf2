#pragma once
#include <string>

namespace amsys::transport::detail {

struct InterfaceAddress {
  std::string name;  // e.g. "lo", "veth-a"
  std::string ipv4;  // e.g. "127.0.0.1"
};

// Resolves "" (loopback), an interface name or an IPv4 address of this host; throws UsageError
// naming the value when no such interface with an IPv4 address exists.
InterfaceAddress resolve_interface(const std::string& name_or_address);

// The IPv4 address of a static peer given as an address or a host name; throws UsageError
// naming the peer when it does not resolve.
std::string resolve_peer(const std::string& peer);

}  // namespace amsys::transport::detail
