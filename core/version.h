#pragma once
// The version, from CMakeLists.txt's project(VERSION ...) and nowhere else: core/CMakeLists.txt
// generates the one definition (version.cc in the build tree), so no compile flag carries it.

namespace robotd {

// "0.1.0"
const char* Version();

}  // namespace robotd
