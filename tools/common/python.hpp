// Running the project's Python plot scripts (Debian's matplotlib, Agg backend: no display).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace ikspes::python {

// $IKSPES_PYTHON if set, else `fallback`.
std::string interpreter(const std::string& fallback = "/usr/bin/python3");

// Runs argv with MPLBACKEND=Agg; its output goes to the terminal unless `quiet`. Returns the
// exit code (127 if it could not start).
int run(const std::vector<std::string>& args, bool quiet);

bool have_matplotlib(const std::string& python);

// A script of tools/common: $ENV_VAR if set (it must name a file), else NAME beside the
// executable, in ../share/ikspes/ beside it, or in the source folder this file was compiled
// from. InputError listing the places looked at if none holds it.
std::filesystem::path find_script(const std::string& name, const char* env_var);

}  // namespace ikspes::python
