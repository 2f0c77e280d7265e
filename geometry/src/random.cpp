#include "ikspes/geometry/random.hpp"
