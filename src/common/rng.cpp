// Rng is header-only; this unit keeps the common module a real library and checks the header compiles alone.
#include "surf/common/rng.h"
#include "surf/common/check.h"
