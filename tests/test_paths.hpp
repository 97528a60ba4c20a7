#pragma once
// Where the tests find their data and the station's binary. Only
// tests/test_paths.cpp is compiled with the build's absolute paths, so every
// other test file compiles the same in any clone folder and ccache reuses it.

namespace bc::testing {

/// tests/data in the source tree.
const char* TestDataDir();
/// The bcstation binary of this build, for the end-to-end tests.
const char* BinaryPath();

}  // namespace bc::testing
