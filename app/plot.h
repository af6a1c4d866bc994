#pragma once
// Pictures through gnuplot (Debian package gnuplot-nox): the caller writes a script that reads the
// CSV files it plots; the script stays beside the PNG so that a user can restyle and rerun it.
#include <string>

#include "agglofit/engine/output_folder.h"

namespace agglofit::app {

// Publishes `script` as <name>.gp in the folder (name may hold a subfolder, e.g. "fit_1/fit") and
// runs gnuplot on it inside the script's folder; the PNG is drawn under a temporary name and renamed,
// so it appears whole. Returns an empty string on success, else why no PNG was made (gnuplot missing
// or failing); the script is kept either way.
std::string RenderGnuplot(engine::OutputFolder& folder, const std::string& name, const std::string& script);

}  // namespace agglofit::app
