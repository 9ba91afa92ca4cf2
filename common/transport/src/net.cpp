#include "net.hpp"

#include <arpa/inet.h>
#include <ifaddrs.h>
#include <netdb.h>
#include <netinet/in.h>

#include "amsys/util/errors.hpp"

namespace amsys::transport::detail {

InterfaceAddress resolve_interface(const std::string& name_or_address) {
  if (name_or_address.empty()) return {"lo", "127.0.0.1"};
  ifaddrs* list = nullptr;
  if (getifaddrs(&list) != 0) throw UsageError("cannot list network interfaces");
  InterfaceAddress found;
  for (ifaddrs* it = list; it != nullptr; it = it->ifa_next) {
    if (it->ifa_addr == nullptr || it->ifa_addr->sa_family != AF_INET) continue;
    char text[INET_ADDRSTRLEN] = {};
    const auto* in = reinterpret_cast<const sockaddr_in*>(it->ifa_addr);
    inet_ntop(AF_INET, &in->sin_addr, text, sizeof(text));
    if (name_or_address == it->ifa_name || name_or_address == text) {
      found = {it->ifa_name, text};
      break;
    }
  }
  freeifaddrs(list);
  if (found.name.empty()) {
    throw UsageError("--dds-interface '" + name_or_address +
                     "': no such interface with an IPv4 address on this host");
  }
  return found;
}

std::string resolve_peer(const std::string& peer) {
  in_addr address{};
  if (inet_pton(AF_INET, peer.c_str(), &address) == 1) return peer;
  addrinfo hints{};
  hints.ai_family = AF_INET;
  addrinfo* result = nullptr;
  if (getaddrinfo(peer.c_str(), nullptr, &hints, &result) != 0 || result == nullptr) {
    throw UsageError("--dds-peers: peer '" + peer + "' does not resolve to an IPv4 address");
  }
  char text[INET_ADDRSTRLEN] = {};
  inet_ntop(AF_INET, &reinterpret_cast<const sockaddr_in*>(result->ai_addr)->sin_addr, text,
            sizeof(text));
  freeaddrinfo(result);
  return text;
}

}  // namespace amsys::transport::detail
