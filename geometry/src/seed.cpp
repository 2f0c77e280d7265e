#include "ikspes/geometry/seed.hpp"
