#pragma once
// Pictures through gnuplot (Debian package gnuplot-nox): the caller writes a script that reads the
// CSV files it plots; the script stays beside the PNG so that a user can restyle and rerun it.
#include <string>

namespace agglofit::app {

// Writes `script` to <dir>/<name>.gp and runs gnuplot on it inside dir. Returns an empty string on
// success, else why no PNG was made (gnuplot missing or failing); the script is kept either way.
std::string RenderGnuplot(const std::string& dir, const std::string& name, const std::string& script);

}  // namespace agglofit::app
