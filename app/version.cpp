#include <string>

#include <Eigen/Core>
#include <google/protobuf/stubs/common.h>

#include "app/commands.hpp"
#include "git_version.h"  // generated at build time by app/git_version.cmake
#ifdef DPTUNE_WITH_DDS
#include <dds/version.h>
#endif

namespace dptune::app {

std::string VersionText() {
  std::string text = "dptune " DPTUNE_VERSION " (git " DPTUNE_GIT_HASH ")";
#ifdef DPTUNE_WITH_DDS
  text += ", Cyclone DDS " DDS_VERSION;
#else
  text += ", built without DDS";
#endif
  text += ", protobuf " + google::protobuf::internal::VersionString(GOOGLE_PROTOBUF_VERSION);
  text += ", Eigen " + std::to_string(EIGEN_WORLD_VERSION) + "." +
          std::to_string(EIGEN_MAJOR_VERSION) + "." + std::to_string(EIGEN_MINOR_VERSION);
  return text;
}

}  // namespace dptune::app
