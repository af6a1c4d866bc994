#include "plot.h"

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <system_error>

#include "agglofit/engine/file_publish.h"

namespace agglofit::app {

namespace {

// Single quotes for the shell, so that any directory name survives.
std::string ShellQuote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

// The script as kept beside the PNG (output: <stem>.png) or as run (output: a temporary name).
std::string Script(const std::string& stem, const std::string& png, const std::string& body) {
  return "# " + stem + ".png from the CSV files beside this script: gnuplot " + stem + ".gp\n" +
         "set terminal pngcairo size 900,600 font 'Sans,11'\nset output '" + png + "'\n" +
         "set datafile separator ','\nset key autotitle columnhead\nset grid\n" + body;
}

}  // namespace

std::string RenderGnuplot(engine::OutputFolder& folder, const std::string& name, const std::string& script) {
  namespace fs = std::filesystem;
  const fs::path path = folder.Path(name + ".gp");
  const std::string dir = path.parent_path().string(), stem = fs::path(name).filename().string();
  try {
    folder.Write(name + ".gp", Script(stem, stem + ".png", script));
  } catch (const std::exception& e) {
    return e.what();
  }
  if (std::system("command -v gnuplot >/dev/null 2>&1") != 0)
    return "gnuplot is not installed (apt-get install gnuplot-nox); run: cd " + dir + " && gnuplot " + stem + ".gp";
  const std::string png = stem + ".png", tmp_png = fs::path(engine::UniqueTempPath(png)).string();
  const std::string run = engine::UniqueTempPath((fs::path(dir) / (stem + ".gp")).string());
  const std::string log = stem + ".gnuplot.log";
  try {
    engine::PublishFile(run, Script(stem, tmp_png, script));
  } catch (const std::exception& e) {
    return e.what();
  }
  const std::string cmd = "cd " + ShellQuote(dir) + " && gnuplot " + ShellQuote(fs::path(run).filename().string()) + " 2>" +
                          ShellQuote(log);
  const bool ok = std::system(cmd.c_str()) == 0;
  std::remove(run.c_str());
  std::error_code ec;
  if (ok) fs::rename(fs::path(dir) / tmp_png, fs::path(dir) / png, ec);
  if (!ok || ec) {
    fs::remove(fs::path(dir) / tmp_png, ec);
    return "gnuplot failed on " + path.string() + " (see " + dir + "/" + log + ")";
  }
  fs::remove(fs::path(dir) / log, ec);
  folder.Record((fs::path(name).parent_path() / png).string());
  return "";
}

}  // namespace agglofit::app
