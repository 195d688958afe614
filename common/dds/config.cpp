#include "common/dds/config.hpp"

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <system_error>
#include <utility>

#include "common/field_error.hpp"

namespace dptune::dds {

namespace {

std::string Escape(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (const char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&apos;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string Ms(std::chrono::milliseconds ms) { return std::to_string(ms.count()) + "ms"; }

std::string SecuritySection(const SecurityFiles& f) {
  // Element names and plugin entry points as in Cyclone 0.10's manual
  // (docs/manual/_static/security_by_config.xml) and config reference (//CycloneDDS/Domain/Security).
  auto file = [](const std::string& path) { return "file:" + Escape(path); };
  std::string x = "<Security><Authentication>";
  x += "<Library path=\"dds_security_auth\" initFunction=\"init_authentication\" "
       "finalizeFunction=\"finalize_authentication\"/>";
  x += "<IdentityCA>" + file(f.identity_ca) + "</IdentityCA>";
  x += "<IdentityCertificate>" + file(f.identity_certificate) + "</IdentityCertificate>";
  x += "<PrivateKey>" + file(f.private_key) + "</PrivateKey>";
  x += "</Authentication><AccessControl>";
  x += "<Library path=\"dds_security_ac\" initFunction=\"init_access_control\" "
       "finalizeFunction=\"finalize_access_control\"/>";
  x += "<PermissionsCA>" + file(f.permissions_ca) + "</PermissionsCA>";
  x += "<Governance>" + file(f.governance) + "</Governance>";
  x += "<Permissions>" + file(f.permissions) + "</Permissions>";
  x += "</AccessControl><Cryptographic>";
  x += "<Library path=\"dds_security_crypto\" initFunction=\"init_crypto\" "
       "finalizeFunction=\"finalize_crypto\"/>";
  x += "</Cryptographic></Security>";
  return x;
}

}  // namespace

Expected<SecurityFiles> SecurityFiles::FromDirectory(const std::string& dir,
                                                     const std::string& name) {
  if (dir.empty()) return InvalidArgument("security: the PKI directory is empty");
  if (name.empty()) return InvalidArgument("security: the identity name is empty");
  for (const char c : name) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '-' || c == '_' || c == '.';
    if (!ok || name == "." || name == "..") {
      return InvalidArgument("security: identity '" + name +
                             "': only letters, digits, '-', '_' and '.' (e.g. coordinator, "
                             "worker-1, client-1)");
    }
  }
  std::error_code ec;
  const std::filesystem::path base = std::filesystem::absolute(dir, ec).lexically_normal();
  if (ec) return InvalidArgument("security: " + dir + ": " + ec.message());
  auto in = [&](const std::string& file) { return (base / file).string(); };
  SecurityFiles f;
  f.identity_ca = in("ca.pem");
  f.identity_certificate = in(name + ".pem");
  f.private_key = in(name + ".key");
  f.permissions_ca = in("ca.pem");
  f.governance = in("governance.p7s");
  f.permissions = in("permissions.p7s");
  return f;
}

Status SecurityFiles::Validate() const {
  const std::pair<const char*, const std::string*> files[] = {
      {"identity CA", &identity_ca},       {"identity certificate", &identity_certificate},
      {"private key", &private_key},       {"permissions CA", &permissions_ca},
      {"governance", &governance},         {"permissions", &permissions}};
  for (const auto& [what, path] : files) {
    const std::string prefix = std::string("security: ") + what + " ";
    if (path->empty()) return InvalidArgument(prefix + "path is empty");
    if (!std::filesystem::path(*path).is_absolute()) {
      return InvalidArgument(prefix + *path + ": not an absolute path");
    }
    if (path->find_first_of("$,") != std::string::npos) {
      return InvalidArgument(prefix + *path +
                             ": '$' and ',' are not allowed in the path (Cyclone would expand or "
                             "split it); move the PKI directory");
    }
    std::error_code ec;
    const auto st = std::filesystem::status(*path, ec);
    if (!std::filesystem::exists(st)) {
      return InvalidArgument(prefix + *path +
                             ": no such file (scripts/make-pki DIR writes ca.pem, NAME.pem, "
                             "NAME.key, governance.p7s and permissions.p7s; --workers N and "
                             "--clients N make more identities)");
    }
    if (!std::filesystem::is_regular_file(st)) {
      return InvalidArgument(prefix + *path + ": not a regular file");
    }
    if (::access(path->c_str(), R_OK) != 0) {
      return InvalidArgument(prefix + *path + ": not readable by this user");
    }
  }
  return Status::Ok();
}

Expected<std::string> SecurityConfigXml(const SecurityFiles& files) {
  if (Status s = files.Validate(); !s.ok()) return s;
  return "<CycloneDDS><Domain Id=\"any\">" + SecuritySection(files) + "</Domain></CycloneDDS>";
}

Status CycloneConfigOptions::Validate() const {
  if (max_auto_participant_index > 120) {
    return FieldError("max_auto_participant_index", std::to_string(max_auto_participant_index),
                      "must be <= 120 (each index is a UDP port pair)");
  }
  for (size_t i = 0; i < peers.size(); ++i) {
    if (peers[i].empty()) {
      return InvalidArgument("peers[" + std::to_string(i) + "] is empty");
    }
  }
  if (!announce && !peers.empty()) {
    return InvalidArgument("peers: a participant that does not announce itself (announce = "
                           "false) has no peers; it is found by those it would list");
  }
  if (lease_duration && lease_duration->count() <= 0) {
    return FieldError("lease_duration", Ms(*lease_duration), "must be > 0");
  }
  if (spdp_interval && spdp_interval->count() <= 0) {
    return FieldError("spdp_interval", Ms(*spdp_interval), "must be > 0");
  }
  if (writer_linger && writer_linger->count() < 0) {
    return FieldError("writer_linger", Ms(*writer_linger), "must be >= 0");
  }
  if (security) {
    if (Status s = security->Validate(); !s.ok()) return s;
  }
  return Status::Ok();
}

Expected<std::string> BuildConfigXml(const CycloneConfigOptions& o) {
  if (Status s = o.Validate(); !s.ok()) return s;
  std::string x = "<CycloneDDS><Domain Id=\"any\"><General>";
  if (!o.interface.empty()) {
    x += "<Interfaces><NetworkInterface name=\"" + Escape(o.interface) + "\"/></Interfaces>";
  }
  x += std::string("<AllowMulticast>") + (o.allow_multicast ? "true" : "false") + "</AllowMulticast>";
  x += "</General><Discovery><ParticipantIndex>auto</ParticipantIndex>";
  x += "<MaxAutoParticipantIndex>" + std::to_string(o.max_auto_participant_index) +
       "</MaxAutoParticipantIndex>";
  const std::vector<std::string> peers =
      o.announce ? o.peers : std::vector<std::string>{kNowherePeer};
  if (!peers.empty()) {
    x += "<Peers>";
    for (const auto& p : peers) x += "<Peer Address=\"" + Escape(p) + "\"/>";
    x += "</Peers>";
  }
  if (!o.tag.empty()) x += "<Tag>" + Escape(o.tag) + "</Tag>";
  if (o.lease_duration) x += "<LeaseDuration>" + Ms(*o.lease_duration) + "</LeaseDuration>";
  if (o.spdp_interval) x += "<SPDPInterval>" + Ms(*o.spdp_interval) + "</SPDPInterval>";
  x += "</Discovery>";
  if (o.writer_linger) {
    x += "<Internal><WriterLingerDuration>" + Ms(*o.writer_linger) +
         "</WriterLingerDuration></Internal>";
  }
  if (o.security) x += SecuritySection(*o.security);
  x += "</Domain></CycloneDDS>";
  return x;
}

namespace {

// The document of options the builders below know to be valid (empty only if they were not).
std::string XmlOf(const CycloneConfigOptions& o) {
  auto xml = BuildConfigXml(o);
  return xml.ok() ? std::move(xml).value() : std::string();
}

}  // namespace

std::string LoopbackConfigXml(const std::string& tag, bool zero_writer_linger) {
  CycloneConfigOptions o;
  o.tag = tag;
  if (zero_writer_linger) o.writer_linger = std::chrono::milliseconds(0);
  return XmlOf(o);
}

std::string LocalCoordinatorConfigXml(const std::string& tag) {
  CycloneConfigOptions o;
  o.tag = tag;
  o.writer_linger = std::chrono::milliseconds(0);
  o.spdp_interval = std::chrono::seconds(1);
  return XmlOf(o);
}

std::string LocalWorkerConfigXml(const std::string& tag) {
  CycloneConfigOptions o;
  o.tag = tag;
  o.announce = false;
  return XmlOf(o);
}

std::string HostQueryConfigXml() {
  const CycloneConfigOptions defaults;
  return "<CycloneDDS><Domain Id=\"any\"><General><Interfaces>"
         "<NetworkInterface autodetermine=\"true\"/>"
         "<NetworkInterface name=\"lo\" multicast=\"true\"/>"
         "</Interfaces></General><Discovery><ParticipantIndex>auto</ParticipantIndex>"
         "<MaxAutoParticipantIndex>" +
         std::to_string(defaults.max_auto_participant_index) +
         "</MaxAutoParticipantIndex><Peers><Peer Address=\"127.0.0.1\"/></Peers></Discovery>"
         "</Domain></CycloneDDS>";
}

std::string ConfigFromEnvironment() {
  const char* uri = std::getenv("CYCLONEDDS_URI");
  return uri != nullptr ? std::string(uri) : std::string();
}

}  // namespace dptune::dds
