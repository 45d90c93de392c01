#pragma once
// Where the programs find their resources (simulator scenes, the loop-closing vocabulary, styles), without
// any environment variable:
//   1. <folder of the running program>/../share/thermomap/resources: an installed or unpacked package
//      (/usr/bin/thermomap-cli -> /usr/share/thermomap/resources), whatever its prefix;
//   2. the source tree's resources/: a program run from its build folder;
//   3. /usr/share/thermomap/resources.
// The first that holds the wanted entry wins, so a package never reads a source tree that happens to exist.
#include <string>
#include <vector>

namespace thermomap {

std::vector<std::string> resourceDirCandidates();  // in the order above
// The first candidate that holds `relative` (a file or folder, e.g. "scenes"); the first candidate when none
// does (messages then name resourceDirCandidates()).
std::string resourceDir(const std::string& relative = "scenes");
// The first existing candidate/relative, or "" when none exists.
std::string findResource(const std::string& relative);

}  // namespace thermomap
