#include <spdlog/spdlog.h>
#include <cctype>

#include <thread>

#include "amsys/transport/transport.hpp"
#include "amsys/util/errors.hpp"
#include "amsys/util/system.hpp"

namespace amsys::transport {

Vendor parse_vendor(std::string_view name) {
  if (name == "fastdds") return Vendor::fastdds;
  if (name == "cyclonedds") return Vendor::cyclonedds;
  throw UsageError("unknown DDS vendor '" + std::string(name) +
                   "' (expected fastdds or cyclonedds)");
}

std::string_view vendor_name(Vendor vendor) {
  return vendor == Vendor::fastdds ? "fastdds" : "cyclonedds";
}

std::vector<std::string> parse_peers(const std::string& text) {
  std::vector<std::string> peers;
  std::string item;
  const auto flush = [&] {
    const auto b = item.find_first_not_of(" \t");
    const auto e = item.find_last_not_of(" \t");
    if (b != std::string::npos) {
      const std::string peer = item.substr(b, e - b + 1);
      for (const char c : peer) {
        if (!std::isalnum(static_cast<unsigned char>(c)) && c != '.' && c != '-') {
          throw UsageError("peer '" + peer + "': an IPv4 address or a host name");
        }
      }
      peers.push_back(peer);
    }
    item.clear();
  };
  for (const char c : text) {
    if (c == ';' || c == ',') {
      flush();
    } else {
      item += c;
    }
  }
  flush();
  return peers;
}

ParticipantConfig make_participant_config(const std::string& dds_flag, int domain,
                                          const std::string& interface, const std::string& name,
                                          const std::string& peers) {
  ParticipantConfig config;
  if (!peers.empty()) {
    config.peers = parse_peers(peers);
  } else {
    const std::string env_peers = util::env_or("AMSYS_STATIC_PEERS", "");
    try {
      config.peers = parse_peers(env_peers);
    } catch (const UsageError& e) {
      throw UsageError(std::string("AMSYS_STATIC_PEERS: ") + e.what());
    }
  }
  const std::string env = util::env_or("AMSYS_DDS", "");
  if (!dds_flag.empty()) {
    config.vendor = parse_vendor(dds_flag);
  } else if (!env.empty()) {
    try {
      config.vendor = parse_vendor(env);
    } catch (const UsageError& e) {
      throw UsageError(std::string("AMSYS_DDS: ") + e.what());
    }
  }
  if (domain < 0 || domain > kMaxDomainId) {
    throw UsageError("domain id " + std::to_string(domain) + " out of range (0-" +
                     std::to_string(kMaxDomainId) + ")");
  }
  config.domain = domain;
  config.interface = interface;
  config.name = name;
  return config;
}

SecurityConfig security_config(const std::string& keystore, const std::string& identity,
                               const std::string& default_identity) {
  if (keystore.empty()) {
    if (!identity.empty()) throw UsageError("--security-identity needs --security KEYSTORE");
    return {};
  }
  return SecurityConfig{keystore, identity.empty() ? default_identity : identity};
}

std::unique_ptr<Participant> Participant::create(const ParticipantConfig& config) {
  if (config.domain < 0 || config.domain > kMaxDomainId) {
    throw UsageError("domain id " + std::to_string(config.domain) + " out of range (0-" +
                     std::to_string(kMaxDomainId) + ")");
  }
  std::unique_ptr<detail::Backend> backend = config.vendor == Vendor::fastdds
                                                 ? detail::make_fastdds_backend(config)
                                                 : detail::make_cyclonedds_backend(config);
  auto participant = std::unique_ptr<Participant>(new Participant(config, std::move(backend)));
  if (!config.security.keystore.empty()) {
    spdlog::info("DDS Security on: identity {} ({}), GUID prefix {}", config.security.identity,
                 vendor_name(config.vendor), participant->guid_prefix());
  }
  return participant;
}

namespace detail {

bool wait_until(const std::function<bool()>& done, std::chrono::nanoseconds timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (!done()) {
    if (std::chrono::steady_clock::now() >= end) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return true;
}

void check_kind(const TopicSpec& topic, msg::MessageKind kind, const char* type_name) {
  if (topic.kind != kind) {
    throw TransportError("topic " + std::string(topic.name) + " does not carry " + type_name);
  }
}

}  // namespace detail
}  // namespace amsys::transport
