#include "ikspes/geometry/fissures.hpp"
