// Test helpers: where the repository, the build tree and ../shared/data are.
#pragma once

#include <filesystem>

namespace contessa::test {

/// The repository root (source tree).
std::filesystem::path sourceDir();
/// The build tree (holds bin/contessa).
std::filesystem::path binaryDir();
/// ../shared/data beside the repository (CI lays it out the same way).
std::filesystem::path sharedDataDir();
/// A fresh empty scratch folder under the build tree, unique per call.
std::filesystem::path scratchDir(const char* name);

}  // namespace contessa::test
