// The one translation unit that compiles the decompositions
// include/armctl/linalg/decompositions.hpp declares for every other one.

#include "armctl/linalg/decompositions.hpp"

ARMCTL_LINALG_INSTANCES()
