// The versions of the libraries ThermoMap is built against, from their own version headers (Debian ships the
// matching shared libraries). Aravis's header pulls in GLib: it stays in this file.
#include <arv.h>
#include <ceres/version.h>
#include <embree3/rtcore_config.h>
#include <pcap/pcap.h>
#include <pcl/pcl_config.h>
#include <sqlite3.h>
#include <vtkVersionMacros.h>

#include <Eigen/Core>
#include <opencv2/core/version.hpp>

#include "thermomap/buildinfo/build_info.h"

namespace thermomap {

std::vector<std::pair<std::string, std::string>> libraryVersions() {
  const std::string eigen = std::to_string(EIGEN_WORLD_VERSION) + "." + std::to_string(EIGEN_MAJOR_VERSION) + "." +
                            std::to_string(EIGEN_MINOR_VERSION);
  const std::string aravis = std::to_string(arv_get_major_version()) + "." + std::to_string(arv_get_minor_version()) +
                             "." + std::to_string(arv_get_micro_version());
  std::string pcap = pcap_lib_version();  // "libpcap version 1.10.3 (...)"
  if (pcap.rfind("libpcap version ", 0) == 0) pcap = pcap.substr(16);
  return {{"VTK", VTK_VERSION},
          {"PCL", PCL_VERSION_PRETTY},
          {"OpenCV", CV_VERSION},
          {"Ceres", CERES_VERSION_STRING},
          {"Embree", RTC_VERSION_STRING},
          {"Aravis", aravis},
          {"Eigen", eigen},
          {"libpcap", pcap},
          {"SQLite", sqlite3_libversion()}};
}

}  // namespace thermomap
