// The repository root for the unit tests. The only test source that carries the clone's path,
// so the other test objects do not depend on where the clone is (ccache reuses them).
#include <string>

namespace omniguide::testing {

std::string SourceDir() { return OMNIGUIDE_SOURCE_DIR; }

}  // namespace omniguide::testing
