#include "ikspes/geometry/outline.hpp"
