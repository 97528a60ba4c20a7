#include "tests/test_paths.hpp"

namespace bc::testing {

const char* TestDataDir() { return BC_TEST_DATA_DIR; }
const char* BinaryPath() { return BC_BINARY; }

}  // namespace bc::testing
