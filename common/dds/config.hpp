#pragma once
/// Cyclone DDS XML configuration builder (element names checked against Cyclone 0.10.2).

#include <chrono>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "common/status.hpp"

namespace dptune::dds {

/// DDS Security (OMG DDS Security 1.1 with Cyclone's builtin plugins dds_security_auth,
/// dds_security_ac and dds_security_crypto): the files of one identity, as scripts/make-pki
/// writes them. Paths are absolute after FromDirectory.
struct SecurityFiles {
  std::string identity_ca;           ///< Authentication/IdentityCA (DIR/ca.pem)
  std::string identity_certificate;  ///< Authentication/IdentityCertificate (DIR/NAME.pem)
  std::string private_key;           ///< Authentication/PrivateKey (DIR/NAME.key)
  std::string permissions_ca;        ///< AccessControl/PermissionsCA (DIR/ca.pem)
  std::string governance;            ///< AccessControl/Governance (DIR/governance.p7s)
  std::string permissions;           ///< AccessControl/Permissions (DIR/permissions.p7s)

  /// The files of identity `name` (coordinator, worker-K, client-K) in a make-pki directory.
  /// Fails on a bad name (letters, digits, '-', '_', '.'); does not look at the files.
  static Expected<SecurityFiles> FromDirectory(const std::string& dir, const std::string& name);

  /// Every path is non-empty, absolute, free of characters Cyclone's config parser would
  /// interpret ('$' expands variables, ',' splits a CYCLONEDDS_URI list), and names a readable
  /// regular file. The message names the file (and, for a missing identity, how to make it).
  Status Validate() const;
};

/// What goes into the generated <CycloneDDS><Domain Id="any"> document. The defaults are the
/// loopback-only setup used by tests and `dptune run`.
struct CycloneConfigOptions {
  /// General/Interfaces/NetworkInterface@name; empty lets Cyclone pick (the first real interface).
  std::string interface = "lo";
  /// General/AllowMulticast. lo has no MULTICAST flag, so loopback runs use unicast discovery.
  bool allow_multicast = false;
  /// Discovery/ParticipantIndex=auto with this Discovery/MaxAutoParticipantIndex: unicast
  /// discovery probes ports of indices 0..max, and the default (9) fails the 10th process.
  uint32_t max_auto_participant_index = 100;
  /// Discovery/Peers/Peer@Address (host or host:port); may hold ${VAR:-default}, expanded by
  /// Cyclone.
  std::vector<std::string> peers;
  /// false: the participant announces itself (SPDP) to nobody, and is found through the
  /// announcements of others, which it answers. `dptune run -w N`'s workers: each finds the
  /// coordinator (and `dptune status`) and is found by it, but no worker finds another, so their
  /// discovery and liveliness traffic grows with N, not N² (docs/dds.md, "Discovery"). With
  /// unicast discovery Cyclone probes every participant index when the peer list is empty, so
  /// the list is one loopback port where nothing listens (kNowherePeer); needs `peers` empty.
  bool announce = true;
  /// Discovery/Tag: participants with different tags ignore each other. Empty: not set.
  std::string tag;
  /// Discovery/LeaseDuration (participant lease; default 10 s). Unset: Cyclone's default.
  std::optional<std::chrono::milliseconds> lease_duration;
  /// Discovery/SPDPInterval (default 30 s; 1 s rediscovers quickly after an outage).
  std::optional<std::chrono::milliseconds> spdp_interval;
  /// Internal/WriterLingerDuration: set 0 on a coordinator that deletes per-worker writers (the
  /// default 1 s makes each dds_delete of a writer with unacked data wait).
  std::optional<std::chrono::milliseconds> writer_linger;
  /// Domain/Security: authentication, access control and encryption. Unset: no security.
  std::optional<SecurityFiles> security;

  /// Names the field and the rule it breaks.
  Status Validate() const;
};

/// The XML document for options; fails on invalid options. Text values are XML-escaped.
Expected<std::string> BuildConfigXml(const CycloneConfigOptions& options);

/// Loopback-only config (default CycloneConfigOptions) with an optional Discovery/Tag; with
/// zero_writer_linger, Internal/WriterLingerDuration 0 (for the coordinator, which deletes the
/// writer of a worker it has lost).
std::string LoopbackConfigXml(const std::string& tag = "", bool zero_writer_linger = false);

/// `dptune run -w N` on loopback (Discovery/Tag `tag`): its coordinator announces itself every
/// second (Discovery/SPDPInterval 1 s; a worker that starts after it is found within that) with
/// writer linger 0; its workers announce themselves to nobody (CycloneConfigOptions::announce):
/// the coordinator finds them, they never find each other.
std::string LocalCoordinatorConfigXml(const std::string& tag);
std::string LocalWorkerConfigXml(const std::string& tag);

/// Where a participant that does not announce itself sends its announcements: UDP port 1 of
/// loopback (tcpmux's, never a DDS port; nothing listens there).
inline constexpr const char* kNowherePeer = "127.0.0.1:1";

/// What `dptune status` and `dptune best` use when CYCLONEDDS_URI is unset: the interface Cyclone
/// picks by default (as a coordinator or worker without CYCLONEDDS_URI uses it) and loopback
/// (where `dptune run` keeps its coordinator and workers), unicast discovery of the loopback
/// participants (127.0.0.1, participant indices 0..100). Multicast is enabled on lo: Linux
/// loopback carries it although the interface lacks the MULTICAST flag, and without it Cyclone
/// disables multicast on every interface.
std::string HostQueryConfigXml();

/// A configuration fragment holding only Domain/Security for `files` (validated first). It can
/// follow other fragments in a comma-separated Cyclone config list (CYCLONEDDS_URI syntax):
/// Cyclone merges the fragments, so `$CYCLONEDDS_URI,<this>` adds security to any deployment
/// config that has no Security section of its own.
Expected<std::string> SecurityConfigXml(const SecurityFiles& files);

/// The CYCLONEDDS_URI environment variable, or "" when unset.
std::string ConfigFromEnvironment();

}  // namespace dptune::dds
