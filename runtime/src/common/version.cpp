#include "shellik/version.h"

namespace shellik {

const char* version() { return SHELLIK_VERSION_STRING; }

}  // namespace shellik
