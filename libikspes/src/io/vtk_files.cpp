#include "ikspes/io/vtk_files.hpp"
